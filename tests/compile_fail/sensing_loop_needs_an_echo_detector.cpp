// expect: (EchoDetector|constraints not satisfied|template constraint failure)
// SensingLoop requires a pipeline with the whole EchoDetector vocabulary.
#include <span>

#include "batdeck/hal/sensing_loop.hpp"

struct HalfAPipeline {
    batdeck::Detection process(std::span<const batdeck::IqSample>) { return {}; }
    [[nodiscard]] static constexpr std::size_t sample_count() noexcept { return 340; }
};

struct Port {
    batdeck::hal::PortStatus configure(const batdeck::hal::MeasurementConfig&);
    batdeck::hal::PortStatus trigger();
    batdeck::hal::PortStatus wait_ready(std::uint32_t);
    batdeck::hal::ReadResult read(std::span<batdeck::IqSample>);
    float operating_frequency_hz() const;
    std::uint64_t now_us() const;
};

int main() {
    batdeck::hal::SensingLoop<Port, HalfAPipeline> loop(
        *static_cast<Port*>(nullptr), *static_cast<HalfAPipeline*>(nullptr),
        *static_cast<batdeck::control::OaController*>(nullptr), {});
    (void)loop;
    return 0;
}

// expect: (ignoring return value|unused-result|nodiscard)
// The loop's start() says why it refused; dropping that is an error.
#pragma GCC diagnostic error "-Wunused-result"
#include <array>
#include <span>

#include "batdeck/dsp/pipeline.hpp"
#include "batdeck/hal/sensing_loop.hpp"

struct Port {
    batdeck::hal::PortStatus configure(const batdeck::hal::MeasurementConfig&);
    batdeck::hal::PortStatus trigger();
    batdeck::hal::PortStatus wait_ready(std::uint32_t);
    batdeck::hal::ReadResult read(std::span<batdeck::IqSample>);
    float operating_frequency_hz() const;
    std::uint64_t now_us() const;
};

int main() {
    Port port;
    batdeck::reference_pipeline pipeline;
    batdeck::control::OaController controller;
    std::array<batdeck::IqSample, 340> buffer{};
    batdeck::hal::SensingLoop<Port, batdeck::reference_pipeline> loop(port, pipeline, controller,
                                                                      buffer);
    loop.start(batdeck::hal::MeasurementConfig{});
    return 0;
}

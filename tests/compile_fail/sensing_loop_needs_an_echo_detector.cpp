// expect: (EchoDetector|constraints not satisfied|template constraint failure)
// SensingLoop requires a pipeline with the whole EchoDetector vocabulary.
#include <span>

#include "batdeck/hal/sensing_loop.hpp"
#include "declared_port.hpp"

struct HalfAPipeline {
    batdeck::Detection process(std::span<const batdeck::IqSample>) { return {}; }
    [[nodiscard]] static constexpr std::size_t sample_count() noexcept { return 340; }
};

int main() {
    batdeck::hal::SensingLoop<DeclaredPort, HalfAPipeline> loop(
        *static_cast<DeclaredPort*>(nullptr), *static_cast<HalfAPipeline*>(nullptr),
        *static_cast<batdeck::control::OaController*>(nullptr), {});
    (void)loop;
    return 0;
}

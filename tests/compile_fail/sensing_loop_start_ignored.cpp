// expect: (ignoring return value|unused-result|nodiscard)
// The loop's start() says why it refused; dropping that is an error.
#pragma GCC diagnostic error "-Wunused-result"
#include <array>
#include <span>

#include "batdeck/dsp/pipeline.hpp"
#include "batdeck/hal/sensing_loop.hpp"
#include "declared_port.hpp"

int main() {
    DeclaredPort port{};
    batdeck::reference_pipeline pipeline;
    batdeck::control::OaController controller;
    std::array<batdeck::IqSample, 340> buffer{};
    batdeck::hal::SensingLoop<DeclaredPort, batdeck::reference_pipeline> loop(port, pipeline,
                                                                              controller, buffer);
    loop.start(batdeck::hal::MeasurementConfig{});
    return 0;
}

// SPDX-License-Identifier: Apache-2.0
// Footprint images: batdeck_m4_footprint runs the reference pipeline + OaController on a frame,
// batdeck_m4_footprint_adaptive the adaptive pipeline + OaController (BATDECK_FOOTPRINT_ADAPTIVE);
// batdeck_m4_footprint_base is the same image without them (BATDECK_FOOTPRINT_BASE). The
// difference of their text and data+bss sizes is the flash and the RAM of pipeline + controller
// (the caller's I/Q buffer is in both). The state lives in static storage, constructed in place
// inside the entry point: firmware runs no global constructors.

#include <array>
#include <cstdint>
#include <new>

#include "batdeck/batdeck.hpp"
#include "startup.hpp"

namespace {

alignas(4) std::array<batdeck::IqSample, 340> frame;
volatile float sink;

#if defined(BATDECK_FOOTPRINT_ADAPTIVE)
using Pipeline = batdeck::adaptive_pipeline;
#else
using Pipeline = batdeck::reference_pipeline;
#endif

#if !defined(BATDECK_FOOTPRINT_BASE)
alignas(Pipeline) unsigned char pipeline_storage[sizeof(Pipeline)];
alignas(batdeck::control::OaController) unsigned char controller_storage[sizeof(
    batdeck::control::OaController)];
#endif

}  // namespace

extern "C" int batdeck_image_main() {
    for (std::size_t k = 0; k < frame.size(); ++k) {
        frame[k] = batdeck::IqSample{static_cast<std::int16_t>(k * 37U),
                                     static_cast<std::int16_t>(9000 - static_cast<int>(k))};
    }
#if defined(BATDECK_FOOTPRINT_BASE)
    sink = static_cast<float>(frame[3].q);
#else
    auto* pipeline = ::new (static_cast<void*>(pipeline_storage)) Pipeline();
    auto* controller =
        ::new (static_cast<void*>(controller_storage)) batdeck::control::OaController(1);
    // once, without a loop around it: scripts/m4-cost.sh finds the per-sample loops as the
    // cycles of this image's control flow
    const batdeck::Detection d = pipeline->process(std::span<const batdeck::IqSample>(frame));
    const batdeck::control::Setpoint sp = (*controller)(d, 0.030F);
    sink = sp.forward_mps + sp.yaw_rate_dps;
#endif
    return 0;
}

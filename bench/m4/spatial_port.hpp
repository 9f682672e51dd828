// SPDX-License-Identifier: Apache-2.0
#pragma once
// What the spatial decks of batdeck_m4_cost share (cost_main.cpp, pitch_catch_cost.cpp): the port,
// the golden frames they play and the ToF ranges. Internal linkage on purpose: each translation
// unit gets its own port type, so that the decks' SensorArray instantiations stay apart and one
// unit's deck cannot change how the compiler builds the other's.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

#include "batdeck/control/random.hpp"
#include "batdeck/core/iq_sample.hpp"
#include "batdeck/hal/measurement.hpp"
#include "batdeck/hal/port.hpp"
#include "golden/golden_vectors.hpp"

// cost_main.cpp: a store to marker 63 pauses the open region, one to 62 resumes it.
extern "C" void batdeck_cost_mark(std::uint32_t id);

namespace spatial {
namespace {

using batdeck::IqSample;

// The port hands each sensor its frame of the period (a memcpy standing in for the SPI DMA),
// time-stamped with the period's clock (listening too: in sync). The copy is not counted (the
// plugin pauses the region): on the drone the deck's SPI DMA moves the frame, not the CPU; the
// report gives what it would have added.
struct Port {
    const IqSample* next = nullptr;
    const std::uint64_t* clock = nullptr;
    bool armed = false;

    batdeck::hal::PortStatus configure(const batdeck::hal::MeasurementConfig&) {
        return batdeck::hal::PortStatus::ok;
    }
    batdeck::hal::PortStatus trigger() { return trigger_after(0); }
    batdeck::hal::PortStatus trigger_after(std::uint32_t) {
        armed = true;
        return batdeck::hal::PortStatus::ok;
    }
    batdeck::hal::PortStatus wait_ready(std::uint32_t) const {
        return armed ? batdeck::hal::PortStatus::ok : batdeck::hal::PortStatus::timeout;
    }
    batdeck::hal::ReadResult read(std::span<IqSample> out) {
        armed = false;
        batdeck_cost_mark(63);  // pause: the DMA's work
        std::memcpy(out.data(), next, out.size() * sizeof(IqSample));
        batdeck_cost_mark(62);  // resume
        return {batdeck::hal::PortStatus::ok, static_cast<std::uint16_t>(out.size()), *clock};
    }
    float operating_frequency_hz() const { return 50000.0F; }
    std::uint64_t now_us() const { return *clock; }
};

// The golden frames of realistic scenes (processed, not special), by index; returns their count.
std::uint32_t realistic_frames(std::uint32_t (&out)[batdeck::golden::frame_count]) {
    std::uint32_t count = 0;
    for (std::uint32_t k = 0; k < batdeck::golden::frame_count; ++k) {
        const auto& in = batdeck::golden::inputs[k];
        if (in.length == 340 &&
            in.kind != static_cast<std::uint8_t>(batdeck::golden::FrameKind::special) &&
            batdeck::golden::expected[k].detection.status == 0) {
            out[count++] = k;
        }
    }
    return count;
}

// The Multi-ranger's four ranges of a period: 0 = no return (10 %), else 0.1..4.1 m.
void tof_ranges(batdeck::control::Pcg32& rng, float (&tof_m)[4]) {
    for (float& t : tof_m) {
        const std::uint32_t r = rng() % 400U;
        t = r < 40U ? 0.0F : 0.1F + 0.01F * static_cast<float>(r);
    }
}

}  // namespace
}  // namespace spatial

// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Cross-talk rejection for a sensor whose slot lets another sensor's ping arrive (more than
/// one transmitter in the slot).
///
/// The sensor array fires the transmitters of a shared slot a known spacing apart and reverses
/// their order every cycle, so a foreign ping's echoes land 2 x spacing earlier or later from
/// one frame of a sensor to its next, while the sensor's own echoes stay where the obstacle
/// is (Borenstein & Koren's alternating-delay "EERUF" idea). A detection of an exposed sensor
/// is confirmed only when the sensor's previous detection lies within `tolerance_m` plus what
/// the drone can close in the meantime; otherwise it is unconfirmed and the obstacle picture
/// keeps the sensor's previous trusted reading. Frames of a slot with one transmitter pass
/// unchanged.

#include <cstdint>

#include "batdeck/core/detection.hpp"

namespace batdeck::hal {

/// How consistent two frames of one sensor must be for an exposed detection to count.
struct CrosstalkSettings {
    float tolerance_m = 0.10F;     ///< an obstacle's range jitter between two frames
    float max_closing_mps = 1.5F;  ///< the drone's top speed plus margin
    float max_gap_s = 0.25F;       ///< an older previous detection confirms nothing

    /// All limits finite and in range.
    [[nodiscard]] constexpr bool valid() const noexcept {
        return tolerance_m >= 0.0F && tolerance_m < 10.0F && max_closing_mps >= 0.0F &&
               max_closing_mps < 100.0F && max_gap_s > 0.0F && max_gap_s < 100.0F;
    }
};

/// The gate's verdict on one detection.
enum class CrosstalkVerdict : std::uint8_t {
    clean,        ///< the slot had one transmitter: nothing foreign could arrive
    confirmed,    ///< exposed, and consistent with the previous frame (or no target)
    unconfirmed,  ///< exposed and inconsistent: maybe another sensor's ping
};

/// One sensor's gate (12 bytes).
class CrosstalkGate {
public:
    constexpr CrosstalkGate() noexcept = default;

    /// Judges `d`, measured at `t_us`; `exposed`: another transmitter shared the slot.
    constexpr CrosstalkVerdict operator()(const Detection& d, std::uint64_t t_us, bool exposed,
                                          const CrosstalkSettings& s) noexcept {
        const bool had = has_last_;
        const float last = last_m_;
        const std::uint64_t last_t = last_us_;
        if (d.valid()) {
            has_last_ = d.target;
            last_m_ = d.distance_m;
            last_us_ = t_us;
        }
        if (!exposed) { return CrosstalkVerdict::clean; }
        if (!d.has_target()) { return CrosstalkVerdict::confirmed; }
        if (!had || t_us < last_t) { return CrosstalkVerdict::unconfirmed; }
        const std::uint64_t gap = t_us - last_t;
        const float gap_s =
            static_cast<float>(static_cast<std::uint32_t>(gap < 0xFFFFFFFFU ? gap : 0xFFFFFFFFU)) *
            1.0e-6F;
        if (!(gap_s <= s.max_gap_s)) { return CrosstalkVerdict::unconfirmed; }
        const float diff = d.distance_m > last ? d.distance_m - last : last - d.distance_m;
        return diff <= s.tolerance_m + s.max_closing_mps * gap_s ? CrosstalkVerdict::confirmed
                                                                 : CrosstalkVerdict::unconfirmed;
    }

    /// Forgets the previous detection.
    constexpr void reset() noexcept {
        has_last_ = false;
        last_m_ = 0.0F;
        last_us_ = 0;
    }

private:
    std::uint64_t last_us_ = 0;
    float last_m_ = 0.0F;
    bool has_last_ = false;
};

}  // namespace batdeck::hal

// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// The adaptive detector's own settings (AdaptiveEchoPipeline; the rest is PipelineSettings).

#include <cstdint>

#include "batdeck/core/fixed.hpp"
#include "batdeck/core/status.hpp"

namespace batdeck {

/// The adaptive detector's own settings (the rest is PipelineSettings).
struct AdaptiveSettings {
    // The thresholds are numbers of noise spreads S above a level (L, S: the typical band
    // maximum and its spread, robust over range), so that they scale with the noise left after
    // the slow-time filter: the same settings hold at K_s = 3 and K_s = 8 (docs/detectors.md).
    float level_spreads = 0.9F;     ///< threshold >= L + 0.9 S (robust over range)
    float peak_spreads = 2.5F;      ///< threshold >= the band's tracked noise peak + 2.5 S
    float cfar_spreads = 1.35F;     ///< threshold >= mean of the leading reference cells + 1.35 S
    float min_threshold = 1500.0F;  ///< LSB; the threshold never goes below
    std::uint16_t calibration_frames = 10;  ///< valid frames before the adaptive rule is used
    std::uint8_t floor_frames = 4;  ///< band updates before a band's peak is trusted; the last
                                    ///< floor_frames calibration frames learn the I/Q window
    std::uint16_t min_mask = 10;    ///< samples never detected: transmit (8 at N = 4) + damping

    /// ok, or why not: bad_threshold (a spread count outside 0 to 64, the minimum not in 0 to full
    /// scale)
    /// or bad_timing (floor_frames 0, or not fewer than calibration_frames).
    [[nodiscard]] constexpr ConfigStatus validate() const noexcept {
        const auto spreads_ok = [](float f) { return f >= 0.0F && f <= 64.0F; };  // NaN fails
        if (!spreads_ok(level_spreads) || !spreads_ok(peak_spreads) || !spreads_ok(cfar_spreads)) {
            return ConfigStatus::bad_threshold;
        }
        if (!(min_threshold > 0.0F && min_threshold < mag16_full_scale)) {
            return ConfigStatus::bad_threshold;
        }
        if (floor_frames == 0 || calibration_frames <= floor_frames) {
            return ConfigStatus::bad_timing;
        }
        return ConfigStatus::ok;
    }
};

}  // namespace batdeck

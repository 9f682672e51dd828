// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Status codes: why a frame was not trusted, why a configuration was refused.

#include <cstdint>

namespace batdeck {

/// Verdict on one input frame. Anything but `ok` means the frame was rejected before it
/// touched any filter state, and a controller must treat it as "no fresh data".
enum class [[nodiscard]] FrameStatus : std::uint8_t{
    ok,            ///< processed; the Detection holds a target or "no target"
    wrong_length,  ///< the frame does not hold the pipeline's sample count
    all_zero,      ///< every sample is zero: a dead bus or a sensor that did not measure
    saturated,     ///< every sample after the ringdown mask is clipped: no usable echo
    non_finite,    ///< a float magnitude is NaN, infinite or negative
    missing,       ///< no frame at all: the sensor port reported an error
};

/// The verdict in words (a static string), for logs.
[[nodiscard]] constexpr const char* to_string(FrameStatus s) noexcept {
    switch (s) {
        case FrameStatus::ok: return "ok";
        case FrameStatus::wrong_length: return "wrong sample count";
        case FrameStatus::all_zero: return "all-zero frame";
        case FrameStatus::saturated: return "saturated frame";
        case FrameStatus::non_finite: return "non-finite or negative magnitude";
        case FrameStatus::missing: return "no frame";
    }
    return "unknown";
}

/// Verdict on a runtime configuration. Values fixed at compile time are checked with
/// static_assert instead; these are the ones a user may set from a file or a parameter.
/// [[nodiscard]]: a refused setting keeps the previous one, and the caller must know.
enum class [[nodiscard]] ConfigStatus : std::uint8_t{
    ok,
    bad_operating_frequency,  ///< f_op not finite or outside 20 kHz .. 250 kHz
    bad_odr_divider,          ///< ODR divider not 2, 4 or 8
    bad_speed_of_sound,       ///< c not finite or outside 250 .. 450 m/s
    bad_threshold,            ///< threshold not finite, not positive or above full scale
    bad_distance_band,        ///< controller distances not finite, negative or misordered
    bad_speed_limit,          ///< controller speeds, rates or gains not finite or negative
    bad_timing,               ///< periods/timeouts not positive; calibration <= floor frames
    bad_mask,                 ///< adaptive min_mask not below the frame's sample count
};

/// The cause with the valid range, in words (a static string).
[[nodiscard]] constexpr const char* to_string(ConfigStatus s) noexcept {
    switch (s) {
        case ConfigStatus::ok: return "ok";
        case ConfigStatus::bad_operating_frequency:
            return "operating frequency must be finite and within 20 kHz .. 250 kHz";
        case ConfigStatus::bad_odr_divider: return "ODR divider must be 2, 4 or 8";
        case ConfigStatus::bad_speed_of_sound:
            return "speed of sound must be finite and within 250 .. 450 m/s";
        case ConfigStatus::bad_threshold:
            return "threshold must be finite, positive and below the magnitude full scale "
                   "(adaptive: spreads 0..64, min threshold likewise)";
        case ConfigStatus::bad_distance_band:
            return "controller distances must be finite, positive and stop < turn <= free range";
        case ConfigStatus::bad_speed_limit:
            return "controller speeds, yaw rates, gains and acceleration limits must be finite "
                   "and positive";
        case ConfigStatus::bad_timing:
            return "exploration period and data timeout must be finite and positive; adaptive "
                   "calibration frames must exceed floor frames (at least 1)";
        case ConfigStatus::bad_mask:
            return "adaptive min mask must be below the frame's sample count N";
    }
    return "unknown";
}

}  // namespace batdeck

// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Sample index <-> one-way distance for the ICU-30201 (paper: "Sensor Characterization").
///
/// The sensor samples its baseband at ODR = f_op / N. A sample index is a round-trip time,
/// so one sample covers c * N / (2 * f_op) metres one way: 13.72 mm at 50 kHz, N = 4 and
/// c = 343 m/s. f_op differs per sensor (it is calibrated at start-up), so it is carried in
/// the configuration, never hard-coded.

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "batdeck/core/status.hpp"

namespace batdeck {

/// Output-data-rate divider N of the ICU-30201 (ODR = f_op / N).
enum class OdrDivider : std::uint8_t { div2 = 2, div4 = 4, div8 = 8 };

/// The divider's value N (2, 4 or 8).
[[nodiscard]] constexpr unsigned divisor(OdrDivider n) noexcept { return static_cast<unsigned>(n); }

/// SonicLib's code for the divider: CH_ODR_FREQ_DIV_2/4/8 are 6/5/4.
[[nodiscard]] constexpr std::uint8_t soniclib_odr_code(OdrDivider n) noexcept {
    switch (n) {
        case OdrDivider::div2: return 6;
        case OdrDivider::div4: return 5;
        case OdrDivider::div8: return 4;
    }
    return 5;
}

/// Group delay of the receive chain's CIC decimator in samples, as TDK's driver subtracts
/// it before converting to range: 5, 4, 3 samples for N = 2, 4, 8.
[[nodiscard]] constexpr unsigned cic_delay_samples(OdrDivider n) noexcept {
    switch (n) {
        case OdrDivider::div2: return 5;
        case OdrDivider::div4: return 4;
        case OdrDivider::div8: return 3;
    }
    return 4;
}

/// Divider from a plain number (a command line, a log header); false when it is not 2/4/8.
[[nodiscard]] constexpr bool odr_divider_from(unsigned n, OdrDivider& out) noexcept {
    switch (n) {
        case 2: out = OdrDivider::div2; return true;
        case 4: out = OdrDivider::div4; return true;
        case 8: out = OdrDivider::div8; return true;
        default: return false;
    }
}

/// Speed of sound used by SonicLib (no temperature compensation).
inline constexpr float default_speed_of_sound_mps = 343.0F;

/// Speed of sound in dry air: 331.3 m/s * sqrt(1 + T / 273.15 K); 343.2 m/s at 20 °C.
[[nodiscard]] inline float speed_of_sound_mps(float air_celsius) noexcept {
    return 331.3F * std::sqrt(1.0F + air_celsius / 273.15F);
}

/// How sample indices map to time and distance for one sensor configuration.
struct SampleGeometry {
    /// The sensor's operating frequency f_op, Hz (the calibrated value, ch_get_frequency).
    float f_op_hz = 50000.0F;
    /// ODR divider N: one sample every N periods of f_op.
    OdrDivider odr = OdrDivider::div4;
    /// Speed of sound, m/s (343 m/s at 20 °C; see speed_of_sound_mps()).
    float speed_of_sound_mps = default_speed_of_sound_mps;
    bool cic_correction = true;  ///< subtract the CIC delay before converting to range

    /// Samples per second: f_op / N.
    [[nodiscard]] constexpr float sample_rate_hz() const noexcept {
        return f_op_hz / static_cast<float>(divisor(odr));
    }
    /// Seconds per sample: N / f_op.
    [[nodiscard]] constexpr float sample_period_s() const noexcept {
        return static_cast<float>(divisor(odr)) / f_op_hz;
    }
    /// One-way distance covered by one sample: c * N / (2 * f_op).
    [[nodiscard]] constexpr float metres_per_sample() const noexcept {
        return speed_of_sound_mps * static_cast<float>(divisor(odr)) / (2.0F * f_op_hz);
    }
    /// Samples subtracted for the CIC delay (0 when the correction is off).
    [[nodiscard]] constexpr float delay_samples() const noexcept {
        return cic_correction ? static_cast<float>(cic_delay_samples(odr)) : 0.0F;
    }
    /// One-way distance of a (possibly fractional) sample index; never negative.
    [[nodiscard]] constexpr float distance_m(float index) const noexcept {
        const float k = index - delay_samples();
        return k > 0.0F ? k * metres_per_sample() : 0.0F;
    }
    /// Fractional sample index at which an echo from `distance` arrives.
    [[nodiscard]] constexpr float index_at(float distance) const noexcept {
        return distance / metres_per_sample() + delay_samples();
    }
    /// Range covered by `samples` samples (no delay correction): 4.66 m for 340 at N = 4.
    [[nodiscard]] constexpr float range_m(std::size_t samples) const noexcept {
        return static_cast<float>(samples) * metres_per_sample();
    }
    /// Time the sensor listens to record `samples` samples: 27.2 ms for 340 at 12.5 kHz.
    [[nodiscard]] constexpr float listen_time_s(std::size_t samples) const noexcept {
        return static_cast<float>(samples) * sample_period_s();
    }

    /// ok, or which field is out of range (f_op 20..250 kHz, N 2/4/8, speed of sound 250..450 m/s).
    [[nodiscard]] constexpr ConfigStatus validate() const noexcept {
        // Comparisons written so that NaN fails them.
        if (!(f_op_hz >= 20000.0F && f_op_hz <= 250000.0F)) {
            return ConfigStatus::bad_operating_frequency;
        }
        OdrDivider check{};
        if (!odr_divider_from(divisor(odr), check)) { return ConfigStatus::bad_odr_divider; }
        if (!(speed_of_sound_mps >= 250.0F && speed_of_sound_mps <= 450.0F)) {
            return ConfigStatus::bad_speed_of_sound;
        }
        return ConfigStatus::ok;
    }
};

}  // namespace batdeck

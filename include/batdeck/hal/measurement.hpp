// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// One ICU-30201 measurement as the HAL configures it (paper: "Hardware Setup").
///
/// How the fields map onto TDK's SonicLib (the driver every ICU user links; batdeck does not
/// ship it):
/// | field            | SonicLib                                                          |
/// |------------------|-------------------------------------------------------------------|
/// | odr              | `ch_meas_init(..., odr)` with CH_ODR_FREQ_DIV_2/4/8 = codes 6/5/4  |
/// | tx_cycles        | `ch_meas_add_segment_tx(..., cycles = 512 MUTCLK, ...)`            |
/// | damping_cycles   | the active ringdown-damping segment (45 MUTCLK cycles)             |
/// | samples          | `ch_meas_add_segment_rx(..., samples, gain_reduce, atten, ...)`    |
/// | (write)          | `ch_meas_write_config`                                             |
/// | period_ms        | the trigger timer (33 Hz in the paper)                              |
/// | read             | `ch_get_iq_data(dev, buf, 0, samples, mode)` or amplitudes         |
/// | f_op             | `ch_get_frequency` after calibration (differs per sensor)           |
/// MUTCLK runs at 16 x f_op, so 512 cycles are 32 f_op periods (0.64 ms at 50 kHz).

#include <cstdint>

#include "batdeck/core/sample_format.hpp"
#include "batdeck/core/units.hpp"

namespace batdeck::hal {

using batdeck::SampleFormat;

/// The ICU-30201 delivers at most 340 samples per measurement.
inline constexpr std::uint16_t icu30201_max_samples = 340;

/// What one measurement transmits and records; `validate()` checks it and the sensing loops'
/// `start()` refuse an invalid one. Defaults: the paper's settings.
struct MeasurementConfig {
    float f_op_hz = 50000.0F;                ///< nominal; the port reports the calibrated value
    OdrDivider odr = OdrDivider::div4;       ///< sample rate = f_op / divider (12.5 kHz at 50 kHz)
    std::uint16_t samples = 340;             ///< samples per frame, 1..340
    std::uint16_t tx_cycles = 512;           ///< transmit burst, MUTCLK cycles
    std::uint16_t damping_cycles = 45;       ///< active ringdown damping, MUTCLK cycles
    std::uint16_t period_ms = 30;            ///< one measurement every period (33 Hz)
    std::uint16_t ready_timeout_ms = 50;     ///< data-ready wait before reporting a timeout
    SampleFormat format = SampleFormat::iq;  ///< I/Q pairs or on-sensor amplitudes

    /// Time the sensor listens for `samples` samples.
    [[nodiscard]] constexpr float listen_time_s() const noexcept {
        return static_cast<float>(samples) * static_cast<float>(divisor(odr)) / f_op_hz;
    }
};

/// Why a MeasurementConfig is invalid; each cause has its own value.
enum class [[nodiscard]] MeasurementConfigStatus : std::uint8_t{
    ok,
    bad_geometry,      ///< f_op or ODR divider out of range (see SampleGeometry::validate)
    bad_sample_count,  ///< 0 or above the sensor's 340
    bad_transmit,      ///< transmit length 0 or above 4095 MUTCLK cycles, damping above 255
    bad_period,        ///< shorter than the listening time, or above 10 s
    bad_timeout,       ///< 0 or above 10 s
};

/// The cause with the valid range, in words (a static string).
[[nodiscard]] constexpr const char* to_string(MeasurementConfigStatus s) noexcept {
    switch (s) {
        case MeasurementConfigStatus::ok: return "ok";
        case MeasurementConfigStatus::bad_geometry:
            return "f_op must be 20..250 kHz and the ODR divider 2, 4 or 8";
        case MeasurementConfigStatus::bad_sample_count: return "sample count must be 1..340";
        case MeasurementConfigStatus::bad_transmit:
            return "transmit must be 1..4095 MUTCLK cycles and damping at most 255";
        case MeasurementConfigStatus::bad_period:
            return "period must cover the listening time and be at most 10 s";
        case MeasurementConfigStatus::bad_timeout: return "ready timeout must be 1 ms .. 10 s";
    }
    return "unknown";
}

/// ok, or the first invalid field group in the order of MeasurementConfigStatus.
[[nodiscard]] constexpr MeasurementConfigStatus validate(const MeasurementConfig& c) noexcept {
    SampleGeometry g;
    g.f_op_hz = c.f_op_hz;
    g.odr = c.odr;
    if (g.validate() != ConfigStatus::ok) { return MeasurementConfigStatus::bad_geometry; }
    if (c.samples == 0 || c.samples > icu30201_max_samples) {
        return MeasurementConfigStatus::bad_sample_count;
    }
    if (c.tx_cycles == 0 || c.tx_cycles > 4095 || c.damping_cycles > 255) {
        return MeasurementConfigStatus::bad_transmit;
    }
    if (c.period_ms > 10000 || static_cast<float>(c.period_ms) * 1.0e-3F < c.listen_time_s()) {
        return MeasurementConfigStatus::bad_period;
    }
    if (c.ready_timeout_ms == 0 || c.ready_timeout_ms > 10000) {
        return MeasurementConfigStatus::bad_timeout;
    }
    return MeasurementConfigStatus::ok;
}

}  // namespace batdeck::hal

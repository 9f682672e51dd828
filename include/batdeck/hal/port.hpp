// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// The thin HAL: what a sensor port must offer, as a C++20 concept (no virtual calls).
///
/// Firmware supplies a port over SonicLib and the Crazyflie deck SPI (mode 3, 12 MHz:
/// spiBeginTransaction / spiExchange / spiEndTransaction, data-ready on INT1, active low);
/// host tools supply a recording or a simulator. The sensing loop drives any of them:
///
///   configure(config)   ch_meas_init + ch_meas_add_segment_tx/rx + ch_meas_write_config;
///                       also checks the sensor answers (SonicLib's ch_group_start).
///   trigger()           start one measurement (ch_group_trigger, or the next timer tick)
///   wait_ready(ms)      block until INT1 signals data-ready, or report a timeout
///   read(frame)         ch_get_iq_data / amplitude read into the caller's buffer; returns
///                       how many samples came and when the measurement was taken
///   operating_frequency_hz()  the sensor's calibrated f_op (ch_get_frequency)
///   now_us()            the port's clock (firmware: usecTimestamp; replay: recording time)

#include <concepts>
#include <cstdint>
#include <span>

#include "batdeck/core/iq_sample.hpp"
#include "batdeck/hal/measurement.hpp"

namespace batdeck::hal {

/// [[nodiscard]]: every port call can fail, and a failure must reach the controller.
enum class [[nodiscard]] PortStatus : std::uint8_t{
    ok,
    timeout,         ///< no data-ready within the timeout
    bus_error,       ///< SPI transfer failed or the sensor did not answer
    wrong_length,    ///< the sensor delivered another sample count than configured
    not_configured,  ///< a measurement was requested before a successful configure
    end_of_data,     ///< a recording has no more frames (host ports only)
    bad_config,      ///< configure() refused the measurement settings
};

/// The status's name (a static string), for logs.
[[nodiscard]] constexpr const char* to_string(PortStatus s) noexcept {
    switch (s) {
        case PortStatus::ok: return "ok";
        case PortStatus::timeout: return "timeout";
        case PortStatus::bus_error: return "bus error";
        case PortStatus::wrong_length: return "wrong length";
        case PortStatus::not_configured: return "not configured";
        case PortStatus::end_of_data: return "end of data";
        case PortStatus::bad_config: return "bad configuration";
    }
    return "unknown";
}

/// What one read delivered.
struct ReadResult {
    PortStatus status = PortStatus::ok;  ///< ok, or why nothing usable was read
    std::uint16_t samples = 0;           ///< samples written into the caller's buffer
    std::uint64_t timestamp_us = 0;      ///< when the measurement was taken (port clock)
};

/// A port that delivers frames of `Sample` (IqSample or std::uint16_t amplitudes).
template <class P, class Sample>
concept SensorPort = requires(P& p, const MeasurementConfig& config, std::span<Sample> frame,
                              std::uint32_t timeout_ms) {
    { p.configure(config) } -> std::same_as<PortStatus>;
    { p.trigger() } -> std::same_as<PortStatus>;
    { p.wait_ready(timeout_ms) } -> std::same_as<PortStatus>;
    { p.read(frame) } -> std::same_as<ReadResult>;
    { p.operating_frequency_hz() } -> std::convertible_to<float>;
    { p.now_us() } -> std::same_as<std::uint64_t>;
};

template <class P>
concept IqPort = SensorPort<P, IqSample>;

template <class P>
concept AmplitudePort = SensorPort<P, std::uint16_t>;

}  // namespace batdeck::hal

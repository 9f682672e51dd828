// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// The ICU-30201 sensor port: batdeck's HAL (`batdeck::hal::IqPort`) over a tiny "bus".
///
/// The port holds the logic (validation, the MeasurementConfig -> SonicLib mapping, state,
/// status codes, timestamps); the bus is a one-to-one wrapper of the few SonicLib calls it
/// needs. On the drone the bus is `SoniclibBus` (soniclib_bus.hpp); in tests it is a fake.
/// Neither this header nor the bus concept needs SonicLib's or the firmware's headers.

#include <concepts>
#include <cstdint>
#include <span>

#include "batdeck/core/iq_sample.hpp"
#include "batdeck/core/units.hpp"
#include "batdeck/hal/measurement.hpp"
#include "batdeck/hal/port.hpp"

namespace batdeck_cf {

/// One measurement in SonicLib's terms, as the port asks the bus to program it.
struct IcuMeasurement {
    std::uint8_t odr_code = 5;      ///< ch_odr_t: CH_ODR_FREQ_DIV_2/4/8 = 6/5/4
    std::uint16_t tx_cycles = 512;  ///< ch_meas_add_segment_tx(num_cycles)
    std::uint16_t samples = 340;    ///< receive samples, all segments together
    bool optimize_ringdown = true;  ///< ch_meas_optimize: SonicLib's active ringdown damping

    friend constexpr bool operator==(const IcuMeasurement&, const IcuMeasurement&) = default;
};

/// What `wait_data_ready` saw.
enum class BusWait : std::uint8_t { ready, timeout, error };

/// The bus under the port: SonicLib and the board, nothing else.
template <class B>
concept IcuBus = requires(B& b, const IcuMeasurement& m, batdeck::IqSample* dst, std::uint16_t n,
                          std::uint32_t timeout_ms) {
    { b.open() } -> std::same_as<bool>;  ///< bring the sensor up (once): program, calibrate
    { b.write_measurement(m) } -> std::same_as<bool>;            ///< program one measurement
    { b.trigger() } -> std::same_as<bool>;                       ///< start one measurement
    { b.wait_data_ready(timeout_ms) } -> std::same_as<BusWait>;  ///< INT1 data-ready
    { b.read_iq(dst, n) } -> std::same_as<bool>;                 ///< n I/Q pairs from sample 0
    { b.frequency_hz() } -> std::same_as<std::uint32_t>;         ///< calibrated f_op
    { b.now_us() } -> std::same_as<std::uint64_t>;               ///< microsecond clock
};

/// The SonicLib measurement for a batdeck MeasurementConfig.
[[nodiscard]] constexpr IcuMeasurement
to_icu_measurement(const batdeck::hal::MeasurementConfig& c) noexcept {
    IcuMeasurement m;
    m.odr_code = batdeck::soniclib_odr_code(c.odr);
    m.tx_cycles = c.tx_cycles;
    m.samples = c.samples;
    // SonicLib has no call that takes a damping length: its transmit optimisation measures
    // the transducer and inserts the damping segments itself. damping_cycles = 0 turns it off.
    m.optimize_ringdown = c.damping_cycles > 0;
    return m;
}

/// Plausible calibrated operating frequencies; anything else means no (calibrated) sensor.
inline constexpr std::uint32_t min_f_op_hz = 20000;
inline constexpr std::uint32_t max_f_op_hz = 250000;

template <IcuBus Bus>
class IcuPort {
public:
    explicit IcuPort(Bus& bus) noexcept : bus_(bus) {}

    /// Brings the sensor up on first use, then programs the measurement. Only I/Q frames
    /// (SampleFormat::iq) are supported: this port is an IqPort.
    batdeck::hal::PortStatus configure(const batdeck::hal::MeasurementConfig& c) noexcept {
        using batdeck::hal::PortStatus;
        configured_ = false;
        if (batdeck::hal::validate(c) != batdeck::hal::MeasurementConfigStatus::ok ||
            c.format != batdeck::hal::SampleFormat::iq) {
            return PortStatus::bad_config;
        }
        if (!opened_) {
            if (!bus_.open()) { return PortStatus::bus_error; }
            opened_ = true;
        }
        if (!bus_.write_measurement(to_icu_measurement(c))) { return PortStatus::bus_error; }
        const std::uint32_t f = bus_.frequency_hz();
        if (f < min_f_op_hz || f > max_f_op_hz) { return PortStatus::bus_error; }
        f_op_hz_ = static_cast<float>(f);
        samples_ = c.samples;
        configured_ = true;
        return PortStatus::ok;
    }

    /// Starts one measurement; its timestamp is the trigger time.
    batdeck::hal::PortStatus trigger() noexcept {
        using batdeck::hal::PortStatus;
        if (!configured_) { return PortStatus::not_configured; }
        trigger_us_ = bus_.now_us();
        return bus_.trigger() ? PortStatus::ok : PortStatus::bus_error;
    }

    /// Starts one receive-only measurement in sync with another sensor's transmission
    /// (pitch-catch: SonicLib's triggered receive-only mode), only with a bus that has
    /// `listen()`; the array calls it right after the transmitter's trigger. Its timestamp is
    /// the listen time.
    batdeck::hal::PortStatus listen_after(std::uint32_t delay_us) noexcept requires
        requires(Bus& b) {
        { b.listen() } -> std::same_as<bool>;
    }
    {
        using batdeck::hal::PortStatus;
        (void)delay_us;  // in sync: the group's hardware trigger, no delay
        if (!configured_) { return PortStatus::not_configured; }
        trigger_us_ = bus_.now_us();
        return bus_.listen() ? PortStatus::ok : PortStatus::bus_error;
    }

    batdeck::hal::PortStatus wait_ready(std::uint32_t timeout_ms) noexcept {
        using batdeck::hal::PortStatus;
        if (!configured_) { return PortStatus::not_configured; }
        switch (bus_.wait_data_ready(timeout_ms)) {
            case BusWait::ready: return PortStatus::ok;
            case BusWait::timeout: return PortStatus::timeout;
            case BusWait::error: return PortStatus::bus_error;
        }
        return PortStatus::bus_error;
    }

    /// Reads the configured number of samples into the front of `frame`.
    batdeck::hal::ReadResult read(std::span<batdeck::IqSample> frame) noexcept {
        using batdeck::hal::PortStatus;
        batdeck::hal::ReadResult r;
        if (!configured_) {
            r.status = PortStatus::not_configured;
            return r;
        }
        if (frame.size() < samples_) {
            r.status = PortStatus::wrong_length;
            return r;
        }
        if (!bus_.read_iq(frame.data(), samples_)) {
            r.status = PortStatus::bus_error;
            return r;
        }
        r.samples = samples_;
        r.timestamp_us = trigger_us_;
        return r;
    }

    [[nodiscard]] float operating_frequency_hz() const noexcept { return f_op_hz_; }
    [[nodiscard]] std::uint64_t now_us() noexcept { return bus_.now_us(); }
    [[nodiscard]] bool configured() const noexcept { return configured_; }

private:
    Bus& bus_;
    float f_op_hz_ = 0.0F;
    std::uint64_t trigger_us_ = 0;
    std::uint16_t samples_ = 0;
    bool opened_ = false;
    bool configured_ = false;
};

}  // namespace batdeck_cf

// SPDX-License-Identifier: Apache-2.0
// SoniclibBus: the SonicLib calls of the BatDeck's sensor port.
//
// Compiled in the firmware against the user's SonicLib, and in CI against the stub headers in
// examples/crazyflie/ci/stubs (same names and signatures, no implementation).

#include "soniclib_bus.hpp"

#include <cstddef>

extern "C" {
#include "usec_time.h"  // firmware header without extern "C" guards
}
#include <invn/soniclib/soniclib.h>

#include "batdeck_icu_bsp.h"

namespace batdeck_cf {

static_assert(sizeof(ch_iq_sample_t) == sizeof(batdeck::IqSample) &&
                  offsetof(ch_iq_sample_t, q) == offsetof(batdeck::IqSample, q) &&
                  offsetof(ch_iq_sample_t, i) == offsetof(batdeck::IqSample, i),
              "batdeck::IqSample must have SonicLib's ch_iq_sample_t layout: frames are read "
              "in place");

namespace {

// ---- Measurement programming: the part of this file NOT YET VERIFIED ON HARDWARE -----------
// SonicLib exposes the measurement as a queue of segments. The transmit pulse shape and the
// short low-gain receive segment that follows the burst are the values of TDK's ICU example
// applications (pulse width 3, phase 8; 1 sample at gain reduction 24 with attenuation);
// check them against your sensor's configuration (e.g. an export of TDK's SonicLink tool)
// before flying. The first receive segment's sample counts towards MeasurementConfig.samples.
constexpr std::uint8_t tx_pulse_width = 3;
constexpr std::uint8_t tx_phase = 8;
constexpr std::uint16_t rx_low_gain_samples = 1;
constexpr std::uint8_t rx_low_gain_reduce = 24;
constexpr std::uint8_t rx_low_gain_atten = 1;
constexpr std::uint8_t rx_gain_reduce = 0;  // full gain for the echoes
constexpr std::uint8_t rx_atten = 0;
constexpr std::uint8_t meas = CH_DEFAULT_MEAS_NUM;

}  // namespace

ch_dev_t* SoniclibBus::dev() const noexcept { return batdeck_bsp_device(sensor_); }

bool SoniclibBus::open() noexcept { return batdeck_bsp_open() == 0; }

bool SoniclibBus::write_measurement(const IcuMeasurement& m) noexcept {
    if (m.samples <= rx_low_gain_samples) { return false; }
    ch_dev_t* const d = dev();
    ch_meas_config_t config{};
    config.odr = static_cast<ch_odr_t>(m.odr_code);
    config.meas_period = 0;  // triggered by the app task every period, not free-running
    config.mode = CH_MEAS_MODE_ACTIVE;

    unsigned err = ch_meas_init(d, meas, &config, nullptr);
    err |= static_cast<unsigned>(batdeck_bsp_algo_configure(sensor_, meas));
    err |= ch_meas_add_segment_tx(d, meas, m.tx_cycles, tx_pulse_width, tx_phase, 0);
    err |= ch_meas_add_segment_rx(d, meas, rx_low_gain_samples, rx_low_gain_reduce,
                                  rx_low_gain_atten, 0);
    err |=
        ch_meas_add_segment_rx(d, meas, static_cast<std::uint16_t>(m.samples - rx_low_gain_samples),
                               rx_gain_reduce, rx_atten, 1);  // data-ready when done
    err |= ch_meas_write_config(d);
    if (err == 0 && m.optimize_ringdown) {
        // SonicLib's active ringdown damping: re-measures the transducer (about 250 ms) and
        // inserts tuned transmit segments into the queue just written.
        err |= ch_meas_optimize(d, nullptr, nullptr);
    }
    err |= ch_meas_set_iq_output(d, meas, CH_OUTPUT_IQ);
    err |= static_cast<unsigned>(batdeck_bsp_algo_apply(sensor_));
    err |= ch_set_interrupt_mode(d, CH_INTERRUPT_MODE_PULSE);  // INT1 pulses low: EXTI edge
    ch_set_trigger_type(d, CH_TRIGGER_TYPE_SW);                // trigger over SPI, INT1 stays in
    err |= ch_set_mode(d, CH_MODE_TRIGGERED_TX_RX);            // last: the sensor is live
    // The frame is read from sample 0: the sensor must deliver at least what was asked for.
    return err == 0 && ch_meas_get_num_samples(d, meas) >= m.samples;
}
// ---- end of the part not yet verified on hardware ---------------------------------------------

bool SoniclibBus::trigger() noexcept {
    batdeck_bsp_clear_ready(sensor_);
    ch_trigger(dev());
    return true;
}

BusWait SoniclibBus::wait_data_ready(std::uint32_t timeout_ms) noexcept {
    switch (batdeck_bsp_wait_ready(sensor_, timeout_ms)) {
        case 0: return BusWait::ready;
        case 1: return BusWait::timeout;
        default: return BusWait::error;
    }
}

bool SoniclibBus::read_iq(batdeck::IqSample* dst, std::uint16_t n) noexcept {
    // Layout-compatible (asserted above); the bytes arrive by SPI DMA, so `dst` must not be in
    // CCM RAM (the app's frame buffer is a plain global in main RAM).
    auto* const out = reinterpret_cast<ch_iq_sample_t*>(dst);  // NOLINT: same layout
    return ch_get_iq_data(dev(), out, 0, n, CH_IO_MODE_BLOCK) == 0;
}

std::uint32_t SoniclibBus::frequency_hz() noexcept { return ch_get_frequency(dev()); }

std::uint64_t SoniclibBus::now_us() noexcept { return usecTimestamp(); }

}  // namespace batdeck_cf

// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// The bus of the BatDeck's sensor port on the drone: a one-to-one wrapper of the SonicLib
/// calls `IcuPort` needs, plus the board glue of icu_bsp.c. This header needs neither
/// SonicLib's nor the firmware's headers; soniclib_bus.cpp does.

#include <cstdint>

#include "batdeck/core/iq_sample.hpp"
#include "icu_port.hpp"

extern "C" {
typedef struct ch_dev_t ch_dev_t;  // SonicLib's device (soniclib.h)
}

namespace batdeck_cf {

class SoniclibBus {
public:
    /// The bus of sensor `sensor` of the deck (SonicLib's dev_num, 0 .. BATDECK_SENSOR_COUNT-1).
    explicit constexpr SoniclibBus(std::uint8_t sensor = 0) noexcept : sensor_(sensor) {}

    /// Board and bring-up of every sensor of the deck, once (icu_bsp.c: ch_group_init, ch_init,
    /// ch_group_start).
    bool open() noexcept;
    /// ch_meas_init, the segments, ch_meas_write_config, [ch_meas_optimize], triggered mode.
    bool write_measurement(const IcuMeasurement& m) noexcept;
    /// ch_trigger (software trigger over SPI).
    bool trigger() noexcept;
    /// INT1 data-ready, via the EXTI callback's semaphore (icu_bsp.c).
    BusWait wait_data_ready(std::uint32_t timeout_ms) noexcept;
    /// ch_get_iq_data(dev, dst, 0, n, CH_IO_MODE_BLOCK): SPI DMA straight into `dst`.
    bool read_iq(batdeck::IqSample* dst, std::uint16_t n) noexcept;
    /// ch_get_frequency: the calibrated operating frequency.
    std::uint32_t frequency_hz() noexcept;
    /// usecTimestamp.
    std::uint64_t now_us() noexcept;

private:
    ::ch_dev_t* dev() const noexcept;
    std::uint8_t sensor_;
};

static_assert(IcuBus<SoniclibBus>);

}  // namespace batdeck_cf

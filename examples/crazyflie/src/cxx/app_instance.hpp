// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// The app's objects on the drone: the SonicLib buses, the sensor ports and the app, in static
/// storage, constructed by `create_app` (called once from appMain). No firmware header needed.
///
/// One ICU-30201 without the Multi-ranger (the defaults): the paper's app, `OaApp` (the
/// sensing loop). BATDECK_SENSOR_COUNT = 2..4 or BATDECK_MULTIRANGER = 1: `SpatialApp` (the
/// sensor array with its firing schedule, the obstacle picture fusing the Multi-ranger's ranges,
/// the direction-aware controller). Both are settings in EXTRA_CFLAGS (README.md).

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "batdeck/hal/schedule.hpp"
#include "icu_port.hpp"
#include "oa_app.hpp"
#include "soniclib_bus.hpp"
#include "spatial_app.hpp"

#ifndef BATDECK_SENSOR_COUNT
#define BATDECK_SENSOR_COUNT 1
#endif
#ifndef BATDECK_MULTIRANGER
#define BATDECK_MULTIRANGER 0
#endif
// where sensor k looks, degrees (unset: the defaults of deck_mount)
#ifndef BATDECK_S0_YAW_DEG
#define BATDECK_S0_YAW_DEG -1000.0F
#endif
#ifndef BATDECK_S1_YAW_DEG
#define BATDECK_S1_YAW_DEG -1000.0F
#endif
#ifndef BATDECK_S2_YAW_DEG
#define BATDECK_S2_YAW_DEG -1000.0F
#endif
#ifndef BATDECK_S3_YAW_DEG
#define BATDECK_S3_YAW_DEG -1000.0F
#endif
#if BATDECK_SENSOR_COUNT > 1 || BATDECK_MULTIRANGER
#define BATDECK_SPATIAL_APP 1
#else
#define BATDECK_SPATIAL_APP 0
#endif

namespace batdeck_cf {

using SensorPort = IcuPort<SoniclibBus>;
static_assert(batdeck::hal::IqPort<SensorPort>, "the BatDeck port must be a batdeck IqPort");

/// ICU-30201s on the deck.
inline constexpr std::size_t sensor_count = BATDECK_SENSOR_COUNT;
/// The Multi-ranger's ranges are fused (when the deck is detected at start).
inline constexpr bool use_multiranger = BATDECK_MULTIRANGER != 0;

/// Where the sensors look (degrees counter-clockwise from forward; BATDECK_S<k>_YAW_DEG
/// overrides): 1 forward; 2 at +-30°; 3 forward, left, right; 4 forward, left, back, right.
/// Each sits 2 cm from the deck's centre along its axis.
[[nodiscard]] inline batdeck::hal::SensorMount deck_mount(std::size_t k) noexcept {
    constexpr float defaults[4][4] = {{0.0F, 0.0F, 0.0F, 0.0F},
                                      {30.0F, -30.0F, 0.0F, 0.0F},
                                      {0.0F, 90.0F, -90.0F, 0.0F},
                                      {0.0F, 90.0F, 180.0F, -90.0F}};
    const float overrides[4] = {BATDECK_S0_YAW_DEG, BATDECK_S1_YAW_DEG, BATDECK_S2_YAW_DEG,
                                BATDECK_S3_YAW_DEG};
    const float yaw = overrides[k] > -1000.0F ? overrides[k] : defaults[sensor_count - 1][k];
    const float a = yaw * 0.0174532925F;
    return batdeck::hal::SensorMount{yaw, 0.02F * std::cos(a), 0.02F * std::sin(a), 50000.0F};
}

#if BATDECK_SPATIAL_APP
using App = SpatialApp<SensorPort, sensor_count>;
extern template class SpatialApp<SensorPort, sensor_count>;
#else
using App = OaApp<SensorPort>;
// The whole app (sensing loop, pipeline, controller, flight rules) is compiled once, in
// app_instance.cpp, which CI builds for the M4 without the firmware.
extern template class OaApp<SensorPort>;
#endif

/// Constructs the buses, the ports and the app on the first call (later calls return the same
/// app). `seed` seeds the random exploration.
App& create_app(std::uint64_t seed) noexcept;

/// Static RAM of the objects above, frame buffer included (bytes).
std::size_t app_static_ram_bytes() noexcept;

}  // namespace batdeck_cf

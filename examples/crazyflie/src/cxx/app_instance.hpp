// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// The app's objects on the drone: the SonicLib bus, the sensor port and the OA app, in static
/// storage, constructed by `create_app` (called once from appMain). No firmware header needed.

#include <cstddef>
#include <cstdint>

#include "icu_port.hpp"
#include "oa_app.hpp"
#include "soniclib_bus.hpp"

namespace batdeck_cf {

using SensorPort = IcuPort<SoniclibBus>;
using App = OaApp<SensorPort>;

static_assert(batdeck::hal::IqPort<SensorPort>, "the BatDeck port must be a batdeck IqPort");

// The whole app (sensing loop, pipeline, controller, flight rules) is compiled once, in
// app_instance.cpp, which CI builds for the M4 without the firmware.
extern template class OaApp<SensorPort>;

/// Constructs the bus, the port and the app on the first call (later calls return the same
/// app). `seed` seeds the random exploration.
App& create_app(std::uint64_t seed) noexcept;

/// Static RAM of the objects above, frame buffer included (bytes).
std::size_t app_static_ram_bytes() noexcept;

}  // namespace batdeck_cf

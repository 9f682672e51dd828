// SPDX-License-Identifier: Apache-2.0
// Static storage of the BatDeck app and its construction (no firmware header: built in CI).

#include "app_instance.hpp"

#include <array>
#include <span>

#include "batdeck/core/iq_sample.hpp"
#include "static_slot.hpp"

namespace batdeck_cf {

#if BATDECK_SPATIAL_APP
template class SpatialApp<SensorPort, sensor_count>;
#else
template class OaApp<SensorPort>;
#endif

namespace {

// The SPI DMA writes the I/Q block straight into this buffer, so it must not be in CCM RAM:
// a plain zero-initialised global is in .bss, in main RAM. 340 x 4 B = 1360 B (shared by the
// sensors, which are read one after the other).
alignas(4) constinit std::array<batdeck::IqSample, App::samples> frame_buffer{};

constinit StaticSlot<SoniclibBus> bus_slots[sensor_count];
constinit StaticSlot<SensorPort> port_slots[sensor_count];
constinit StaticSlot<App> app_slot;

}  // namespace

App& create_app(std::uint64_t seed) noexcept {
    if (App* const app = app_slot.get(); app != nullptr) { return *app; }
    SensorPort* ports[sensor_count]{};
    for (std::size_t k = 0; k < sensor_count; ++k) {
        SoniclibBus& bus = bus_slots[k].emplace(static_cast<std::uint8_t>(k));
        ports[k] = &port_slots[k].emplace(bus);
    }
    const std::span<batdeck::IqSample, App::samples> frame(frame_buffer);
#if BATDECK_SPATIAL_APP
    return app_slot.emplace(ports, frame, seed);
#else
    return app_slot.emplace(*ports[0], frame, seed);
#endif
}

std::size_t app_static_ram_bytes() noexcept {
    return sizeof(frame_buffer) + sizeof(bus_slots) + sizeof(port_slots) + sizeof(app_slot);
}

}  // namespace batdeck_cf

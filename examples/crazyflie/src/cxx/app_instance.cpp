// SPDX-License-Identifier: Apache-2.0
// Static storage of the BatDeck app and its construction (no firmware header: built in CI).

#include "app_instance.hpp"

#include <array>
#include <span>

#include "batdeck/core/iq_sample.hpp"
#include "static_slot.hpp"

namespace batdeck_cf {

template class OaApp<SensorPort>;

namespace {

// The SPI DMA writes the I/Q block straight into this buffer, so it must not be in CCM RAM:
// a plain zero-initialised global is in .bss, in main RAM. 340 x 4 B = 1360 B.
alignas(4) constinit std::array<batdeck::IqSample, App::samples> frame_buffer{};

constinit StaticSlot<SoniclibBus> bus_slot;
constinit StaticSlot<SensorPort> port_slot;
constinit StaticSlot<App> app_slot;

}  // namespace

App& create_app(std::uint64_t seed) noexcept {
    if (App* const app = app_slot.get(); app != nullptr) { return *app; }
    SoniclibBus& bus = bus_slot.emplace();
    SensorPort& port = port_slot.emplace(bus);
    return app_slot.emplace(port, std::span<batdeck::IqSample, App::samples>(frame_buffer), seed);
}

std::size_t app_static_ram_bytes() noexcept {
    return sizeof(frame_buffer) + sizeof(bus_slot) + sizeof(port_slot) + sizeof(app_slot);
}

}  // namespace batdeck_cf

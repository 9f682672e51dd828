// A sensor port that is only declared: enough for the compile-fail tests of the sensing loop.
#pragma once
#include <cstdint>
#include <span>

#include "batdeck/hal/port.hpp"

struct DeclaredPort {
    batdeck::hal::PortStatus configure(const batdeck::hal::MeasurementConfig&);
    batdeck::hal::PortStatus trigger();
    batdeck::hal::PortStatus wait_ready(std::uint32_t);
    batdeck::hal::ReadResult read(std::span<batdeck::IqSample>);
    float operating_frequency_hz() const;
    std::uint64_t now_us() const;
};

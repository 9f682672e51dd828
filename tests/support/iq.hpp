// SPDX-License-Identifier: Apache-2.0
// Test helper: I/Q samples from a magnitude and a phase.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "batdeck/core/iq_sample.hpp"

namespace batdeck_test {

/// A sample of magnitude `m` (LSB) at phase `phi`, rounded and clamped to int16.
inline batdeck::IqSample polar(double m, double phi) {
    const double q = std::clamp(std::round(m * std::cos(phi)), -32768.0, 32767.0);
    const double i = std::clamp(std::round(m * std::sin(phi)), -32768.0, 32767.0);
    return batdeck::IqSample{static_cast<std::int16_t>(q), static_cast<std::int16_t>(i)};
}

}  // namespace batdeck_test

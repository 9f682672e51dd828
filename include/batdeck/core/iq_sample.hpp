// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// One baseband sample of the ICU-30201 receive chain, in TDK SonicLib's memory layout.

#include <cstddef>
#include <cstdint>

namespace batdeck {

/// One I/Q pair as the sensor delivers it over SPI: Q first, then I, int16 each, little
/// endian (SonicLib's `ch_iq_sample_t`). Keeping the driver's layout lets a frame read by
/// `ch_get_iq_data` be processed in place, and lets the M4 profile load a pair as one word.
struct IqSample {
    /// Quadrature component, sensor LSB.
    std::int16_t q;
    /// In-phase component, sensor LSB.
    std::int16_t i;

    friend constexpr bool operator==(IqSample, IqSample) = default;
};

static_assert(sizeof(IqSample) == 4, "IqSample must match SonicLib's 4-byte ch_iq_sample_t");
static_assert(alignof(IqSample) == 2, "IqSample must be a plain pair of int16");
static_assert(offsetof(IqSample, q) == 0 && offsetof(IqSample, i) == 2,
              "IqSample must hold Q first, as SonicLib's ch_iq_sample_t");

/// i² + q² without overflow: each square is at most 2^30, the sum at most 2^31 (both
/// components at -32768), so it always fits an unsigned 32-bit integer.
[[nodiscard]] constexpr std::uint32_t squared_magnitude(IqSample s) noexcept {
    const auto qq = static_cast<std::uint32_t>(std::int32_t{s.q} * std::int32_t{s.q});
    const auto ii = static_cast<std::uint32_t>(std::int32_t{s.i} * std::int32_t{s.i});
    return qq + ii;
}

/// True when a component sits at the ADC's limits, i.e. the receive chain clipped.
[[nodiscard]] constexpr bool is_clipped(IqSample s) noexcept {
    constexpr std::int16_t lo = -32767;
    constexpr std::int16_t hi = 32767;
    return s.q <= lo || s.q >= hi || s.i <= lo || s.i >= hi;
}

}  // namespace batdeck

// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Headings and bearings in degrees (body frame: counter-clockwise from forward).

#include <cmath>
#include <type_traits>

namespace batdeck {

/// The smallest absolute difference of two headings, 0..180°, exact for headings within ±720°
/// (what the firing schedule and the obstacle picture accept). The loops are bounded: a value
/// farther out gives a result above 180°, NaN gives NaN (every comparison false), and neither
/// hangs (an unbounded loop never ends on 1e30, since 1e30 - 360 == 1e30). Inlined: the
/// picture calls it per source and sector.
[[nodiscard, gnu::always_inline]] constexpr float heading_difference_deg(float a,
                                                                         float b) noexcept {
    // |d| first, then 360 off while above 180: the same values as wrapping d into
    // [-180, 180] and taking |d| (IEEE subtraction is symmetric in sign), one test fewer; VABS
    // at run time (std::fabs is not constexpr before C++23)
    const auto abs = [](float x) noexcept {
        return std::is_constant_evaluated() ? (x < 0.0F ? -x : x) : std::fabs(x);
    };
    float d = abs(a - b);
    for (int k = 0; k < 4 && d > 180.0F; ++k) { d = abs(d - 360.0F); }
    return d;
}

}  // namespace batdeck

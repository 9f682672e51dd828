// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// I/Q -> magnitude, three ways (paper: "OA Algorithm Implementation", step 1).
///
/// | stage              | result                                   | use                          |
/// |--------------------|------------------------------------------|------------------------------|
/// | `ExactMagnitude`   | floor(sqrt(i² + q²)), uint16             | reproduce `ch_iq_to_amplitude` |
/// | `SqrtfMagnitude`   | sqrtf((float)(i² + q²)), correctly rounded | the reference chain          |
/// | `AlphaMaxBetaMin`  | 0.9604 max + 0.3978 min, |error| <= 3.96 % | cheap estimate, no sqrt      |

#include <cstdint>
#include <type_traits>

#include "batdeck/core/iq_sample.hpp"
#include "batdeck/profile/arch.hpp"

namespace batdeck {

/// Exact integer square root floor(sqrt(n)) for any 32-bit n.
///
/// At run time: a single-precision estimate (relative error < 2^-23, so at most one off for
/// n < 2^32) fixed by one step each way. In constant evaluation: the classic bit-by-bit
/// method. The test suite proves the result for every n in 0 .. 2^31, which covers every
/// possible i² + q².
[[nodiscard]] constexpr std::uint32_t isqrt(std::uint32_t n) noexcept {
    if (std::is_constant_evaluated()) {
        std::uint32_t rem = n;
        std::uint32_t root = 0;
        std::uint32_t bit = std::uint32_t{1} << 30;
        while (bit > rem) { bit >>= 2; }
        while (bit != 0) {
            if (rem >= root + bit) {
                rem -= root + bit;
                root = (root >> 1) + bit;
            } else {
                root >>= 1;
            }
            bit >>= 2;
        }
        return root;
    } else {
        auto r = static_cast<std::uint32_t>(arch::sqrt_f32(static_cast<float>(n)));
        if (r > 65535U) { r = 65535U; }  // float(n) may round up to 2^32
        if (std::uint64_t{r} * r > n) {
            --r;
        } else if (std::uint64_t{r + 1} * (r + 1) <= n) {
            ++r;
        }
        return r;
    }
}

/// Driver-exact magnitude: floor(sqrt(i² + q²)) as uint16, bit for bit what TDK's driver
/// computes with its integer square root. Largest value 46340 (both components -32768).
struct ExactMagnitude {
    /// 16-bit unsigned magnitudes, LSB.
    using value_type = std::uint16_t;
    /// floor(sqrt(i² + q²)).
    [[nodiscard]] constexpr value_type operator()(IqSample s) const noexcept {
        return static_cast<value_type>(isqrt(squared_magnitude(s)));
    }
};

/// Correctly rounded single-precision magnitude: sqrtf of i² + q² converted to float.
/// One VSQRT on the M4F; IEEE-754 makes it identical on every conforming machine. It may
/// differ from the exact integer root by one LSB after truncation, when i² + q² lies just
/// below a perfect square and rounds up on conversion to float.
struct SqrtfMagnitude {
    /// Float magnitudes, LSB.
    using value_type = float;
    /// sqrtf(i² + q²), correctly rounded.
    [[nodiscard]] float operator()(IqSample s) const noexcept {
        return arch::sqrt_f32(static_cast<float>(arch::dual_square_sum(s.q, s.i)));
    }
};

/// Alpha-max-plus-beta-min with the minimax coefficients (alpha = 0.96043387,
/// beta = 0.39782473): relative error within +-3.96 % of sqrt(i² + q²), no square root.
struct AlphaMaxBetaMin {
    /// Float magnitudes, LSB.
    using value_type = float;
    /// Weight of the larger component.
    static constexpr float alpha = 0.96043387F;
    /// Weight of the smaller component.
    static constexpr float beta = 0.39782473F;
    /// Documented (and tested) bound on |estimate / exact - 1|.
    static constexpr float max_relative_error = 0.0396F;

    /// alpha x max(|i|, |q|) + beta x min(|i|, |q|).
    [[nodiscard]] float operator()(IqSample s) const noexcept {
        const std::int32_t aq = s.q < 0 ? -std::int32_t{s.q} : std::int32_t{s.q};
        const std::int32_t ai = s.i < 0 ? -std::int32_t{s.i} : std::int32_t{s.i};
        const auto hi = static_cast<float>(aq > ai ? aq : ai);
        const auto lo = static_cast<float>(aq > ai ? ai : aq);
        return arch::rounded(alpha * hi) + arch::rounded(beta * lo);
    }
};

}  // namespace batdeck

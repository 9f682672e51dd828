// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// A tiny seedable random generator for exploration: PCG32 (O'Neill's PCG-XSH-RR 64/32).
/// Allocation-free, 16 bytes of state, identical sequences on every platform, so a seeded
/// flight (simulated or real) repeats exactly.

#include <cstdint>

namespace batdeck::control {

/// PCG32 (O'Neill's pcg32, XSH RR): a small, seedable random generator with the same stream on
/// every platform, usable in constant expressions; a UniformRandomBitGenerator.
class Pcg32 {
public:
    /// 32 random bits per draw.
    using result_type = std::uint32_t;

    /// A generator on `stream` (any value; streams are independent) started from `seed`.
    constexpr explicit Pcg32(std::uint64_t seed = 0x853C49E6748FEA9BULL,
                             std::uint64_t stream = 0xDA3E39CB94B95BDBULL) noexcept
        : inc_((stream << 1U) | 1U) {
        (void)next();
        state_ += seed;
        (void)next();
    }

    /// The next 32 random bits.
    constexpr result_type operator()() noexcept { return next(); }
    /// Smallest value operator() returns.
    static constexpr result_type min() noexcept { return 0; }
    /// Largest value operator() returns.
    static constexpr result_type max() noexcept { return 0xFFFFFFFFU; }

    /// +1 or -1 with equal probability.
    constexpr int sign() noexcept { return (next() & 0x80000000U) != 0 ? -1 : 1; }

private:
    constexpr result_type next() noexcept {
        const std::uint64_t old = state_;
        state_ = old * 6364136223846793005ULL + inc_;
        const auto xorshifted = static_cast<std::uint32_t>(((old >> 18U) ^ old) >> 27U);
        const auto rot = static_cast<std::uint32_t>(old >> 59U);
        return (xorshifted >> rot) | (xorshifted << ((32U - rot) & 31U));
    }

    std::uint64_t state_ = 0;
    std::uint64_t inc_;
};

}  // namespace batdeck::control

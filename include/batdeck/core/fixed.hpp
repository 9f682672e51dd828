// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// The 16-bit magnitude format of the firmware pipelines and division-free integer rounding.
///
/// State RAM is the scarce resource on the Crazyflie, so the reference pipeline keeps its
/// slow-time state in 16 bits per sample (sizeof is its cost: bench/README.md). A magnitude is stored in half-LSB steps (Q15.1): 0 .. 65535 stands for
/// 0 .. 32767.5 LSB, the int16 full scale. Magnitudes above full scale (both I and Q large,
/// i.e. at the clipping limit anyway) saturate there.

#include <cstdint>

#include "batdeck/profile/assert.hpp"

namespace batdeck {

/// Magnitude in half-LSB steps: value = raw / 2 sensor LSB.
using Mag16 = std::uint16_t;

/// Largest raw Mag16 value (65535 half-LSB steps = 32767.5 LSB).
inline constexpr std::uint32_t mag16_max = 0xFFFFU;
/// Largest magnitude a Mag16 holds, in LSB.
inline constexpr float mag16_full_scale = 32767.5F;

/// LSB float -> Mag16, truncating toward zero and saturating at full scale. NaN maps to 0;
/// callers reject NaN before it gets here.
[[nodiscard]] constexpr Mag16 to_mag16(float lsb) noexcept {
    const float half_steps = lsb * 2.0F;  // exact: scaling by a power of two
    if (!(half_steps > 0.0F)) { return 0; }
    if (half_steps >= 65535.0F) { return static_cast<Mag16>(mag16_max); }
    return static_cast<Mag16>(half_steps);
}

/// Integer LSB -> Mag16, saturating at full scale.
[[nodiscard]] constexpr Mag16 to_mag16(std::uint32_t lsb) noexcept {
    return lsb >= 32768U ? static_cast<Mag16>(mag16_max) : static_cast<Mag16>(lsb * 2U);
}

/// Mag16 -> LSB float (exact: raw / 2).
[[nodiscard]] constexpr float from_mag16(Mag16 m) noexcept { return static_cast<float>(m) * 0.5F; }

namespace detail {

[[nodiscard]] constexpr bool is_power_of_two(std::uint32_t k) noexcept {
    return k != 0 && (k & (k - 1)) == 0;
}

[[nodiscard]] constexpr unsigned log2_exact(std::uint32_t k) noexcept {
    unsigned s = 0;
    while ((k >> s) > 1U) { ++s; }
    return s;
}

}  // namespace detail

/// round(d / K), halves rounded up (floor(d / K + 1/2)), for |d| <= 2^17, without a division,
/// for a divisor known at run time (host tools) or at compile time (`round_div<K>`): a shift
/// for powers of two; for odd K a multiply by round(2^32 / K) keeping the rounded high word
/// (one SMMULR on the M4). For odd K, d / K + 1/2 is never an integer and stays at least
/// 1/(2K) away from one, far more than the multiplier's error (< 2^-14 for |d| <= 2^17), so
/// the result is exact; the test suite checks every d in range.
class RoundDivider {
public:
    /// `k` is 1..1024 and odd or a power of two (the divisors the rounding is exact for).
    [[nodiscard]] static constexpr bool supports(std::uint32_t k) noexcept {
        return k >= 1 && k <= 1024U && (detail::is_power_of_two(k) || (k % 2U) == 1U);
    }
    /// `k` must satisfy `supports(k)` (asserted; without assertions other values divide by 1).
    constexpr explicit RoundDivider(std::uint32_t k) noexcept
        : divisor_((BATDECK_ASSERT(supports(k)), supports(k) ? k : 1U)),
          shift_(detail::is_power_of_two(divisor_) ? detail::log2_exact(divisor_) : 0U),
          multiplier_(((std::int64_t{1} << 32) + divisor_ / 2) / divisor_) {}

    /// round(d / divisor()), halves up; exact for |d| <= 2^17.
    [[nodiscard]] constexpr std::int32_t operator()(std::int32_t d) const noexcept {
        if (divisor_ == 1U) { return d; }
        if (detail::is_power_of_two(divisor_)) {
            return (d + static_cast<std::int32_t>(divisor_ / 2U)) >> shift_;  // arithmetic (C++20)
        }
        return static_cast<std::int32_t>(
            (std::int64_t{d} * multiplier_ + (std::int64_t{1} << 31)) >> 32);
    }
    /// The divisor K (1 when the constructor got an unsupported one).
    [[nodiscard]] constexpr std::uint32_t divisor() const noexcept { return divisor_; }

private:
    std::uint32_t divisor_;
    unsigned shift_;
    std::int64_t multiplier_;
};

/// round(d / K), halves up, for |d| <= 2^17, as RoundDivider does, for a compile-time K: an
/// unsupported K (even and not a power of two, 0, or above 1024) fails to compile.
template <std::uint32_t K>
[[nodiscard]] constexpr std::int32_t round_div(std::int32_t d) noexcept {
    static_assert(K >= 1, "divisor must be at least 1");
    static_assert(detail::is_power_of_two(K) || (K % 2U) == 1U,
                  "division-free exact rounding needs an odd divisor or a power of two");
    static_assert(K <= 1024U, "divisor too large for the exact-rounding argument");
    // RoundDivider's arithmetic, spelled out for a compile-time K so that -Os inlines it (a
    // RoundDivider object makes GCC call its operator() out of line in per-sample loops).
    if constexpr (K == 1U) {
        return d;
    } else if constexpr (detail::is_power_of_two(K)) {
        return (d + static_cast<std::int32_t>(K / 2U)) >> detail::log2_exact(K);
    } else {
        constexpr std::int64_t multiplier = ((std::int64_t{1} << 32) + K / 2) / K;
        return static_cast<std::int32_t>((std::int64_t{d} * multiplier + (std::int64_t{1} << 31)) >>
                                         32);
    }
}

/// round(n / K), halves up, for unsigned n < 2^26, without a division: multiply by
/// ceil(2^38 / K) and shift; exact because K * 2^26 <= 2^38 (Granlund-Montgomery).
class UnsignedRoundDivider {
public:
    /// `k` is 1..4096.
    [[nodiscard]] static constexpr bool supports(std::uint32_t k) noexcept {
        return k >= 1 && k <= 4096U;
    }
    /// `k` must satisfy `supports(k)` (asserted; without assertions other values divide by 1).
    constexpr explicit UnsignedRoundDivider(std::uint32_t k) noexcept
        : divisor_((BATDECK_ASSERT(supports(k)), supports(k) ? k : 1U)),
          multiplier_(((std::uint64_t{1} << 38) + divisor_ - 1) / divisor_) {}

    /// round(n / K), halves up; exact for n < 2^26.
    [[nodiscard]] constexpr std::uint32_t operator()(std::uint32_t n) const noexcept {
        if (divisor_ == 1U) { return n; }
        return static_cast<std::uint32_t>(((std::uint64_t{n} + divisor_ / 2U) * multiplier_) >> 38);
    }

private:
    std::uint32_t divisor_;
    std::uint64_t multiplier_;
};

/// round(n / K), halves up, for n < 2^26 and a compile-time K in 1..4096 (else it fails to
/// compile).
template <std::uint32_t K>
[[nodiscard]] constexpr std::uint32_t round_div_unsigned(std::uint32_t n) noexcept {
    static_assert(K >= 1 && K <= 4096U, "divisor out of range for exact rounding");
    constexpr UnsignedRoundDivider divider(K);
    return divider(n);
}

}  // namespace batdeck

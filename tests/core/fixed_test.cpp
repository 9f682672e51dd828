// SPDX-License-Identifier: Apache-2.0
// Mag16 (Q15.1 half-LSB steps) conversions and the division-free exact rounding helpers.
// The rounding helpers are checked on EVERY input of their documented range against exact
// integer arithmetic.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

#include "batdeck/core/fixed.hpp"

namespace {

using batdeck::Mag16;

/// floor(a / b) for b > 0, exact.
constexpr std::int64_t floor_div(std::int64_t a, std::int64_t b) {
    const std::int64_t q = a / b;
    return (a % b != 0 && a < 0) ? q - 1 : q;
}

/// floor(d / K + 1/2) = floor((2d + K) / 2K), exactly.
constexpr std::int64_t round_half_up(std::int64_t d, std::int64_t k) {
    return floor_div(2 * d + k, 2 * k);
}

static_assert(floor_div(-1, 3) == -1 && floor_div(-3, 3) == -1 && floor_div(2, 3) == 0);
static_assert(round_half_up(-1, 2) == 0 && round_half_up(1, 2) == 1 && round_half_up(-3, 2) == -1);
static_assert(round_half_up(-2, 3) == -1 && round_half_up(-1, 3) == 0 && round_half_up(2, 3) == 1);

template <std::uint32_t K>
std::int64_t count_round_div_errors(std::int64_t& first_bad) {
    std::int64_t bad = 0;
    for (std::int32_t d = -131072; d <= 131072; ++d) {
        if (std::int64_t{batdeck::round_div<K>(d)} != round_half_up(d, K)) {
            if (bad == 0) { first_bad = d; }
            ++bad;
        }
    }
    return bad;
}

template <std::uint32_t K>
void check_round_div() {
    std::int64_t first_bad = 0;
    const std::int64_t bad = count_round_div_errors<K>(first_bad);
    EXPECT_EQ(bad, 0) << "round_div<" << K << "> wrong for " << bad
                      << " values, first d = " << first_bad << ": got "
                      << batdeck::round_div<K>(static_cast<std::int32_t>(first_bad))
                      << ", expected " << round_half_up(first_bad, K);
}

TEST(RoundDiv, EveryDividendInRange) {
    check_round_div<1>();
    check_round_div<2>();
    check_round_div<3>();
    check_round_div<4>();
    check_round_div<5>();
    check_round_div<7>();
    check_round_div<8>();
    check_round_div<9>();
    check_round_div<15>();
    check_round_div<16>();
    check_round_div<31>();
    check_round_div<33>();
    check_round_div<255>();
    check_round_div<1023>();  // the largest odd divisor allowed
    check_round_div<1024>();  // the largest power of two allowed
}

TEST(RoundDiv, HandValues) {
    // halves round up (toward +inf), also for negative dividends
    EXPECT_EQ(batdeck::round_div<2>(1), 1);
    EXPECT_EQ(batdeck::round_div<2>(-1), 0);
    EXPECT_EQ(batdeck::round_div<2>(-3), -1);
    EXPECT_EQ(batdeck::round_div<4>(2), 1);
    EXPECT_EQ(batdeck::round_div<4>(-2), 0);
    EXPECT_EQ(batdeck::round_div<4>(-6), -1);
    EXPECT_EQ(batdeck::round_div<3>(1), 0);
    EXPECT_EQ(batdeck::round_div<3>(2), 1);
    EXPECT_EQ(batdeck::round_div<3>(-1), 0);
    EXPECT_EQ(batdeck::round_div<3>(-2), -1);
    EXPECT_EQ(batdeck::round_div<3>(-400), -133);
    EXPECT_EQ(batdeck::round_div<3>(65535), 21845);
    EXPECT_EQ(batdeck::round_div<3>(-65535), -21845);
    EXPECT_EQ(batdeck::round_div<5>(-12), -2);  // -2.4
    EXPECT_EQ(batdeck::round_div<5>(-13), -3);  // -2.6
    static_assert(batdeck::round_div<3>(300) == 100);
    static_assert(batdeck::round_div<8>(-4) == 0);
    static_assert(batdeck::round_div<7>(-131072) == -18725);  // -18724.57
}

template <std::uint32_t K>
std::uint64_t count_round_div_unsigned_errors(std::uint32_t& first_bad) {
    std::uint64_t bad = 0;
    const std::uint32_t end = K * 65535U;
    for (std::uint32_t n = 0; n <= end; ++n) {
        const std::uint64_t expected = (std::uint64_t{n} + K / 2U) / K;  // floor((n + K/2) / K)
        if (batdeck::round_div_unsigned<K>(n) != expected) {
            if (bad == 0) { first_bad = n; }
            ++bad;
        }
    }
    return bad;
}

template <std::size_t... I>
void check_round_div_unsigned(std::index_sequence<I...>) {
    (
        [] {
            constexpr auto k = static_cast<std::uint32_t>(I + 1);
            std::uint32_t first_bad = 0;
            const std::uint64_t bad = count_round_div_unsigned_errors<k>(first_bad);
            EXPECT_EQ(bad, 0U) << "round_div_unsigned<" << k
                               << "> first wrong at n = " << first_bad;
        }(),
        ...);
}

TEST(RoundDivUnsigned, EveryBoxSumForEveryKf) {
    // K = 1..64 (every box length) over every sum of K Mag16 values.
    check_round_div_unsigned(std::make_index_sequence<64>{});
}

TEST(RoundDivUnsigned, TopOfDocumentedRange) {
    // n < 2^26: the Granlund-Montgomery argument's limit; check the last 2^16 values there.
    const auto check = [](auto k_constant) {
        constexpr std::uint32_t k = decltype(k_constant)::value;
        for (std::uint32_t n = (1U << 26) - 65536U; n < (1U << 26); ++n) {
            ASSERT_EQ(batdeck::round_div_unsigned<k>(n), (std::uint64_t{n} + k / 2U) / k)
                << "K=" << k << " n=" << n;
        }
    };
    check(std::integral_constant<std::uint32_t, 3>{});
    check(std::integral_constant<std::uint32_t, 7>{});
    check(std::integral_constant<std::uint32_t, 641>{});
    check(std::integral_constant<std::uint32_t, 4095>{});
    check(std::integral_constant<std::uint32_t, 4096>{});
}

TEST(RoundDivUnsigned, HandValues) {
    EXPECT_EQ(batdeck::round_div_unsigned<2>(1U), 1U);  // 0.5 -> 1
    EXPECT_EQ(batdeck::round_div_unsigned<2>(3U), 2U);  // 1.5 -> 2
    EXPECT_EQ(batdeck::round_div_unsigned<3>(1U), 0U);
    EXPECT_EQ(batdeck::round_div_unsigned<3>(2U), 1U);
    EXPECT_EQ(batdeck::round_div_unsigned<3>(196605U), 65535U);
    static_assert(batdeck::round_div_unsigned<7>(10U) == 1U);  // 1.43
    static_assert(batdeck::round_div_unsigned<7>(11U) == 2U);  // 1.57
}

TEST(RoundDivider, SupportedDivisors) {
    EXPECT_FALSE(batdeck::RoundDivider::supports(0U));
    for (std::uint32_t k = 1; k <= 2100U; ++k) {
        const bool pow2 = (k & (k - 1U)) == 0U;
        EXPECT_EQ(batdeck::RoundDivider::supports(k), k <= 1024U && (pow2 || k % 2U == 1U)) << k;
    }
    EXPECT_FALSE(batdeck::UnsignedRoundDivider::supports(0U));
    EXPECT_TRUE(batdeck::UnsignedRoundDivider::supports(1U));
    EXPECT_TRUE(batdeck::UnsignedRoundDivider::supports(6U));
    EXPECT_TRUE(batdeck::UnsignedRoundDivider::supports(4096U));
    EXPECT_FALSE(batdeck::UnsignedRoundDivider::supports(4097U));
}

TEST(RoundDivider, RuntimeDivisorEqualsExactRoundingForEveryDividend) {
    // The run-time form (host tools with K_s from a command line) over the same range.
    for (const std::uint32_t k :
         {1U, 2U, 3U, 4U, 5U, 7U, 8U, 9U, 15U, 16U, 31U, 33U, 255U, 257U, 1023U, 1024U}) {
        const batdeck::RoundDivider div(k);
        ASSERT_EQ(div.divisor(), k);
        std::int64_t bad = 0;
        std::int32_t first_bad = 0;
        for (std::int32_t d = -131072; d <= 131072; ++d) {
            if (std::int64_t{div(d)} != round_half_up(d, k)) {
                if (bad == 0) { first_bad = d; }
                ++bad;
            }
        }
        EXPECT_EQ(bad, 0) << "K=" << k << " first wrong d = " << first_bad;
    }
}

// Where assertions are live (host builds without NDEBUG, e.g. the ASan stage) an unsupported
// divisor stops the program; where they are compiled out it divides by one.
#if BATDECK_ASSERT_POLICY == BATDECK_ASSERT_POLICY_ASSERT && !defined(NDEBUG)
TEST(RoundDividerDeathTest, UnsupportedDivisorAsserts) {
    for (const std::uint32_t k : {0U, 6U, 10U, 1025U, 2048U, 100000U}) {
        EXPECT_DEATH(static_cast<void>(batdeck::RoundDivider(k)), "supports") << k;
    }
    EXPECT_DEATH(static_cast<void>(batdeck::UnsignedRoundDivider(0U)), "supports");
    EXPECT_DEATH(static_cast<void>(batdeck::UnsignedRoundDivider(5000U)), "supports");
}
#else
TEST(RoundDivider, UnsupportedDivisorDividesByOne) {
    for (const std::uint32_t k : {0U, 6U, 10U, 1025U, 2048U, 100000U}) {
        const batdeck::RoundDivider div(k);
        EXPECT_EQ(div.divisor(), 1U) << k;
        EXPECT_EQ(div(-12345), -12345);
        EXPECT_EQ(div(777), 777);
    }
    const batdeck::UnsignedRoundDivider u0(0U);
    EXPECT_EQ(u0(12345U), 12345U);
    const batdeck::UnsignedRoundDivider big(5000U);
    EXPECT_EQ(big(12345U), 12345U);
}
#endif

TEST(RoundDivider, ConstexprAndCompileTimeFormAgree) {
    constexpr batdeck::RoundDivider three(3U);
    static_assert(three(-400) == -133 && three(2) == 1 && three(-2) == -1);
    static_assert(batdeck::UnsignedRoundDivider(3U)(196605U) == 65535U);
    EXPECT_EQ(three(65535), batdeck::round_div<3>(65535));
}

TEST(UnsignedRoundDivider, RuntimeDivisorEqualsExactRounding) {
    for (const std::uint32_t k : {1U, 2U, 3U, 5U, 6U, 7U, 8U, 33U, 64U}) {
        const batdeck::UnsignedRoundDivider div(k);
        const std::uint32_t end = k * 65535U;
        std::uint64_t bad = 0;
        for (std::uint32_t n = 0; n <= end; ++n) {
            bad += div(n) != (std::uint64_t{n} + k / 2U) / k ? 1U : 0U;
        }
        EXPECT_EQ(bad, 0U) << "K=" << k;
    }
    // the largest divisor, over its documented range n < 2^26, strided plus the top
    const batdeck::UnsignedRoundDivider div(4096U);
    for (std::uint32_t n = 0; n < (1U << 26); n += (n < (1U << 26) - 70000U ? 997U : 1U)) {
        ASSERT_EQ(div(n), (std::uint64_t{n} + 2048U) / 4096U) << n;
    }
}

TEST(Mag16, Constants) {
    EXPECT_EQ(batdeck::mag16_max, 65535U);
    EXPECT_EQ(batdeck::mag16_full_scale, 32767.5F);
    EXPECT_EQ(batdeck::from_mag16(static_cast<Mag16>(batdeck::mag16_max)),
              batdeck::mag16_full_scale);
}

TEST(Mag16, FromFloatTruncatesToHalfSteps) {
    EXPECT_EQ(batdeck::to_mag16(0.0F), 0);
    EXPECT_EQ(batdeck::to_mag16(0.49F), 0);
    EXPECT_EQ(batdeck::to_mag16(0.5F), 1);
    EXPECT_EQ(batdeck::to_mag16(0.99F), 1);
    EXPECT_EQ(batdeck::to_mag16(1.0F), 2);
    EXPECT_EQ(batdeck::to_mag16(1.75F), 3);
    EXPECT_EQ(batdeck::to_mag16(1700.0F), 3400);
    EXPECT_EQ(batdeck::to_mag16(6000.0F), 12000);
    EXPECT_EQ(batdeck::to_mag16(6000.3F), 12000);
    EXPECT_EQ(batdeck::to_mag16(6000.5F), 12001);
    EXPECT_EQ(batdeck::to_mag16(32767.0F), 65534);
    EXPECT_EQ(batdeck::to_mag16(std::nextafter(32767.5F, 0.0F)), 65534);
}

TEST(Mag16, FromFloatSaturatesAndRejects) {
    EXPECT_EQ(batdeck::to_mag16(32767.5F), 65535);
    EXPECT_EQ(batdeck::to_mag16(46340.95F), 65535);  // |(-32768, -32768)|
    EXPECT_EQ(batdeck::to_mag16(1.0e30F), 65535);
    EXPECT_EQ(batdeck::to_mag16(std::numeric_limits<float>::max()), 65535);
    EXPECT_EQ(batdeck::to_mag16(std::numeric_limits<float>::infinity()), 65535);
    EXPECT_EQ(batdeck::to_mag16(std::numeric_limits<float>::quiet_NaN()), 0);
    EXPECT_EQ(batdeck::to_mag16(-std::numeric_limits<float>::quiet_NaN()), 0);
    EXPECT_EQ(batdeck::to_mag16(-0.0F), 0);
    EXPECT_EQ(batdeck::to_mag16(-1.0F), 0);
    EXPECT_EQ(batdeck::to_mag16(-40000.0F), 0);
    EXPECT_EQ(batdeck::to_mag16(-std::numeric_limits<float>::infinity()), 0);
    EXPECT_EQ(batdeck::to_mag16(std::numeric_limits<float>::denorm_min()), 0);
}

TEST(Mag16, FromFloatEveryHalfStepAndBetween) {
    for (std::uint32_t m = 0; m <= 65535U; ++m) {
        const float lsb = static_cast<float>(m) * 0.5F;
        ASSERT_EQ(batdeck::to_mag16(lsb), m) << lsb;
        ASSERT_EQ(batdeck::from_mag16(static_cast<Mag16>(m)), lsb);
        ASSERT_EQ(batdeck::to_mag16(batdeck::from_mag16(static_cast<Mag16>(m))), m);
        if (m < 65535U) {
            // just below the next half step still truncates to m
            ASSERT_EQ(batdeck::to_mag16(std::nextafter(lsb + 0.5F, 0.0F)), m) << lsb;
        }
    }
}

TEST(Mag16, FromUnsignedLsb) {
    EXPECT_EQ(batdeck::to_mag16(0U), 0);
    EXPECT_EQ(batdeck::to_mag16(1U), 2);
    EXPECT_EQ(batdeck::to_mag16(1700U), 3400);
    EXPECT_EQ(batdeck::to_mag16(32767U), 65534);
    EXPECT_EQ(batdeck::to_mag16(32768U), 65535);
    EXPECT_EQ(batdeck::to_mag16(46340U), 65535);
    EXPECT_EQ(batdeck::to_mag16(65535U), 65535);
    EXPECT_EQ(batdeck::to_mag16(std::numeric_limits<std::uint32_t>::max()), 65535);
    for (std::uint32_t v = 0; v <= 70000U; ++v) {
        const std::uint32_t expected = v >= 32768U ? 65535U : 2U * v;
        ASSERT_EQ(batdeck::to_mag16(v), expected) << v;
    }
    static_assert(batdeck::to_mag16(std::uint32_t{6000}) == 12000);
    static_assert(batdeck::to_mag16(6000.0F) == 12000);
}

}  // namespace

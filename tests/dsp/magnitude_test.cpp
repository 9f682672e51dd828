// SPDX-License-Identifier: Apache-2.0
// I/Q -> magnitude: the exact integer square root (proved over every possible i² + q²), the
// correctly rounded float magnitude, and alpha-max-beta-min's documented error bound.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numeric>
#include <random>
#include <utility>
#include <vector>

#include "batdeck/dsp/magnitude.hpp"

namespace {

using batdeck::AlphaMaxBetaMin;
using batdeck::ExactMagnitude;
using batdeck::IqSample;
using batdeck::SqrtfMagnitude;

IqSample iq(int q, int i) {
    return IqSample{static_cast<std::int16_t>(q), static_cast<std::int16_t>(i)};
}

bool is_floor_sqrt(std::uint64_t n, std::uint64_t r) { return r * r <= n && n < (r + 1) * (r + 1); }

// ---------------------------------------------------------------------------------------------
// isqrt
// ---------------------------------------------------------------------------------------------

// Constant evaluation (the bit-by-bit branch).
static_assert(batdeck::isqrt(0U) == 0U);
static_assert(batdeck::isqrt(1U) == 1U);
static_assert(batdeck::isqrt(2U) == 1U);
static_assert(batdeck::isqrt(3U) == 1U);
static_assert(batdeck::isqrt(4U) == 2U);
static_assert(batdeck::isqrt(24U) == 4U);
static_assert(batdeck::isqrt(25U) == 5U);
static_assert(batdeck::isqrt(26U) == 5U);
static_assert(batdeck::isqrt(1U << 30) == 32768U);
static_assert(batdeck::isqrt((1U << 30) - 1U) == 32767U);
static_assert(batdeck::isqrt(2147395600U) == 46340U);  // 46340²
static_assert(batdeck::isqrt(2147395599U) == 46339U);
static_assert(batdeck::isqrt(1U << 31) == 46340U);     // (-32768)² + (-32768)²
static_assert(batdeck::isqrt(4294836225U) == 65535U);  // 65535²
static_assert(batdeck::isqrt(4294836224U) == 65534U);
static_assert(batdeck::isqrt(0xFFFFFFFFU) == 65535U);
static_assert(ExactMagnitude{}(IqSample{3, 4}) == 5);
static_assert(ExactMagnitude{}(IqSample{-32768, -32768}) == 46340);

constexpr bool constexpr_isqrt_ok(std::uint32_t from, std::uint32_t count) {
    for (std::uint32_t k = 0; k < count; ++k) {
        const std::uint64_t n = from + k;
        const std::uint64_t r = batdeck::isqrt(static_cast<std::uint32_t>(n));
        if (!(r * r <= n && n < (r + 1) * (r + 1))) { return false; }
    }
    return true;
}
static_assert(constexpr_isqrt_ok(0U, 5000U));
static_assert(constexpr_isqrt_ok((1U << 31) - 2000U, 4000U));
static_assert(constexpr_isqrt_ok(0xFFFFFFFFU - 3000U, 3001U));

// Run-time branch (float estimate + correction), proved for every n in 0 .. 2^31: every value
// i² + q² can take. Split into chunks so that ctest runs them in parallel.
constexpr std::uint64_t isqrt_proof_end = std::uint64_t{1} << 31;  // inclusive
constexpr int isqrt_proof_chunks = 16;

class IsqrtExhaustive : public ::testing::TestWithParam<int> {};

TEST_P(IsqrtExhaustive, FloorSqrtForEveryPossibleSquareSum) {
    const auto chunk = static_cast<std::uint64_t>(GetParam());
    const std::uint64_t size = isqrt_proof_end / isqrt_proof_chunks;
    const std::uint64_t begin = chunk * size;
    const std::uint64_t end = chunk + 1 == isqrt_proof_chunks ? isqrt_proof_end + 1 : begin + size;
    const auto t0 = std::chrono::steady_clock::now();
    std::uint64_t bad = 0;
    std::uint64_t first_bad = 0;
    for (std::uint64_t n = begin; n < end; ++n) {
        const std::uint64_t r = batdeck::isqrt(static_cast<std::uint32_t>(n));
        if (!is_floor_sqrt(n, r)) {
            if (bad == 0) { first_bad = n; }
            ++bad;
        }
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    RecordProperty("values", static_cast<int>(end - begin));
    std::printf("isqrt chunk %d: [%llu, %llu) in %.2f s\n", GetParam(),
                static_cast<unsigned long long>(begin), static_cast<unsigned long long>(end),
                seconds);
    EXPECT_EQ(bad, 0U) << "first wrong n = " << first_bad << " -> "
                       << batdeck::isqrt(static_cast<std::uint32_t>(first_bad));
}

INSTANTIATE_TEST_SUITE_P(Chunks, IsqrtExhaustive, ::testing::Range(0, isqrt_proof_chunks));

TEST(Isqrt, ChunksCoverTheWholeRange) {
    // The proof above must not skip values: chunks tile [0, 2^31] exactly.
    const std::uint64_t size = isqrt_proof_end / isqrt_proof_chunks;
    EXPECT_EQ(size * isqrt_proof_chunks, isqrt_proof_end);
    EXPECT_EQ(batdeck::squared_magnitude(IqSample{-32768, -32768}), isqrt_proof_end);
}

TEST(Isqrt, RuntimeNearTwoToThe32) {
    // float(n) rounds up to 2^32 here; the clamp and the correction must still give 65535.
    for (std::uint64_t n = 0xFFFFFFFFULL - (1U << 22); n <= 0xFFFFFFFFULL; ++n) {
        const std::uint64_t r = batdeck::isqrt(static_cast<std::uint32_t>(n));
        ASSERT_TRUE(is_floor_sqrt(n, r)) << n << " -> " << r;
    }
    volatile std::uint32_t top = 0xFFFFFFFFU;
    EXPECT_EQ(batdeck::isqrt(top), 65535U);
    volatile std::uint32_t sq = 4294836225U;
    EXPECT_EQ(batdeck::isqrt(sq), 65535U);
    volatile std::uint32_t below = 4294836224U;
    EXPECT_EQ(batdeck::isqrt(below), 65534U);
}

TEST(Isqrt, RuntimeAroundEveryPerfectSquareOf32Bits) {
    // Where a float estimate goes wrong: next to the perfect squares, over all of uint32.
    for (std::uint64_t m = 1; m <= 65535; ++m) {
        for (std::int64_t delta = -3; delta <= 3; ++delta) {
            const std::int64_t n = static_cast<std::int64_t>(m * m) + delta;
            if (n < 0 || n > 0xFFFFFFFFLL) { continue; }
            const auto un = static_cast<std::uint64_t>(n);
            const std::uint64_t r = batdeck::isqrt(static_cast<std::uint32_t>(un));
            ASSERT_TRUE(is_floor_sqrt(un, r)) << n << " -> " << r;
        }
    }
}

// ---------------------------------------------------------------------------------------------
// ExactMagnitude
// ---------------------------------------------------------------------------------------------

void expect_exact_on_all_signs(int a, int b, unsigned c) {
    for (const int sa : {1, -1}) {
        for (const int sb : {1, -1}) {
            ASSERT_EQ(ExactMagnitude{}(iq(sa * a, sb * b)), c) << sa * a << ", " << sb * b;
            ASSERT_EQ(ExactMagnitude{}(iq(sb * b, sa * a)), c) << sb * b << ", " << sa * a;
        }
    }
}

TEST(ExactMagnitude, PythagoreanTriples) {
    expect_exact_on_all_signs(3, 4, 5);
    expect_exact_on_all_signs(5, 12, 13);
    expect_exact_on_all_signs(20, 21, 29);
    expect_exact_on_all_signs(8, 15, 17);
    expect_exact_on_all_signs(0, 32767, 32767);
    expect_exact_on_all_signs(0, 1, 1);
    EXPECT_EQ(ExactMagnitude{}(iq(0, 0)), 0);
    // scaled up to the int16 limit
    for (int k = 1; 4 * k <= 32767; ++k) {
        expect_exact_on_all_signs(3 * k, 4 * k, 5U * static_cast<unsigned>(k));
    }
    for (int k = 1; 12 * k <= 32767; ++k) {
        expect_exact_on_all_signs(5 * k, 12 * k, 13U * static_cast<unsigned>(k));
    }
    for (int k = 1; 21 * k <= 32767; ++k) {
        expect_exact_on_all_signs(20 * k, 21 * k, 29U * static_cast<unsigned>(k));
    }
    // -32768 is a leg too: 8192 * (4, 3, 5)
    EXPECT_EQ(ExactMagnitude{}(iq(-32768, 24576)), 40960);
    EXPECT_EQ(ExactMagnitude{}(iq(24576, -32768)), 40960);
    EXPECT_EQ(ExactMagnitude{}(iq(-32768, -24576)), 40960);
    EXPECT_EQ(ExactMagnitude{}(iq(-32768, 0)), 32768);
}

TEST(ExactMagnitude, EveryPythagoreanTripleWithInt16Legs) {
    // Euclid: a = m² - n², b = 2mn, c = m² + n² for coprime m > n of opposite parity; all
    // multiples. Every triple with both legs <= 32767 appears once.
    std::size_t count = 0;
    for (int m = 2; m * m - 1 <= 32767 * 2; ++m) {
        for (int n = 1; n < m; ++n) {
            if (((m - n) & 1) == 0 || std::gcd(m, n) != 1) { continue; }
            const int a = m * m - n * n;
            const int b = 2 * m * n;
            const int c = m * m + n * n;
            if (a > 32767 || b > 32767) { continue; }
            for (int k = 1; k * a <= 32767 && k * b <= 32767; ++k) {
                expect_exact_on_all_signs(k * a, k * b, static_cast<unsigned>(k * c));
                ++count;
            }
        }
    }
    EXPECT_GT(count, 40000U);
}

TEST(ExactMagnitude, CornersAndSigns) {
    EXPECT_EQ(ExactMagnitude{}(iq(-32768, -32768)), 46340);  // floor(46340.95)
    EXPECT_EQ(ExactMagnitude{}(iq(-32768, 32767)), 46340);   // floor(46340.24)
    EXPECT_EQ(ExactMagnitude{}(iq(32767, 32767)), 46339);    // floor(46339.54)
    EXPECT_EQ(ExactMagnitude{}(iq(1, 1)), 1);
    EXPECT_EQ(ExactMagnitude{}(iq(-1, -1)), 1);
    EXPECT_EQ(ExactMagnitude{}(iq(2, 2)), 2);  // 2.83
    EXPECT_EQ(ExactMagnitude{}(iq(1700, 0)), 1700);
}

TEST(ExactMagnitude, MatchesFloorOfDoubleSqrt) {
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> dist(-32768, 32767);
    for (int k = 0; k < 500000; ++k) {
        const int q = dist(rng);
        const int i = dist(rng);
        const double exact =
            std::floor(std::sqrt(static_cast<double>(q) * q + static_cast<double>(i) * i));
        ASSERT_EQ(static_cast<double>(ExactMagnitude{}(iq(q, i))), exact) << q << ", " << i;
    }
}

// ---------------------------------------------------------------------------------------------
// SqrtfMagnitude
// ---------------------------------------------------------------------------------------------

/// The correctly rounded single-precision square root of the float nearest to q² + i², from
/// double arithmetic (rounding the double root to float is exact for sqrt: 53 >= 2 * 24 + 2).
float reference_sqrtf(int q, int i) {
    const auto n = static_cast<std::uint32_t>(std::int64_t{q} * q + std::int64_t{i} * i);
    const auto f = static_cast<float>(n);
    return static_cast<float>(std::sqrt(static_cast<double>(f)));
}

TEST(SqrtfMagnitude, CorrectlyRoundedOnRandomPairs) {
    std::mt19937 rng(11);
    std::uniform_int_distribution<int> dist(-32768, 32767);
    for (int k = 0; k < 500000; ++k) {
        const int q = dist(rng);
        const int i = dist(rng);
        const float got = SqrtfMagnitude{}(iq(q, i));
        ASSERT_EQ(got, reference_sqrtf(q, i)) << q << ", " << i;
        ASSERT_EQ(got, std::sqrt(static_cast<float>(batdeck::squared_magnitude(iq(q, i)))));
    }
}

TEST(SqrtfMagnitude, Corners) {
    for (const int a : {-32768, -32767, -1, 0, 1, 32766, 32767}) {
        for (const int b : {-32768, -32767, -1, 0, 1, 32766, 32767}) {
            EXPECT_EQ(SqrtfMagnitude{}(iq(a, b)), reference_sqrtf(a, b)) << a << ", " << b;
        }
    }
    EXPECT_EQ(SqrtfMagnitude{}(iq(0, 0)), 0.0F);
    EXPECT_EQ(SqrtfMagnitude{}(iq(3, -4)), 5.0F);
    EXPECT_EQ(SqrtfMagnitude{}(iq(-32768, 0)), 32768.0F);
    EXPECT_NEAR(static_cast<double>(SqrtfMagnitude{}(iq(-32768, -32768))), 46340.95, 0.01);
}

TEST(SqrtfMagnitude, PythagoreanTriplesAreExact) {
    for (int k = 1; 4 * k <= 32767; ++k) {
        ASSERT_EQ(SqrtfMagnitude{}(iq(-3 * k, 4 * k)), static_cast<float>(5 * k)) << k;
    }
}

TEST(SqrtfMagnitude, TruncatedDiffersFromExactByAtMostOne) {
    std::mt19937 rng(13);
    std::uniform_int_distribution<int> dist(-32768, 32767);
    int differ = 0;
    for (int k = 0; k < 1000000; ++k) {
        const int q = dist(rng);
        const int i = dist(rng);
        const auto exact = static_cast<int>(ExactMagnitude{}(iq(q, i)));
        const auto truncated = static_cast<int>(SqrtfMagnitude{}(iq(q, i)));
        ASSERT_LE(std::abs(truncated - exact), 1) << q << ", " << i;
        differ += truncated != exact ? 1 : 0;
    }
    EXPECT_LT(differ, 10000) << "differences must be rare";
}

TEST(SqrtfMagnitude, TruncatedDiffersOnlyJustBelowAPerfectSquare) {
    // float(n) moves n by at most 64 (half an ulp below 2^31), and rounding the root moves it
    // by at most half an ulp (2^-9 near 46341), worth up to 2 * 46341 * 2^-9 = 182 in n: a
    // truncated sqrtf can only differ from floor(sqrt(n)) within 246 of a perfect square.
    // Check every n within +-300 of every perfect square up to 2^31.
    std::uint64_t differ = 0;
    std::uint64_t max_gap = 0;
    for (std::uint64_t m = 1; m <= 46341; ++m) {
        const std::uint64_t lo = m * m > 300 ? m * m - 300 : 0;
        const std::uint64_t hi = std::min<std::uint64_t>(m * m + 300, std::uint64_t{1} << 31);
        for (std::uint64_t n = lo; n <= hi; ++n) {
            const auto n32 = static_cast<std::uint32_t>(n);
            const std::uint64_t exact = batdeck::isqrt(n32);
            const auto t =
                static_cast<std::uint64_t>(batdeck::arch::sqrt_f32(static_cast<float>(n32)));
            if (t != exact) {
                ++differ;
                ASSERT_EQ(t, exact + 1) << n;  // only ever one too high
                ASSERT_LT(n, t * t) << n;      // n just below the square t²
                // within 64 (conversion) + 2 * 46341 * 2^-9 (rounding of the root) of it
                ASSERT_LE(t * t - n, 64U + 182U) << n;
                max_gap = std::max(max_gap, t * t - n);
            }
        }
    }
    EXPECT_GT(differ, 0U) << "the documented difference exists";
    EXPECT_LT(max_gap, 256U) << "the +-300 windows hold every differing n with room to spare";
}

TEST(SqrtfMagnitude, KnownDifferingPair) {
    // 32767² + 32238² = 2112964933 = 45967² - 156. The nearest float is 2112964992 = 45967² - 97,
    // whose correctly rounded root is 45967.0 (45967 - 0.00106, half an ulp is 0.00195):
    // truncated, one above the exact 45966.
    const IqSample s = iq(32767, 32238);
    const double exact = std::floor(std::sqrt(32767.0 * 32767.0 + 32238.0 * 32238.0));
    EXPECT_EQ(static_cast<double>(ExactMagnitude{}(s)), exact);
    EXPECT_EQ(static_cast<double>(static_cast<std::uint32_t>(SqrtfMagnitude{}(s))), exact + 1.0);
}

// ---------------------------------------------------------------------------------------------
// AlphaMaxBetaMin
// ---------------------------------------------------------------------------------------------

double ambm_relative_error(int q, int i) {
    const double exact = std::sqrt(static_cast<double>(q) * q + static_cast<double>(i) * i);
    return static_cast<double>(AlphaMaxBetaMin{}(iq(q, i))) / exact - 1.0;
}

TEST(AlphaMaxBetaMin, BoundHoldsOnAllAnglesAtSeveralRadii) {
    const double bound = static_cast<double>(AlphaMaxBetaMin::max_relative_error);
    double worst = 0.0;
    for (const double radius : {1.0, 5.0, 20.0, 100.0, 1000.0, 6000.0, 20000.0, 32767.0, 46340.0}) {
        for (int step = 0; step < 36000; ++step) {
            const double phi = 2.0 * 3.14159265358979323846 * step / 36000.0;
            const double qd = std::round(radius * std::cos(phi));
            const double id = std::round(radius * std::sin(phi));
            if (qd < -32768.0 || qd > 32767.0 || id < -32768.0 || id > 32767.0) { continue; }
            const int q = static_cast<int>(qd);
            const int i = static_cast<int>(id);
            if (q == 0 && i == 0) { continue; }
            const double e = std::abs(ambm_relative_error(q, i));
            ASSERT_LE(e, bound) << q << ", " << i;
            worst = std::max(worst, e);
        }
    }
    EXPECT_GT(worst, 0.035) << "the documented bound is nearly tight";
    EXPECT_GT(worst, 0.0395) << "the minimax error is 3.957 %";
}

TEST(AlphaMaxBetaMin, BoundHoldsOnAStridedGridAndAllSmallPairs) {
    const double bound = static_cast<double>(AlphaMaxBetaMin::max_relative_error);
    double worst = 0.0;
    auto check = [&](int q, int i) {
        if (q == 0 && i == 0) { return; }
        worst = std::max(worst, std::abs(ambm_relative_error(q, i)));
    };
    for (int q = -32768; q <= 32767; q += 67) {
        for (int i = -32768; i <= 32767; i += 67) { check(q, i); }
        check(q, 32767);
        check(q, -32768);
    }
    for (int q = -256; q <= 256; ++q) {
        for (int i = -256; i <= 256; ++i) { check(q, i); }
    }
    EXPECT_LE(worst, bound);
    EXPECT_GT(worst, 0.035);
}

TEST(AlphaMaxBetaMin, HandValues) {
    EXPECT_EQ(AlphaMaxBetaMin{}(iq(0, 0)), 0.0F);
    EXPECT_FLOAT_EQ(AlphaMaxBetaMin{}(iq(1000, 0)), 960.43387F);
    EXPECT_FLOAT_EQ(AlphaMaxBetaMin{}(iq(0, -1000)), 960.43387F);
    EXPECT_FLOAT_EQ(AlphaMaxBetaMin{}(iq(-300, 400)), 0.96043387F * 400.0F + 0.39782473F * 300.0F);
    EXPECT_FLOAT_EQ(AlphaMaxBetaMin{}(iq(-32768, -32768)), (0.96043387F + 0.39782473F) * 32768.0F);
    // symmetric in sign and order
    for (const auto& [a, b] :
         {std::pair{123, 4567}, std::pair{-32768, 17}, std::pair{32767, -32768}}) {
        const float v = AlphaMaxBetaMin{}(iq(a, b));
        EXPECT_EQ(AlphaMaxBetaMin{}(iq(-a == 32768 ? a : -a, b)), v);
        EXPECT_EQ(AlphaMaxBetaMin{}(iq(b, a)), v);
    }
}

}  // namespace

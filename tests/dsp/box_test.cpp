// SPDX-License-Identifier: Apache-2.0
// Fast-time box filter (paper: "Motor Noise"): causal mean of the last K_f samples of a frame,
// zero before the frame's first sample, integer (exact, halves up) and float.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <random>
#include <vector>

#include "batdeck/dsp/box.hpp"

namespace {

using batdeck::FastTimeBox;
using batdeck::Mag16;

/// Brute-force causal mean over the last k values of x up to index n (zeros before 0).
double brute_mean(const std::vector<double>& x, std::size_t n, std::size_t k) {
    double s = 0.0;
    for (std::size_t j = 0; j < k && j <= n; ++j) { s += x[n - j]; }
    return s / static_cast<double>(k);
}

/// floor(sum / k + 1/2) in integers.
std::uint32_t rounded_mean(std::uint64_t sum, std::uint64_t k) {
    return static_cast<std::uint32_t>((2 * sum + k) / (2 * k));
}

TEST(FastTimeBox, LengthOneIsTheIdentity) {
    FastTimeBox<Mag16, 1> b;
    for (std::uint32_t v = 0; v <= 65535U; ++v) { ASSERT_EQ(b(static_cast<Mag16>(v)), v); }
    FastTimeBox<float, 1> f;
    for (const float v : {0.0F, 0.25F, 1700.3F, 32767.5F, 46340.95F}) { EXPECT_EQ(f(v), v); }
    EXPECT_EQ(decltype(b)::length, 1U);
    EXPECT_EQ(decltype(f)::length, 1U);
}

template <std::size_t K>
void mag16_constant_becomes_constant() {
    for (const std::uint32_t c : {1U, 2U, 3U, 3400U, 12000U, 12001U, 65534U, 65535U}) {
        FastTimeBox<Mag16, K> b;
        for (std::size_t n = 0; n < 3 * K + 5; ++n) {
            const Mag16 y = b(static_cast<Mag16>(c));
            if (n + 1 >= K) {
                ASSERT_EQ(y, c) << "K=" << K << " c=" << c << " n=" << n;
            } else {
                // ramp-up from the zero padding: round((n + 1) c / K)
                ASSERT_EQ(y, rounded_mean(std::uint64_t{c} * (n + 1), K))
                    << "K=" << K << " n=" << n;
                ASSERT_LE(y, c);
            }
        }
    }
}

TEST(FastTimeBox, Mag16ConstantIsTheConstantAfterKfSamples) {
    mag16_constant_becomes_constant<2>();
    mag16_constant_becomes_constant<3>();
    mag16_constant_becomes_constant<4>();
    mag16_constant_becomes_constant<5>();
    mag16_constant_becomes_constant<7>();
    mag16_constant_becomes_constant<16>();
    mag16_constant_becomes_constant<64>();
}

TEST(FastTimeBox, Mag16EveryConstantAtKf3) {
    for (std::uint32_t c = 0; c <= 65535U; ++c) {
        FastTimeBox<Mag16, 3> b;
        (void)b(static_cast<Mag16>(c));
        (void)b(static_cast<Mag16>(c));
        ASSERT_EQ(b(static_cast<Mag16>(c)), c);
        ASSERT_EQ(b(static_cast<Mag16>(c)), c);
    }
}

template <std::size_t K>
void float_constant_becomes_constant() {
    // Integers and halves: every partial sum is exact, so the mean is c up to fl(1/K).
    for (const float c : {1.0F, 1700.0F, 6000.0F, 32767.5F}) {
        FastTimeBox<float, K> b;
        for (std::size_t n = 0; n < 4 * K; ++n) {
            const float y = b(c);
            if (n + 1 >= K) {
                ASSERT_FLOAT_EQ(y, c) << "K=" << K << " n=" << n;
            } else {
                ASSERT_FLOAT_EQ(y, c * static_cast<float>(n + 1) / static_cast<float>(K));
            }
        }
    }
    // Fractional values: the running sum rounds. Over 4K samples it takes < 8K roundings of at
    // most half an ulp of (K + 1) c, i.e. the mean is within 4 (K + 1) c 2^-24 (+ fl(1/K)).
    for (const float c : {1700.37F, 46340.95F, 0.1F}) {
        FastTimeBox<float, K> b;
        const double tol = (4.0 * (K + 1) + 2.0) * static_cast<double>(c) * std::ldexp(1.0, -24);
        for (std::size_t n = 0; n < 4 * K; ++n) {
            const double expected =
                static_cast<double>(c) * static_cast<double>(std::min(n + 1, K)) / K;
            ASSERT_NEAR(static_cast<double>(b(c)), expected, tol)
                << "K=" << K << " c=" << c << " n=" << n;
        }
    }
}

TEST(FastTimeBox, FloatConstantIsTheConstantAfterKfSamples) {
    float_constant_becomes_constant<2>();
    float_constant_becomes_constant<3>();
    float_constant_becomes_constant<5>();
    float_constant_becomes_constant<8>();
    float_constant_becomes_constant<64>();
}

TEST(FastTimeBox, HandComputedKf3WithZeroPadding) {
    FastTimeBox<Mag16, 3> b;
    // (0+0+3)/3, (0+3+6)/3, (3+6+9)/3, (6+9+12)/3, (9+12+0)/3, (12+0+0)/3, 0
    const std::array<Mag16, 7> in{3, 6, 9, 12, 0, 0, 0};
    const std::array<Mag16, 7> out{1, 3, 6, 9, 7, 4, 0};
    for (std::size_t n = 0; n < in.size(); ++n) { EXPECT_EQ(b(in[n]), out[n]) << n; }

    FastTimeBox<float, 3> f;
    const std::array<float, 7> fout{1.0F, 3.0F, 6.0F, 9.0F, 7.0F, 4.0F, 0.0F};
    for (std::size_t n = 0; n < in.size(); ++n) {
        EXPECT_FLOAT_EQ(f(static_cast<float>(in[n])), fout[n]) << n;
    }
}

TEST(FastTimeBox, Mag16RoundsToNearestHalvesUp) {
    FastTimeBox<Mag16, 3> b3;
    EXPECT_EQ(b3(1), 0);  // 1/3
    EXPECT_EQ(b3(1), 1);  // 2/3
    EXPECT_EQ(b3(0), 1);  // 2/3
    EXPECT_EQ(b3(0), 0);  // 1/3
    FastTimeBox<Mag16, 2> b2;
    EXPECT_EQ(b2(1), 1);          // 0.5 -> 1
    EXPECT_EQ(b2(2), 2);          // 1.5 -> 2
    EXPECT_EQ(b2(0), 1);          // 1.0
    EXPECT_EQ(b2(65535), 32768);  // 32767.5 -> 32768
    EXPECT_EQ(b2(65535), 65535);
    FastTimeBox<Mag16, 4> b4;
    EXPECT_EQ(b4(2), 1);  // 0.5 -> 1
    EXPECT_EQ(b4(0), 1);  // 0.5 -> 1
    EXPECT_EQ(b4(1), 1);  // 0.75
    EXPECT_EQ(b4(0), 1);  // 0.75
    EXPECT_EQ(b4(0), 0);  // 0.25
}

TEST(FastTimeBox, ResetStartsANewFrame) {
    FastTimeBox<Mag16, 3> b;
    for (const Mag16 v : {Mag16{60000}, Mag16{50000}, Mag16{40000}, Mag16{123}}) { (void)b(v); }
    b.reset();
    EXPECT_EQ(b(3), 1);  // padding is zero again
    EXPECT_EQ(b(6), 3);
    EXPECT_EQ(b(9), 6);

    FastTimeBox<float, 3> f;
    for (const float v : {30000.0F, 20000.25F, 10000.5F}) { (void)f(v); }
    f.reset();
    EXPECT_FLOAT_EQ(f(3.0F), 1.0F);
    EXPECT_FLOAT_EQ(f(6.0F), 3.0F);
    EXPECT_FLOAT_EQ(f(9.0F), 6.0F);
}

template <std::size_t K>
void mag16_random_frames_exact(std::mt19937& rng) {
    std::uniform_int_distribution<int> kind(0, 9);
    std::uniform_int_distribution<int> any(0, 65535);
    std::uniform_int_distribution<int> floor_noise(2800, 4000);
    for (int frame = 0; frame < 40; ++frame) {
        std::vector<std::uint32_t> x(340);
        for (auto& v : x) {
            const int k = kind(rng);
            v = static_cast<std::uint32_t>(k == 0   ? 65535
                                           : k == 1 ? 0
                                           : k < 5  ? any(rng)
                                                    : floor_noise(rng));
        }
        FastTimeBox<Mag16, K> b;
        for (std::size_t n = 0; n < x.size(); ++n) {
            std::uint64_t sum = 0;
            for (std::size_t j = 0; j < K && j <= n; ++j) { sum += x[n - j]; }
            ASSERT_EQ(b(static_cast<Mag16>(x[n])), rounded_mean(sum, K)) << "K=" << K << " n=" << n;
        }
    }
}

TEST(FastTimeBox, Mag16MeanIsExactOnRandomFrames) {
    std::mt19937 rng(21);
    mag16_random_frames_exact<2>(rng);
    mag16_random_frames_exact<3>(rng);
    mag16_random_frames_exact<4>(rng);
    mag16_random_frames_exact<5>(rng);
    mag16_random_frames_exact<7>(rng);
    mag16_random_frames_exact<8>(rng);
    mag16_random_frames_exact<16>(rng);
    mag16_random_frames_exact<33>(rng);
    mag16_random_frames_exact<64>(rng);
}

TEST(FastTimeBox, FloatSumIsExactForIntegerInputs) {
    // "The sum is exact while the inputs are integers": then the mean is the correctly rounded
    // product of the exact window sum with fl(1/K).
    std::mt19937 rng(22);
    std::uniform_int_distribution<int> dist(0, 46340);
    FastTimeBox<float, 5> b;
    std::vector<int> x(1360);
    for (auto& v : x) { v = dist(rng); }
    for (std::size_t n = 0; n < x.size(); ++n) {
        int sum = 0;
        for (std::size_t j = 0; j < 5 && j <= n; ++j) { sum += x[n - j]; }
        ASSERT_EQ(b(static_cast<float>(x[n])), static_cast<float>(sum) * (1.0F / 5.0F)) << n;
    }
}

template <std::size_t K>
double float_worst_drift_lsb(float largest, int frames, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> dist(0.0F, largest);
    double worst = 0.0;
    for (int frame = 0; frame < frames; ++frame) {
        std::vector<double> x(1360);
        FastTimeBox<float, K> b;
        for (std::size_t n = 0; n < x.size(); ++n) {
            const float v = dist(rng);
            x[n] = static_cast<double>(v);
            const double e = std::abs(static_cast<double>(b(v)) - brute_mean(x, n, K));
            worst = std::max(worst, e);
        }
    }
    return worst;
}

// Bound used below. Per sample the running sum takes two roundings (add, subtract), each at
// most half an ulp of a value below (K + 1) * X (X = the largest input): <= 2^-24 (K+1) X.
// The errors add up over the frame without decaying, so after n samples the sum is off by at
// most 2n 2^-24 (K+1) X and the mean by that / K, plus 2^-23 X for fl(1/K) and the product:
// for n = 1360, K = 3, X = 32767 that is 7.1 LSB (a worst case no real frame reaches).
// Roundings of random data are independent and zero-mean, so the drift is a random walk: for
// K = 3 the sum's ulp is <= 2^-7, one rounding has std <= 2^-7 / sqrt(12), 2720 of them give
// a std of 0.12 on the sum, 0.04 LSB on the mean; 0.25 LSB (half a Mag16 step) is > 6 sigma.
double rigorous_drift_bound(std::size_t n, std::size_t k, double largest) {
    return 2.0 * static_cast<double>(n) * std::ldexp(1.0, -24) * static_cast<double>(k + 1) *
               largest / static_cast<double>(k) +
           std::ldexp(1.0, -23) * largest;
}

TEST(FastTimeBox, FloatDriftOverA1360SampleFrameIsSmall) {
    const double x = 32767.0;
    const double w3 = float_worst_drift_lsb<3>(32767.0F, 20, 31);
    const double w2 = float_worst_drift_lsb<2>(32767.0F, 20, 32);
    const double w8 = float_worst_drift_lsb<8>(32767.0F, 20, 33);
    const double w64 = float_worst_drift_lsb<64>(32767.0F, 20, 34);
    EXPECT_LE(w3, rigorous_drift_bound(1360, 3, x));
    EXPECT_LE(w2, rigorous_drift_bound(1360, 2, x));
    EXPECT_LE(w8, rigorous_drift_bound(1360, 8, x));
    EXPECT_LE(w64, rigorous_drift_bound(1360, 64, x));
    EXPECT_LT(w3, 0.25) << "drift must stay below half a Mag16 step";
    EXPECT_LT(w2, 0.25);
    EXPECT_LT(w8, 0.25);
    EXPECT_LT(w64, 0.25);
    std::printf("float box drift over 1360 samples up to 32767 LSB: K=2 %.4f, K=3 %.4f, "
                "K=8 %.4f, K=64 %.4f LSB\n",
                w2, w3, w8, w64);
}

TEST(FastTimeBox, FloatDriftWithinAFewUlpOfTheLargestInputAsDocumented) {
    // box.hpp: "for fractional inputs its rounding drift over a frame stays below a few ulp of
    // the largest input (tested)". Taken as <= 8 ulp of the largest input over the longest
    // benchmarked frame (1360 samples).
    const float largest = 32767.0F;
    const double ulp = static_cast<double>(std::nextafter(largest, 1.0e9F) - largest);
    const double w3 = float_worst_drift_lsb<3>(largest, 20, 41);
    EXPECT_LE(w3, 8.0 * ulp) << "drift " << w3 << " LSB = " << w3 / ulp
                             << " ulp of the largest input";
}

TEST(FastTimeBox, FloatNeverNegative) {
    // Rounding drift after large values must not turn a mean of zeros into a negative value.
    std::mt19937 rng(23);
    std::uniform_real_distribution<float> big(0.0F, 46341.0F);
    std::uniform_real_distribution<float> tiny(0.0F, 0.01F);
    for (int trial = 0; trial < 2000; ++trial) {
        FastTimeBox<float, 3> b;
        for (int n = 0; n < 20; ++n) { ASSERT_GE(b((n % 2) != 0 ? big(rng) : tiny(rng)), 0.0F); }
        for (int n = 0; n < 6; ++n) {
            const float y = b(0.0F);
            ASSERT_GE(y, 0.0F);
            ASSERT_FALSE(std::signbit(y));
        }
        // after K zeros the exact mean is 0; drift may leave a tiny residue, never below 0
        EXPECT_LT(b(0.0F), 0.1F);
    }
}

}  // namespace

// SPDX-License-Identifier: Apache-2.0
// Slow-time EMA across measurements (paper: "Motor Noise"):
// y[i]_n = (K_s - 1)/K_s y[i]_{n-1} + x[i]_n / K_s, seeded by the first frame.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <random>
#include <vector>

#include "batdeck/dsp/ema.hpp"

namespace {

using batdeck::Mag16;
using batdeck::SlowTimeEma;

/// Feeds one frame and closes it.
template <class Ema, class T, std::size_t N>
std::array<T, N> feed(Ema& ema, const std::array<T, N>& frame) {
    std::array<T, N> out{};
    for (std::size_t i = 0; i < N; ++i) { out[i] = ema(i, frame[i]); }
    ema.end_frame();
    return out;
}

TEST(SlowTimeEma, KsOneIsTheIdentity) {
    SlowTimeEma<Mag16, 4, 1> m;
    SlowTimeEma<float, 4, 1> f;
    std::mt19937 rng(1);
    std::uniform_int_distribution<int> dist(0, 65535);
    for (int n = 0; n < 200; ++n) {
        std::array<Mag16, 4> x{};
        std::array<float, 4> xf{};
        for (std::size_t i = 0; i < 4; ++i) {
            x[i] = static_cast<Mag16>(dist(rng));
            xf[i] = static_cast<float>(x[i]) * 0.37F;
        }
        EXPECT_EQ(feed(m, x), x);
        EXPECT_EQ(feed(f, xf), xf);
        for (std::size_t i = 0; i < 4; ++i) {
            EXPECT_EQ(m.values()[i], x[i]);
            EXPECT_EQ(f.values()[i], xf[i]);
        }
    }
}

TEST(SlowTimeEma, FirstFrameSeedsTheState) {
    SlowTimeEma<Mag16, 3, 3> m;
    EXPECT_FALSE(m.seeded());
    for (const Mag16 v : m.values()) { EXPECT_EQ(v, 0); }
    const std::array<Mag16, 3> first{3400, 12000, 65535};
    EXPECT_EQ(feed(m, first), first) << "no ramp from zero";
    EXPECT_TRUE(m.seeded());
    EXPECT_EQ(m.values()[0], 3400);
    EXPECT_EQ(m.values()[2], 65535);

    SlowTimeEma<float, 3, 3> f;
    EXPECT_FALSE(f.seeded());
    const std::array<float, 3> ff{1700.25F, 6000.0F, 46340.95F};
    EXPECT_EQ(feed(f, ff), ff);
    EXPECT_TRUE(f.seeded());
}

TEST(SlowTimeEma, SeededOnlyAfterEndFrame) {
    SlowTimeEma<Mag16, 2, 3> m;
    EXPECT_EQ(m(0, 300), 300);
    EXPECT_EQ(m(1, 600), 600);
    EXPECT_FALSE(m.seeded()) << "the whole first frame seeds, not just its first sample";
    m.end_frame();
    EXPECT_EQ(m(0, 600), 400);
}

TEST(SlowTimeEma, Mag16HandComputedKs3) {
    SlowTimeEma<Mag16, 1, 3> m;
    EXPECT_EQ(m(0, 300), 300);
    m.end_frame();
    EXPECT_EQ(m(0, 600), 400);  // 300 + 300/3
    m.end_frame();
    EXPECT_EQ(m(0, 0), 267);  // 400 - 133.33 -> 400 - 133
    m.end_frame();
    EXPECT_EQ(m(0, 268), 267);  // d = 1: 0.33 -> 0
    m.end_frame();
    EXPECT_EQ(m(0, 269), 268);  // d = 2: 0.67 -> 1
    m.end_frame();
    EXPECT_EQ(m(0, 266), 267);  // d = -2: -0.67 -> -1
    m.end_frame();
    EXPECT_EQ(m(0, 266), 267);  // d = -1: -0.33 -> 0
    m.end_frame();
    EXPECT_EQ(m(0, 65535), 267 + 21756);  // d = 65268: 21756
    m.end_frame();
    EXPECT_EQ(m.values()[0], 22023);
}

TEST(SlowTimeEma, Mag16HalvesRoundUpAtKs4) {
    SlowTimeEma<Mag16, 1, 4> m;
    (void)m(0, 1000);
    m.end_frame();
    EXPECT_EQ(m(0, 1002), 1001);  // +0.5 -> +1
    m.end_frame();
    EXPECT_EQ(m(0, 999), 1001);  // -0.5 -> 0
    m.end_frame();
    EXPECT_EQ(m(0, 995), 1000);  // -1.5 -> -1
    m.end_frame();
    EXPECT_EQ(m(0, 1006), 1002);  // +1.5 -> +2
}

TEST(SlowTimeEma, FloatHandComputedKs3) {
    SlowTimeEma<float, 1, 3> f;
    EXPECT_EQ(f(0, 300.0F), 300.0F);
    f.end_frame();
    EXPECT_NEAR(static_cast<double>(f(0, 600.0F)), 400.0, 1e-4);
    f.end_frame();
    EXPECT_NEAR(static_cast<double>(f(0, 0.0F)), 800.0 / 3.0, 1e-4);
    f.end_frame();
    EXPECT_NEAR(static_cast<double>(f(0, 1000.0F)), 800.0 / 3.0 * 2.0 / 3.0 + 1000.0 / 3.0, 1e-4);
}

TEST(SlowTimeEma, PerSampleIndexStateIsIndependent) {
    SlowTimeEma<Mag16, 3, 3> m;
    (void)feed(m, std::array<Mag16, 3>{300, 3000, 30000});
    const auto y = feed(m, std::array<Mag16, 3>{600, 0, 30000});
    EXPECT_EQ(y[0], 400);
    EXPECT_EQ(y[1], 2000);
    EXPECT_EQ(y[2], 30000);
}

TEST(SlowTimeEma, Mag16ConstantStaysExactlyConstant) {
    for (const std::uint32_t c : {0U, 1U, 3400U, 12000U, 65534U, 65535U}) {
        SlowTimeEma<Mag16, 1, 3> m3;
        SlowTimeEma<Mag16, 1, 4> m4;
        SlowTimeEma<Mag16, 1, 7> m7;
        for (int n = 0; n < 100; ++n) {
            ASSERT_EQ(m3(0, static_cast<Mag16>(c)), c);
            ASSERT_EQ(m4(0, static_cast<Mag16>(c)), c);
            ASSERT_EQ(m7(0, static_cast<Mag16>(c)), c);
            m3.end_frame();
            m4.end_frame();
            m7.end_frame();
        }
    }
}

template <std::size_t K>
void mag16_converges_to_constant(std::uint32_t start, std::uint32_t c) {
    // From another level it ends within the rounding dead band: |y - c| <= (K-1)/2 steps for
    // odd K, K/2 for powers of two (the bound on the deviation from the real recursion, which
    // itself converges to c).
    SlowTimeEma<Mag16, 1, K> m;
    (void)m(0, static_cast<Mag16>(start));
    m.end_frame();
    for (int n = 0; n < 400; ++n) {
        (void)m(0, static_cast<Mag16>(c));
        m.end_frame();
    }
    const double band = (K % 2 == 1) ? (K - 1) / 2.0 : K / 2.0;
    EXPECT_LE(std::abs(static_cast<double>(m.values()[0]) - c), band)
        << "K=" << K << " from " << start;
    // and it stops there
    const Mag16 settled = m.values()[0];
    (void)m(0, static_cast<Mag16>(c));
    EXPECT_EQ(m.values()[0], settled);
}

TEST(SlowTimeEma, Mag16ConstantInputConverges) {
    for (const auto& [a, b] : {std::pair{0U, 12000U}, std::pair{65535U, 3400U},
                               std::pair{3400U, 65535U}, std::pair{12000U, 0U}}) {
        mag16_converges_to_constant<2>(a, b);
        mag16_converges_to_constant<3>(a, b);
        mag16_converges_to_constant<4>(a, b);
        mag16_converges_to_constant<5>(a, b);
        mag16_converges_to_constant<8>(a, b);
        mag16_converges_to_constant<9>(a, b);
    }
    // K = 3 from 0 to 12000: d = 1 stops it (1/3 rounds to 0), so it ends exactly at c - 1.
    SlowTimeEma<Mag16, 1, 3> m;
    (void)m(0, 0);
    m.end_frame();
    for (int n = 0; n < 100; ++n) {
        (void)m(0, 12000);
        m.end_frame();
    }
    EXPECT_EQ(m.values()[0], 11999);
}

TEST(SlowTimeEma, FloatConstantInputConverges) {
    for (const float start : {0.0F, 1700.0F, 32767.5F}) {
        for (const float c : {1700.0F, 6000.0F, 6000.3F}) {
            SlowTimeEma<float, 1, 3> f3;
            SlowTimeEma<float, 1, 8> f8;
            (void)f3(0, start);
            (void)f8(0, start);
            f3.end_frame();
            f8.end_frame();
            for (int n = 0; n < 300; ++n) {
                (void)f3(0, c);
                (void)f8(0, c);
                f3.end_frame();
                f8.end_frame();
            }
            EXPECT_NEAR(static_cast<double>(f3.values()[0]), static_cast<double>(c), 1e-3)
                << start << " -> " << c;
            // y stops moving once (c - y) / K is below half an ulp of y: within K/2 ulp of c
            // (ulp = 2^-11 here), i.e. 0.73e-3 at K = 3 and 1.95e-3 at K = 8.
            EXPECT_NEAR(static_cast<double>(f8.values()[0]), static_cast<double>(c),
                        4.0 * std::ldexp(1.0, -11) + 1e-9)
                << start << " -> " << c;
        }
    }
    // seeded with the constant: stays exactly there
    SlowTimeEma<float, 1, 3> f;
    for (int n = 0; n < 50; ++n) {
        ASSERT_EQ(f(0, 1700.37F), 1700.37F);
        f.end_frame();
    }
}

TEST(SlowTimeEma, ResetReturnsToUnseeded) {
    SlowTimeEma<Mag16, 2, 3> m;
    (void)feed(m, std::array<Mag16, 2>{100, 200});
    (void)feed(m, std::array<Mag16, 2>{400, 500});
    m.reset();
    EXPECT_FALSE(m.seeded());
    EXPECT_EQ(m.values()[0], 0);
    EXPECT_EQ(m.values()[1], 0);
    EXPECT_EQ(feed(m, std::array<Mag16, 2>{7, 9}), (std::array<Mag16, 2>{7, 9})) << "seeds again";

    SlowTimeEma<float, 2, 3> f;
    (void)feed(f, std::array<float, 2>{100.0F, 200.0F});
    (void)feed(f, std::array<float, 2>{400.0F, 500.0F});
    f.reset();
    EXPECT_FALSE(f.seeded());
    EXPECT_EQ(f.values()[0], 0.0F);
    EXPECT_EQ(feed(f, std::array<float, 2>{7.5F, 9.5F}), (std::array<float, 2>{7.5F, 9.5F}));
}

TEST(SlowTimeEma, StateIsTheRamCost) {
    static_assert(sizeof(SlowTimeEma<Mag16, 320, 3>) <= 320 * 2 + 2);
    static_assert(sizeof(SlowTimeEma<float, 320, 3>) <= 320 * 4 + 4);
    static_assert(SlowTimeEma<Mag16, 320, 3>::size == 320);
    static_assert(SlowTimeEma<Mag16, 320, 3>::smoothing == 3);
    SlowTimeEma<Mag16, 8, 3> m;
    EXPECT_EQ(m.values().size(), 8U);
    EXPECT_EQ(m.data(), m.values().data());
}

// Deviation of the Mag16 EMA from the real-valued recursion y += (x - y) / K computed in double
// on the same Mag16 inputs, seeded identically. Returned in LSB (1 LSB = 2 Mag16 steps).
template <std::size_t K>
double worst_deviation_lsb(std::uint32_t seed, int frames, double& mean_abs) {
    constexpr std::size_t n = 64;  // independent sample indices = independent sequences
    SlowTimeEma<Mag16, n, K> m;
    std::array<double, n> real{};
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> any(0, 65535);
    std::uniform_int_distribution<int> kind(0, 19);
    std::normal_distribution<double> noise(3400.0, 700.0);  // floor ~1700 LSB
    std::uniform_int_distribution<int> near(-4, 4);
    std::array<int, n> level{};
    for (auto& l : level) { l = any(rng); }
    double worst = 0.0;
    double sum_abs = 0.0;
    std::size_t count = 0;
    for (int f = 0; f < frames; ++f) {
        for (std::size_t i = 0; i < n; ++i) {
            // mixes: full-scale steps 0 <-> 65535, random jumps, noise around a floor, and
            // slow dithering around a level (where the rounding bias is largest)
            const int k = kind(rng);
            if (k == 0) {
                level[i] = level[i] > 32767 ? 0 : 65535;
            } else if (k == 1) {
                level[i] = any(rng);
            }
            int x = level[i];
            if (i % 4 == 1) {
                x = static_cast<int>(std::clamp(noise(rng), 0.0, 65535.0));
            } else if (i % 4 == 2) {
                x = std::clamp(level[i] + near(rng), 0, 65535);
            }
            const auto xm = static_cast<Mag16>(x);
            const Mag16 y = m(i, xm);
            if (f == 0) {
                real[i] = x;
            } else {
                real[i] += (x - real[i]) / static_cast<double>(K);
            }
            const double e = std::abs(static_cast<double>(y) - real[i]) / 2.0;
            worst = std::max(worst, e);
            sum_abs += e;
            ++count;
        }
        m.end_frame();
    }
    mean_abs = sum_abs / static_cast<double>(count);
    return worst;
}

TEST(SlowTimeEma, Mag16DeviationFromRealRecursionAtKs3) {
    double mean = 0.0;
    const double worst = worst_deviation_lsb<3>(101, 5000, mean);
    std::printf("K_s=3: worst deviation %.4f LSB, mean %.4f LSB\n", worst, mean);
    EXPECT_LE(worst, 1.0) << "the issue: at most 1 LSB at K_s = 3";
    EXPECT_LE(worst, 0.5 + 1e-3) << "ema.hpp: below (K_s - 1)/2 half-LSB steps = 0.5 LSB";
    EXPECT_GT(worst, 0.3) << "the test must exercise the rounding";
}

template <std::size_t K>
void check_general_bound(std::uint32_t seed) {
    double mean = 0.0;
    const double worst = worst_deviation_lsb<K>(seed, 3000, mean);
    std::printf("K_s=%zu: worst deviation %.4f LSB, mean %.4f LSB\n", K, worst, mean);
    EXPECT_LE(worst, static_cast<double>(K) / 4.0 + 1e-9) << "K_s=" << K << ": K_s/4 LSB";
    if constexpr (K % 2 == 1) {
        EXPECT_LE(worst, (static_cast<double>(K) - 1.0) / 4.0 + 1e-9) << "odd K_s: (K_s-1)/2 steps";
    }
}

TEST(SlowTimeEma, Mag16DeviationFromRealRecursionGeneral) {
    check_general_bound<2>(102);
    check_general_bound<4>(103);
    check_general_bound<5>(104);
    check_general_bound<7>(105);
    check_general_bound<8>(106);
}

TEST(SlowTimeEma, PowerOfTwoBoundIsReached) {
    // For powers of two the rounding error reaches half a step (halves round up), so the
    // dead band is K/2 steps = K/4 LSB: at K_s = 8, approaching c from above stops at c + 4
    // (d = -4: -0.5 rounds to 0) while the real recursion goes on to c.
    SlowTimeEma<Mag16, 1, 8> m;
    double real = 20000.0;
    (void)m(0, 20000);
    m.end_frame();
    for (int n = 0; n < 400; ++n) {
        (void)m(0, 10000);
        real += (10000.0 - real) / 8.0;
        m.end_frame();
    }
    EXPECT_EQ(m.values()[0], 10004);
    const double deviation_lsb = (m.values()[0] - real) / 2.0;
    EXPECT_LE(deviation_lsb, 8.0 / 4.0 + 1e-9);
    EXPECT_GT(deviation_lsb, 1.99);
}

}  // namespace

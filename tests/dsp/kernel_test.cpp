// SPDX-License-Identifier: Apache-2.0
// The x86 SIMD kernels of the reference chain against the portable formulas, called directly:
// round_div4 on every difference a Mag16 EMA can see, sqrtf_ema (SSE2) and sqrtf_ema_avx2 on
// random and corner inputs, with counts that are not multiples of the vector width (tails).

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

#include "batdeck/core/fixed.hpp"
#include "batdeck/core/iq_sample.hpp"
#include "batdeck/dsp/kernels/reference_sse2.hpp"

namespace {

using batdeck::IqSample;
using batdeck::Mag16;

constexpr std::size_t none = static_cast<std::size_t>(-1);

/// floor(d / k + 1/2) exactly.
std::int64_t round_half_up(std::int64_t d, std::int64_t k) {
    const std::int64_t a = 2 * d + k;
    const std::int64_t b = 2 * k;
    const std::int64_t q = a / b;
    return (a % b != 0 && a < 0) ? q - 1 : q;
}

/// Mag16 of a pair, from first principles: the correctly rounded float root (via double,
/// which rounds the root correctly to float), doubled, truncated, saturated at 65535.
std::int64_t reference_mag16(IqSample s) {
    const auto n = static_cast<std::uint32_t>(std::int64_t{s.q} * s.q + std::int64_t{s.i} * s.i);
    const auto root = static_cast<float>(std::sqrt(static_cast<double>(static_cast<float>(n))));
    const double half_steps = 2.0 * static_cast<double>(root);
    return half_steps >= 65535.0 ? 65535 : static_cast<std::int64_t>(half_steps);
}

/// The chain the kernels implement: returns the first offset above the threshold.
template <std::size_t Ks>
std::size_t reference_chain(const IqSample* frame, std::size_t count, Mag16* state, bool seeded,
                            Mag16 threshold) {
    std::size_t first = none;
    for (std::size_t j = 0; j < count; ++j) {
        const std::int64_t x = reference_mag16(frame[j]);
        std::int64_t y = x;
        if (seeded) { y = state[j] + round_half_up(x - state[j], static_cast<std::int64_t>(Ks)); }
        if (y < 0 || y > 65535) { ADD_FAILURE() << "EMA left the Mag16 range: " << y; }
        state[j] = static_cast<Mag16>(y);
        if (first == none && y > threshold) { first = j; }
    }
    return first;
}

#if defined(BATDECK_ARCH_SSE2)

template <std::size_t Ks>
void check_round_div4() {
    std::int64_t bad = 0;
    std::int32_t first_bad = 0;
    alignas(16) std::array<std::int32_t, 4> in{};
    alignas(16) std::array<std::int32_t, 4> out{};
    for (std::int32_t d = -65535; d <= 65535; d += 4) {
        for (std::int32_t l = 0; l < 4; ++l) {
            in[static_cast<std::size_t>(l)] = std::min(d + l, 65535);
        }
        const __m128i r = batdeck::kernel_sse2::round_div4<Ks>(
            _mm_load_si128(reinterpret_cast<const __m128i*>(in.data())));
        _mm_store_si128(reinterpret_cast<__m128i*>(out.data()), r);
        for (std::size_t l = 0; l < 4; ++l) {
            const std::int32_t v = in[l];
            if (out[l] != batdeck::round_div<static_cast<std::uint32_t>(Ks)>(v) ||
                out[l] != round_half_up(v, static_cast<std::int64_t>(Ks))) {
                if (bad == 0) { first_bad = v; }
                ++bad;
            }
        }
    }
    EXPECT_EQ(bad, 0) << "round_div4<" << Ks << "> first wrong at d = " << first_bad;
}

TEST(KernelSse2, RoundDiv4EveryDifference) {
    static_assert(batdeck::kernel_sse2::supports_ks<1>);
    static_assert(batdeck::kernel_sse2::supports_ks<3>);
    static_assert(batdeck::kernel_sse2::supports_ks<255>);
    static_assert(!batdeck::kernel_sse2::supports_ks<256>);  // above 255, even a power of two
    static_assert(!batdeck::kernel_sse2::supports_ks<257>);
    static_assert(!batdeck::kernel_sse2::supports_ks<6>);
    static_assert(!batdeck::kernel_sse2::supports_ks<0>);
    check_round_div4<1>();
    check_round_div4<2>();
    check_round_div4<3>();
    check_round_div4<4>();
    check_round_div4<5>();
    check_round_div4<7>();
    check_round_div4<8>();
    check_round_div4<9>();
    check_round_div4<15>();
    check_round_div4<16>();
    check_round_div4<31>();
    check_round_div4<33>();
    check_round_div4<63>();
    check_round_div4<64>();
    check_round_div4<127>();
    check_round_div4<128>();
    check_round_div4<255>();
}

TEST(KernelSse2, Mag16OfFourPairs) {
    const std::array<IqSample, 12> p{{{0, 0},
                                      {3, 4},
                                      {-32768, -32768},
                                      {-32768, 32767},
                                      {32767, 32767},
                                      {-32768, 0},
                                      {1, 1},
                                      {1700, -1},
                                      {23170, 23170},
                                      {23170, 23171},
                                      {32767, 32238},
                                      {-5, 12}}};
    for (std::size_t j = 0; j < p.size(); j += 4) {
        alignas(16) std::array<std::int32_t, 4> out{};
        _mm_store_si128(reinterpret_cast<__m128i*>(out.data()),
                        batdeck::kernel_sse2::mag16_4(&p[j]));
        for (std::size_t l = 0; l < 4; ++l) {
            EXPECT_EQ(out[l], reference_mag16(p[j + l])) << p[j + l].q << ", " << p[j + l].i;
        }
    }
}

struct Corner {
    std::int16_t q, i;
};
constexpr std::array<Corner, 10> corners{{{-32768, -32768},
                                          {32767, 32767},
                                          {-32768, 32767},
                                          {0, 0},
                                          {0, -32768},
                                          {32767, 0},
                                          {1, 0},
                                          {-1, -1},
                                          {16384, -16384},
                                          {23170, 23170}}};

std::vector<IqSample> random_frame(std::mt19937& rng, std::size_t n) {
    std::uniform_int_distribution<int> kind(0, 15);
    std::uniform_int_distribution<int> any(-32768, 32767);
    std::uniform_int_distribution<int> small(-3000, 3000);
    std::uniform_int_distribution<std::size_t> corner(0, corners.size() - 1);
    std::vector<IqSample> f(n);
    for (auto& s : f) {
        const int k = kind(rng);
        if (k == 0) {
            const Corner c = corners[corner(rng)];
            s = IqSample{c.q, c.i};
        } else if (k < 6) {
            s = IqSample{static_cast<std::int16_t>(any(rng)), static_cast<std::int16_t>(any(rng))};
        } else {
            s = IqSample{static_cast<std::int16_t>(small(rng)),
                         static_cast<std::int16_t>(small(rng))};
        }
    }
    return f;
}

template <class Kernel>
void check_kernel(Kernel kernel, std::size_t count, std::size_t ks_value,
                  std::size_t (*reference)(const IqSample*, std::size_t, Mag16*, bool, Mag16),
                  std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> thr(0, 65535);
    std::uniform_int_distribution<int> any(0, 65535);
    std::vector<Mag16> expected(count);
    std::vector<Mag16> got(count);
    for (int trial = 0; trial < 250; ++trial) {
        const std::vector<IqSample> frame = random_frame(rng, count);
        const bool seeded = trial % 5 != 0;
        if (trial % 50 == 0 || !seeded) {
            for (std::size_t j = 0; j < count; ++j) {
                expected[j] = got[j] = static_cast<Mag16>(any(rng));
            }
        }
        // thresholds: random, the paper's 12000, and the extremes
        const int t = trial % 7 == 0   ? 0
                      : trial % 7 == 1 ? 65535
                      : trial % 7 == 2 ? 12000
                                       : thr(rng);
        const auto threshold = static_cast<Mag16>(t);
        const std::size_t want = reference(frame.data(), count, expected.data(), seeded, threshold);
        const std::size_t have = kernel(frame.data(), got.data(), seeded, threshold);
        ASSERT_EQ(have, want) << "K_s=" << ks_value << " count=" << count << " trial " << trial;
        for (std::size_t j = 0; j < count; ++j) {
            ASSERT_EQ(got[j], expected[j])
                << "K_s=" << ks_value << " count=" << count << " j=" << j << " trial " << trial;
        }
    }
}

template <std::size_t Ks, std::size_t Count>
void check_sse2(std::uint32_t seed) {
    check_kernel(
        [](const IqSample* f, Mag16* s, bool seeded, Mag16 t) {
            return batdeck::kernel_sse2::sqrtf_ema<Ks, Count>(f, s, seeded, t);
        },
        Count, Ks,
        [](const IqSample* f, std::size_t c, Mag16* s, bool seeded, Mag16 t) {
            return reference_chain<Ks>(f, c, s, seeded, t);
        },
        seed);
}

template <std::size_t Ks>
void check_sse2_counts() {
    check_sse2<Ks, 1>(1);
    check_sse2<Ks, 4>(2);
    check_sse2<Ks, 13>(3);
    check_sse2<Ks, 67>(4);
    check_sse2<Ks, 320>(5);
}

TEST(KernelSse2, SqrtfEmaMatchesThePortableChain) {
    check_sse2_counts<1>();
    check_sse2_counts<2>();
    check_sse2_counts<3>();
    check_sse2_counts<4>();
    check_sse2_counts<5>();
    check_sse2_counts<7>();
    check_sse2_counts<8>();
    check_sse2_counts<255>();
}

TEST(KernelSse2, SqrtfEmaFirstCrossingInTheTail) {
    // 13 samples: body of 12, one tail sample; the only crossing is in the tail.
    std::array<IqSample, 13> frame{};
    for (auto& s : frame) { s = IqSample{1700, 0}; }
    frame[12] = IqSample{8000, 0};
    std::array<Mag16, 13> state{};
    EXPECT_EQ((batdeck::kernel_sse2::sqrtf_ema<3, 13>(frame.data(), state.data(), false, 12000)),
              12U);
    EXPECT_EQ(state[0], 3400);
    EXPECT_EQ(state[12], 16000);
    // seeded: 3400 + round((16000 - 3400) / 3) = 7600 at the tail, under the threshold
    std::array<Mag16, 13> state2{};
    state2.fill(3400);
    EXPECT_EQ((batdeck::kernel_sse2::sqrtf_ema<3, 13>(frame.data(), state2.data(), true, 12000)),
              none);
    EXPECT_EQ(state2[12], 7600);
    EXPECT_EQ(state2[0], 3400);
}

#if defined(BATDECK_HAS_AVX2_KERNEL)
template <std::size_t Ks, std::size_t Count>
void check_avx2(std::uint32_t seed) {
    check_kernel(
        [](const IqSample* f, Mag16* s, bool seeded, Mag16 t) {
            return batdeck::kernel_sse2::sqrtf_ema_avx2<Ks, Count>(f, s, seeded, t);
        },
        Count, Ks,
        [](const IqSample* f, std::size_t c, Mag16* s, bool seeded, Mag16 t) {
            return reference_chain<Ks>(f, c, s, seeded, t);
        },
        seed);
}

template <std::size_t Ks>
void check_avx2_counts() {
    check_avx2<Ks, 1>(11);
    check_avx2<Ks, 7>(12);
    check_avx2<Ks, 8>(13);
    check_avx2<Ks, 13>(14);
    check_avx2<Ks, 67>(15);
    check_avx2<Ks, 320>(16);
}

TEST(KernelAvx2, SqrtfEmaMatchesThePortableChain) {
    if (!batdeck::kernel_sse2::cpu_has_avx2()) { GTEST_SKIP() << "this CPU has no AVX2"; }
    check_avx2_counts<1>();
    check_avx2_counts<2>();
    check_avx2_counts<3>();
    check_avx2_counts<4>();
    check_avx2_counts<5>();
    check_avx2_counts<7>();
    check_avx2_counts<8>();
    check_avx2_counts<255>();
}

TEST(KernelAvx2, FirstCrossingInBodyTailAndSecondVector) {
    if (!batdeck::kernel_sse2::cpu_has_avx2()) { GTEST_SKIP() << "this CPU has no AVX2"; }
    for (std::size_t at = 0; at < 67; ++at) {
        std::array<IqSample, 67> frame{};
        for (auto& s : frame) { s = IqSample{0, -1700}; }
        frame[at] = IqSample{-6001, 0};
        if (at + 5 < 67) { frame[at + 5] = IqSample{-32768, -32768}; }  // a later, bigger peak
        std::array<Mag16, 67> state{};
        EXPECT_EQ(
            (batdeck::kernel_sse2::sqrtf_ema_avx2<3, 67>(frame.data(), state.data(), false, 12000)),
            at);
        std::array<Mag16, 67> state4{};
        EXPECT_EQ(
            (batdeck::kernel_sse2::sqrtf_ema<3, 67>(frame.data(), state4.data(), false, 12000)),
            at);
        EXPECT_EQ(state, state4);
    }
}
#endif

TEST(KernelSse2, BestKernelMatches) {
    std::mt19937 rng(77);
    for (int trial = 0; trial < 200; ++trial) {
        const std::vector<IqSample> frame = random_frame(rng, 67);
        std::array<Mag16, 67> a{};
        std::array<Mag16, 67> b{};
        a.fill(5000);
        b.fill(5000);
        const std::size_t ra =
            batdeck::kernel_sse2::sqrtf_ema_best<5, 67>(frame.data(), a.data(), true, 20000);
        const std::size_t rb = reference_chain<5>(frame.data(), 67, b.data(), true, 20000);
        ASSERT_EQ(ra, rb);
        ASSERT_EQ(a, b);
    }
}

#else
TEST(KernelSse2, NotBuilt) { GTEST_SKIP() << "no SSE2 kernel on this target"; }
#endif

}  // namespace

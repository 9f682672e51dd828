// SPDX-License-Identifier: Apache-2.0
// The reference chain's amplitude kernel (kernels/packed_reference.hpp `amplitude_ema`, its C++
// form with the portable helpers) against first principles: to_mag16 of an integer amplitude
// (2 a saturated at 65535), y + floor((x - y) / K_s + 1/2), the first value above the threshold;
// on random and corner frames (0, 65535, 32768 and up, samples exactly at the threshold and one
// half-LSB step above it), for every K_s the kernel supports, frame lengths around its block
// sizes, seeded and unseeded, aligned and 2-byte aligned. The same generated frames go through
// `EchoPipeline::process` and `process_portable` (tests/golden/amplitude_stress.hpp, which the
// bare-metal golden image runs against the Cortex-M4 assembly).

#include <gtest/gtest.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "batdeck/batdeck.hpp"
#include "batdeck/dsp/kernels/packed_reference.hpp"
#include "batdeck/dsp/kernels/reference.hpp"
#include "golden/amplitude_stress.hpp"

namespace {

using batdeck::Mag16;
namespace k4 = batdeck::packed;
constexpr std::size_t none = static_cast<std::size_t>(-1);

std::int64_t round_half_up(std::int64_t d, std::int64_t k) {
    const std::int64_t a = 2 * d + k;
    const std::int64_t b = 2 * k;
    const std::int64_t q = a / b;
    return (a % b != 0 && a < 0) ? q - 1 : q;
}

/// The chain from first principles; returns the first offset above the threshold.
std::size_t reference_chain(const std::uint16_t* a, std::size_t count, Mag16* state, bool seeded,
                            Mag16 threshold, std::int64_t ks) {
    std::size_t first = none;
    for (std::size_t j = 0; j < count; ++j) {
        const std::int64_t x = std::min<std::int64_t>(2 * std::int64_t{a[j]}, 65535);
        const std::int64_t y = seeded ? state[j] + round_half_up(x - state[j], ks) : x;
        if (y < 0 || y > 65535) { ADD_FAILURE() << "EMA left the Mag16 range: " << y; }
        state[j] = static_cast<Mag16>(y);
        if (first == none && y > threshold) { first = j; }
    }
    return first;
}

/// A frame of `count` amplitudes of one of several kinds.
void fill(std::mt19937& rng, std::uint16_t* a, std::size_t count, Mag16 threshold) {
    std::uniform_int_distribution<int> kind(0, 5);
    std::uniform_int_distribution<int> any(0, 65535);
    std::uniform_int_distribution<int> floor(1000, 6000);
    const int k = kind(rng);
    for (std::size_t j = 0; j < count; ++j) {
        int v = 0;
        switch (k) {
            case 0: v = any(rng); break;
            case 1: v = (any(rng) & 1) != 0 ? 65535 : 0; break;
            case 2: v = threshold / 2 + ((any(rng) % 4) == 0 ? 1 : 0); break;  // at the threshold
            case 3: v = 32768 + any(rng) / 2; break;                           // saturates
            default: v = floor(rng); break;
        }
        a[j] = static_cast<std::uint16_t>(v);
    }
}

template <std::size_t Ks, std::size_t Count>
void check_kernel(std::uint32_t seed) {
    std::mt19937 rng(seed);
    // 4-byte aligned buffers with room for a 2-byte offset
    alignas(4) std::array<std::uint16_t, Count + 2> in{};
    alignas(4) std::array<Mag16, Count + 2> state{};
    std::array<Mag16, Count + 2> expect{};
    std::uniform_int_distribution<int> thr(1, 40000);
    unsigned crossings = 0;
    std::size_t offset = 0;
    for (int frame = 0; frame < 300; ++frame) {
        // every fifth frame 2-byte aligned (the fallback), the history moved along
        const std::size_t next = (frame % 5 == 4) ? 1 : 0;
        if (next != offset) {
            const std::vector<Mag16> history(expect.begin() + static_cast<std::ptrdiff_t>(offset),
                                             expect.begin() +
                                                 static_cast<std::ptrdiff_t>(offset + Count));
            for (std::size_t j = 0; j < Count; ++j) {
                state[next + j] = expect[next + j] = history[j];
            }
            offset = next;
        }
        if (frame % 13 == 0) {  // any history
            for (std::size_t j = 0; j < Count; ++j) {
                state[offset + j] = expect[offset + j] = static_cast<Mag16>(rng());
            }
        }
        const bool seeded = frame % 11 != 0;
        const auto threshold =
            static_cast<Mag16>(frame % 7 == 0 ? 12000 : thr(rng));  // 12000: the paper's 6000 LSB
        fill(rng, in.data() + offset, Count, threshold);
        const std::size_t want = reference_chain(in.data() + offset, Count, expect.data() + offset,
                                                 seeded, threshold, Ks);
        const std::size_t got = k4::amplitude_ema<Ks, Count>(
            in.data() + offset, state.data() + offset, seeded, threshold);
        ASSERT_EQ(got, want) << "K_s " << Ks << ", " << Count << " samples, frame " << frame;
        for (std::size_t j = 0; j < Count; ++j) {
            ASSERT_EQ(state[offset + j], expect[offset + j])
                << "K_s " << Ks << ", " << Count << " samples, frame " << frame << ", sample " << j;
        }
        crossings += want != none ? 1U : 0U;
    }
    EXPECT_GT(crossings, 30U) << "the threshold test was not exercised";
    EXPECT_LT(crossings, 290U) << "frames without a crossing were not exercised";
}

template <std::size_t Ks>
void check_lengths() {
    check_kernel<Ks, 1>(1);
    check_kernel<Ks, 2>(2);
    check_kernel<Ks, 3>(3);
    check_kernel<Ks, 7>(4);
    check_kernel<Ks, 8>(5);
    check_kernel<Ks, 9>(6);
    check_kernel<Ks, 17>(7);
    check_kernel<Ks, 33>(8);
    check_kernel<Ks, 41>(9);
    check_kernel<Ks, 320>(10);
    check_kernel<Ks, 321>(11);
}

TEST(AmplitudeKernel, MatchesFirstPrinciplesForEveryKs) {
    check_lengths<1>();
    check_lengths<2>();
    check_lengths<3>();
    check_lengths<4>();
    check_lengths<5>();
    check_lengths<7>();
    check_lengths<8>();
    check_lengths<16>();
    check_lengths<1023>();
}

TEST(AmplitudeKernel, ThresholdExactlyHitIsNotACrossing) {
    // Seeded with the frame itself (y = x exactly): 6000 LSB is Mag16 12000, not above 12000;
    // 6001 LSB is. Every position of an eight-sample block, in the first and the last block.
    for (const std::size_t at : {0U, 1U, 2U, 3U, 4U, 5U, 6U, 7U, 312U, 315U, 319U}) {
        alignas(4) std::array<std::uint16_t, 320> a{};
        alignas(4) std::array<Mag16, 320> y{};
        a.fill(6000);
        EXPECT_EQ((k4::amplitude_ema<3, 320>(a.data(), y.data(), false, 12000)), none);
        EXPECT_EQ((k4::amplitude_ema<3, 320>(a.data(), y.data(), true, 12000)), none);
        a[at] = 6001;  // x = 12002: y + round((12002 - 12000) / 3) = 12001 > 12000
        EXPECT_EQ((k4::amplitude_ema<3, 320>(a.data(), y.data(), true, 12000)), at);
        EXPECT_EQ(y[at], 12001);
    }
}

TEST(AmplitudeKernel, FullScaleSaturates) {
    alignas(4) std::array<std::uint16_t, 320> a{};
    alignas(4) std::array<Mag16, 320> y{};
    a.fill(65535);
    EXPECT_EQ((k4::amplitude_ema<3, 320>(a.data(), y.data(), false, 65534)), 0U);
    for (const Mag16 v : y) { ASSERT_EQ(v, 65535); }
    EXPECT_EQ((k4::amplitude_ema<3, 320>(a.data(), y.data(), true, 65535)), none)
        << "nothing is above full scale";
    a.fill(0);
    (void)k4::amplitude_ema<3, 320>(a.data(), y.data(), true, 65535);
    EXPECT_EQ(y[0], 65535 - 21845) << "65535 + round(-65535 / 3)";
}

TEST(AmplitudeKernel, DispatchRunsAKernelOnTheHost) {
    // x86-64 runs the SSE2 kernel (the pipelines' process() uses it; AmplitudeStress below compares
    // it with the portable loop); other hosts the portable loop.
    alignas(4) std::array<std::uint16_t, 320> a{};
    alignas(4) std::array<Mag16, 320> y{};
    a[100] = 7000;
    const std::size_t r =
        batdeck::kernels::reference_amplitudes<3, 320>(a.data(), y.data(), false, 12000);
#if defined(BATDECK_ARCH_SSE2)
    EXPECT_EQ(r, 100U);
#else
    EXPECT_EQ(r, batdeck::kernels::not_run);
#endif
}

#if defined(BATDECK_ARCH_SSE2)
template <std::size_t Ks, std::size_t Count>
void check_sse2(std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::array<std::uint16_t, Count> in{};
    std::array<Mag16, Count> state{};
    std::array<Mag16, Count> expect{};
    std::uniform_int_distribution<int> thr(1, 40000);
    for (int frame = 0; frame < 200; ++frame) {
        const bool seeded = frame % 9 != 0;
        const auto threshold = static_cast<Mag16>(frame % 7 == 0 ? 12000 : thr(rng));
        fill(rng, in.data(), Count, threshold);
        const std::size_t want =
            reference_chain(in.data(), Count, expect.data(), seeded, threshold, Ks);
        const std::size_t got = batdeck::kernel_sse2::amplitude_ema<Ks, Count>(
            in.data(), state.data(), seeded, threshold);
        ASSERT_EQ(got, want) << "K_s " << Ks << ", " << Count << " samples, frame " << frame;
        ASSERT_EQ(state, expect) << "K_s " << Ks << ", " << Count << " samples, frame " << frame;
    }
}

TEST(AmplitudeKernelSse2, MatchesFirstPrinciplesForEveryKs) {
    check_sse2<1, 320>(1);
    check_sse2<2, 7>(2);
    check_sse2<3, 320>(3);
    check_sse2<3, 13>(4);
    check_sse2<4, 321>(5);
    check_sse2<5, 320>(6);
    check_sse2<7, 9>(7);
    check_sse2<8, 320>(8);
    check_sse2<255, 320>(9);
}
#endif

template <std::size_t Ks>
void check_pipeline(std::uint64_t seed) {
    batdeck::golden::AmplitudeStress<Ks> stress(seed);
    const batdeck::golden::AmplitudeStressResult r = stress.run(1500);
    EXPECT_EQ(r.mismatches, 0U) << "K_s " << Ks << ": first at frame " << r.first_mismatch;
    EXPECT_GT(r.targets, 300U) << "K_s " << Ks;
    EXPECT_GT(r.exact, 50U) << "K_s " << Ks;
    EXPECT_GT(r.clipped, 100U) << "K_s " << Ks;
    EXPECT_GT(r.late, 5U) << "K_s " << Ks;
    EXPECT_GT(r.unaligned, 100U) << "K_s " << Ks;
}

TEST(AmplitudeKernel, PipelineProcessEqualsPortableOnGeneratedFrames) {
    check_pipeline<1>(1);
    check_pipeline<2>(2);
    check_pipeline<3>(3);
    check_pipeline<4>(4);
    check_pipeline<5>(5);
    check_pipeline<7>(7);
    check_pipeline<8>(8);
    check_pipeline<16>(16);
}

}  // namespace

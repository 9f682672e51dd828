// SPDX-License-Identifier: Apache-2.0
// The Cortex-M4 profile and kernel on the host: the portable forms of the DSP helpers equal
// batdeck's reference formulas, and packed (built from them) computes exactly what the
// portable loop of EchoPipeline computes. On the emulated M4 the golden image checks the
// instruction forms against the same committed outputs.

// This TU checks the firmware assertion policy (handler hook), whatever the host default is.
#define BATDECK_ASSERT_POLICY BATDECK_ASSERT_POLICY_HANDLER
#include <batdeck/profile/assert.hpp>
#include <gtest/gtest.h>

#include <array>
#include <batdeck/batdeck.hpp>
#include <batdeck/dsp/kernels/packed_adaptive.hpp>
#include <batdeck/dsp/kernels/packed_bands.hpp>
#include <batdeck/profile/cortex_m4.hpp>
#include <batdeck/profile/profile.hpp>
#include <cstdint>
#include <limits>
#include <random>
#include <span>
#include <type_traits>
#include <vector>

#include "golden/golden_vectors.hpp"

namespace {

using batdeck::IqSample;
using batdeck::Mag16;
namespace m4 = batdeck::m4;
namespace k4 = batdeck::packed;

std::uint32_t word(IqSample s) {
    return static_cast<std::uint16_t>(s.q) | (std::uint32_t{static_cast<std::uint16_t>(s.i)} << 16);
}

TEST(CortexM4Profile, HostProfileIsActive) {
    EXPECT_TRUE((std::is_same_v<batdeck::active_profile, batdeck::profile_host>));
    EXPECT_FALSE(m4::uses_dsp_instructions);
}

TEST(CortexM4Profile, SmuadIsTheSquaredMagnitude) {
    constexpr std::int16_t lo = std::numeric_limits<std::int16_t>::min();
    constexpr std::int16_t hi = std::numeric_limits<std::int16_t>::max();
    const std::int16_t corners[] = {lo, static_cast<std::int16_t>(lo + 1), -1, 0, 1, hi};
    for (const std::int16_t q : corners) {
        for (const std::int16_t i : corners) {
            const IqSample s{q, i};
            EXPECT_EQ(m4::iq_square_sum(word(s)), batdeck::squared_magnitude(s)) << q << " " << i;
        }
    }
    EXPECT_EQ(m4::iq_square_sum(word(IqSample{lo, lo})), 0x80000000U);
    std::mt19937 rng(5);
    std::uniform_int_distribution<int> v(lo, hi);
    for (int n = 0; n < 100000; ++n) {
        const IqSample s{static_cast<std::int16_t>(v(rng)), static_cast<std::int16_t>(v(rng))};
        ASSERT_EQ(m4::iq_square_sum(word(s)), batdeck::squared_magnitude(s));
    }
}

TEST(CortexM4Profile, SmmulrRoundsLikeRoundDivOnEveryEmaDifference) {
    for (std::int32_t d = -65535; d <= 65535; ++d) {
        ASSERT_EQ(batdeck::packed::kdetail::round_div<3>(d), batdeck::round_div<3>(d)) << d;
        ASSERT_EQ(batdeck::packed::kdetail::round_div<5>(d), batdeck::round_div<5>(d)) << d;
        ASSERT_EQ(batdeck::packed::kdetail::round_div<4>(d), batdeck::round_div<4>(d)) << d;
        ASSERT_EQ(m4::smmlar(d, k4::kdetail::multiplier<3>, 1000), 1000 + batdeck::round_div<3>(d));
    }
    // (-2^31)^2 = 2^62: the rounded high word is 2^30
    EXPECT_EQ(m4::smmulr(std::numeric_limits<std::int32_t>::min(),
                         std::numeric_limits<std::int32_t>::min()),
              std::int32_t{1} << 30);
}

TEST(CortexM4Profile, SaturationAndHalfwordHelpers) {
    EXPECT_EQ(m4::usat<16>(-5), 0U);
    EXPECT_EQ(m4::usat<16>(70000), 65535U);
    EXPECT_EQ(m4::usat<16>(1234), 1234U);
    EXPECT_EQ(m4::uqsub16(0x00050003U, 0x00040004U), 0x00010000U);
    EXPECT_EQ(m4::uqsub16(0x00030005U, 0x00040004U), 0x00000001U);
    EXPECT_EQ(m4::uqsub16(0xFFFFFFFFU, 0xFFFFFFFFU), 0U);
    EXPECT_EQ(m4::uqsub16(0x2EE02EE0U, 0x2EE02EE0U), 0U);  // equal to the threshold: not above
}

TEST(CortexM4Profile, Mag16FromSumIsToMag16OfSqrtf) {
    for (const std::uint32_t s :
         {0U, 1U, 2U, 3U, 4U, 1073676289U, 1073741824U, 2147483648U, 0xFFFFFFFFU}) {
        std::uint32_t a = 0;
        std::uint32_t b = 0;
        m4::mag16_pair(s, s / 2U, a, b);
        EXPECT_EQ(a, batdeck::to_mag16(batdeck::arch::sqrt_f32(static_cast<float>(s))));
        EXPECT_EQ(b, batdeck::to_mag16(batdeck::arch::sqrt_f32(static_cast<float>(s / 2U))));
        EXPECT_EQ(m4::mag16_from_sum(s), a);
    }
}

template <std::size_t Ks>
void check_ema_pair_exhaustive_corners() {
    batdeck::SlowTimeEma<Mag16, 2, Ks> ema;
    const std::uint32_t values[] = {0, 1, 2, 3, 12000, 12001, 32767, 32768, 65533, 65534, 65535};
    for (const std::uint32_t y0 : values) {
        for (const std::uint32_t y1 : values) {
            for (const std::uint32_t x0 : values) {
                for (const std::uint32_t x1 : values) {
                    ema.reset();
                    (void)ema.seed(0, static_cast<Mag16>(y0));
                    (void)ema.seed(1, static_cast<Mag16>(y1));
                    const std::uint32_t yy = y0 | (y1 << 16U);
                    const std::uint32_t got = k4::kdetail::ema_pair<Ks>(yy, x0, x1);
                    const Mag16 e0 = ema.update(0, static_cast<Mag16>(x0));
                    const Mag16 e1 = ema.update(1, static_cast<Mag16>(x1));
                    ASSERT_EQ(got, e0 | (std::uint32_t{e1} << 16U))
                        << "Ks " << Ks << " y " << y0 << "," << y1 << " x " << x0 << "," << x1;
                }
            }
        }
    }
}

TEST(CortexM4Kernel, PackedEmaEqualsSlowTimeEma) {
    check_ema_pair_exhaustive_corners<1>();
    check_ema_pair_exhaustive_corners<2>();
    check_ema_pair_exhaustive_corners<3>();
    check_ema_pair_exhaustive_corners<4>();
    check_ema_pair_exhaustive_corners<7>();
}

// The kernel against a pipeline's portable loop over a sequence of frames.
template <std::size_t N, std::size_t Ks>
void check_kernel_on(std::span<const std::array<IqSample, N>> frames) {
    using Pipeline = batdeck::EchoPipeline<N, Ks>;
    Pipeline reference;
    alignas(4) std::array<Mag16, Pipeline::tracked + 2> state{};
    bool seeded = false;
    for (std::size_t f = 0; f < frames.size(); ++f) {
        const batdeck::Detection d = reference.process_portable(frames[f]);
        ASSERT_TRUE(d.valid());
        const std::size_t first = k4::sqrtf_ema<Ks, Pipeline::tracked>(
            frames[f].data() + 20, state.data(), seeded, batdeck::threshold_as<Mag16>(6000.0F));
        seeded = true;
        const std::size_t expect = d.target ? std::size_t{d.index} - 20 : batdeck::no_crossing;
        ASSERT_EQ(first, expect) << "N " << N << " Ks " << Ks << " frame " << f;
        const auto v = reference.tracked_values();
        for (std::size_t k = 0; k < v.size(); ++k) {
            ASSERT_EQ(state[k], v[k])
                << "N " << N << " Ks " << Ks << " frame " << f << " sample " << k;
        }
    }
}

template <std::size_t N>
std::vector<std::array<IqSample, N>> random_frames(std::uint32_t seed, int count) {
    std::mt19937 rng(seed);
    std::vector<std::array<IqSample, N>> out(static_cast<std::size_t>(count));
    std::uniform_int_distribution<int> full(-32768, 32767);
    std::uniform_int_distribution<int> small(-4000, 4000);
    std::uniform_int_distribution<int> pick(0, 9);
    for (auto& f : out) {
        for (auto& s : f) {
            const bool big = pick(rng) == 0;
            s = IqSample{static_cast<std::int16_t>(big ? full(rng) : small(rng)),
                         static_cast<std::int16_t>(big ? full(rng) : small(rng))};
        }
        f[0] = IqSample{1, 1};  // never all zero
    }
    return out;
}

TEST(CortexM4Kernel, EqualsThePortableLoopOnRandomFrames) {
    const auto f340 = random_frames<340>(11, 40);
    check_kernel_on<340, 3>(f340);
    check_kernel_on<340, 1>(f340);
    check_kernel_on<340, 2>(f340);
    check_kernel_on<340, 5>(f340);
    const auto f341 = random_frames<341>(12, 20);  // odd tail
    check_kernel_on<341, 3>(f341);
    const auto f342 = random_frames<342>(13, 20);  // a pair after the groups of four
    check_kernel_on<342, 3>(f342);
}

TEST(CortexM4Kernel, EqualsThePortableLoopOnTheGoldenFrames) {
    std::vector<std::array<IqSample, 340>> frames;
    for (std::uint32_t k = 0; k < batdeck::golden::frame_count; ++k) {
        if (batdeck::golden::expected[k].detection.status != 0) { continue; }  // rejected frames
        std::array<IqSample, 340> f{};
        for (std::size_t j = 0; j < 340; ++j) {
            f[j] =
                IqSample{batdeck::golden::frames[k][2 * j], batdeck::golden::frames[k][2 * j + 1]};
        }
        frames.push_back(f);
    }
    check_kernel_on<340, 3>(frames);
}

// The adaptive chain's band maxima without thresholds (LDM on the M4, this form elsewhere):
// band 2k in the low half of word k, 2k + 1 in the high half, a last band of four values alone.
TEST(CortexM4Kernel, BandMaximaOnlyEqualsThePerBandMaximum) {
    std::mt19937 rng(11);
    std::uniform_int_distribution<int> value(0, 65535);
    for (int round = 0; round < 200; ++round) {
        alignas(4) std::array<Mag16, 340> y{};
        for (Mag16& v : y) {
            v = static_cast<Mag16>(round % 2 == 0 ? value(rng) : value(rng) / 64);
        }
        std::array<std::uint32_t, 22> maxima{};
        k4::band_maxima_only(y.data(), maxima.data(), 21, true);
        for (std::size_t b = 0; b < 43; ++b) {
            Mag16 hi = 0;
            for (std::size_t i = 8 * b; i < 8 * b + 8 && i < y.size(); ++i) {
                hi = y[i] > hi ? y[i] : hi;
            }
            ASSERT_EQ((maxima[b / 2] >> (16U * (b % 2))) & 0xFFFFU, hi) << "band " << b;
        }
        ASSERT_EQ(maxima[21] >> 16U, 0U);  // no band 43
    }
}

TEST(CortexM4Kernel, AlignmentCheck) {
    alignas(4) std::array<IqSample, 4> f{};
    alignas(4) std::array<Mag16, 4> s{};
    EXPECT_TRUE(k4::aligned(f.data(), s.data()));
    EXPECT_FALSE(k4::aligned(f.data(), s.data() + 1));
    const auto* odd =
        reinterpret_cast<const IqSample*>(reinterpret_cast<const std::uint16_t*>(f.data()) + 1);
    EXPECT_FALSE(k4::aligned(odd, s.data()));
}

// The kernels' fast paths need word-aligned state: a layout change that leaves it on a halfword
// boundary would keep every result (the fallback computes the same bits) and silently double the
// cost on the drone, as it once did when the empty K_f = 1 box moved the EMA state by two bytes.
TEST(CortexM4Kernel, PipelineStateIsWordAligned) {
    alignas(4) std::array<IqSample, 4> f{};
    const batdeck::reference_pipeline reference;
    EXPECT_TRUE(k4::aligned(f.data(), reference.tracked_values().data()));
    const batdeck::adaptive_pipeline adaptive;
    EXPECT_TRUE(k4::aligned(f.data(), adaptive.filtered_values().data()));
    EXPECT_TRUE(k4::aligned(adaptive.ringdown_template().values().data(),
                            adaptive.filtered_values().data()));
}

int calls = 0;
unsigned last_line = 0;
void count_failure(const char* expression, const char* file, unsigned line) noexcept {
    ++calls;
    last_line = line;
    EXPECT_STREQ(expression, "1 + 1 == 3");
    EXPECT_NE(file, nullptr);
}

TEST(AssertPolicy, HandlerHookIsCalledAndMayReturn) {
    const batdeck::assert_handler previous = batdeck::set_assert_handler(count_failure);
    BATDECK_ASSERT(1 + 1 == 2);
    EXPECT_EQ(calls, 0);
    const unsigned line = __LINE__ + 1;
    BATDECK_ASSERT(1 + 1 == 3);
    EXPECT_EQ(calls, 1);
    EXPECT_EQ(last_line, line);
    EXPECT_EQ(batdeck::current_assert_handler(), &count_failure);
    (void)batdeck::set_assert_handler(previous);
}

}  // namespace

// SPDX-License-Identifier: Apache-2.0
// The adaptive pipeline's Cortex-M4 kernels on the host (the portable forms of the DSP helpers):
// each helper against its definition, each kernel against the portable code of its stage, and
// the whole pipeline's process() against process_portable() on generated measurements. On the
// emulated M4 the golden image runs the same stress sequence against the hand-written assembly.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <batdeck/batdeck.hpp>
#include <batdeck/dsp/kernels/adaptive.hpp>
#include <batdeck/dsp/kernels/packed_adaptive.hpp>
#include <batdeck/dsp/kernels/packed_bands.hpp>
#include <batdeck/profile/cortex_m4.hpp>
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "golden/adaptive_stress.hpp"

namespace {

using batdeck::IqSample;
using batdeck::Mag16;
namespace m4 = batdeck::m4;
namespace k4 = batdeck::packed;

std::int32_t lo(std::uint32_t w) { return static_cast<std::int16_t>(w & 0xFFFFU); }
std::int32_t hi(std::uint32_t w) { return static_cast<std::int16_t>(w >> 16U); }
std::uint32_t ulo(std::uint32_t w) { return w & 0xFFFFU; }
std::uint32_t uhi(std::uint32_t w) { return w >> 16U; }
std::uint32_t pack(std::int32_t l, std::int32_t h) {
    return (static_cast<std::uint32_t>(l) & 0xFFFFU) | (static_cast<std::uint32_t>(h) << 16U);
}
std::int32_t floor_half(std::int32_t v) { return v >= 0 ? v / 2 : -((-v + 1) / 2); }

std::vector<std::uint32_t> test_words() {
    std::vector<std::uint32_t> w = {0x00000000U, 0xFFFFFFFFU, 0x80008000U, 0x7FFF7FFFU,
                                    0x00010001U, 0x8000FFFFU, 0x7FFF8000U, 0x0000FFFFU,
                                    0xFFFF0000U, 0x12345678U};
    std::mt19937 rng(7);
    for (int n = 0; n < 3000; ++n) { w.push_back(static_cast<std::uint32_t>(rng())); }
    return w;
}

TEST(AdaptiveKernelHelpers, PackedHalfwordOperations) {
    const auto words = test_words();
    for (std::size_t k = 0; k + 1 < words.size(); ++k) {
        const std::uint32_t a = words[k];
        const std::uint32_t b = words[k + 1];
        ASSERT_EQ(m4::umax16(a, b), pack(static_cast<std::int32_t>(std::max(ulo(a), ulo(b))),
                                         static_cast<std::int32_t>(std::max(uhi(a), uhi(b)))));
        ASSERT_EQ(m4::qsub16(a, b), pack(std::clamp(lo(a) - lo(b), -32768, 32767),
                                         std::clamp(hi(a) - hi(b), -32768, 32767)));
        ASSERT_EQ(m4::shsub16(a, b), pack(floor_half(lo(a) - lo(b)), floor_half(hi(a) - hi(b))));
        ASSERT_EQ(m4::shadd16(a, b), pack(floor_half(lo(a) + lo(b)), floor_half(hi(a) + hi(b))));
        ASSERT_EQ(m4::sadd16(a, b), pack(lo(a) + lo(b), hi(a) + hi(b)));
        ASSERT_EQ(m4::uhsub16(a, b), pack(floor_half(static_cast<std::int32_t>(ulo(a)) -
                                                     static_cast<std::int32_t>(ulo(b))),
                                          floor_half(static_cast<std::int32_t>(uhi(a)) -
                                                     static_cast<std::int32_t>(uhi(b)))));
        ASSERT_EQ(m4::uqadd16(a, b),
                  std::min(ulo(a) + ulo(b), 0xFFFFU) | (std::min(uhi(a) + uhi(b), 0xFFFFU) << 16U));
        std::uint32_t bytes = 0;
        for (unsigned s = 0; s < 32; s += 8) {
            bytes |= std::min(((a >> s) & 0xFFU) + ((b >> s) & 0xFFU), 0xFFU) << s;
        }
        ASSERT_EQ(m4::uqadd8(a, b), bytes);
        const std::uint32_t x = words[(k + 2) % words.size()];
        const std::uint32_t y = words[(k + 3) % words.size()];
        ASSERT_EQ(m4::select_ge16(a, b, x, y), (ulo(a) >= ulo(b) ? ulo(x) : ulo(y)) |
                                                   ((uhi(a) >= uhi(b) ? uhi(x) : uhi(y)) << 16U));
    }
}

TEST(AdaptiveKernelHelpers, ResidualMagnitudeIsTheTemplatesResidual) {
    batdeck::RingdownTemplate<1> t;
    std::mt19937 rng(3);
    std::uniform_int_distribution<int> v(-32768, 32767);
    const std::int16_t corners[] = {-32768, -32767, -4097, -4096, -1, 0, 1, 4096, 4097, 32767};
    std::vector<std::pair<IqSample, IqSample>> cases;
    for (const std::int16_t a : corners) {
        for (const std::int16_t b : corners) {
            for (const std::int16_t c : corners) {
                cases.push_back({IqSample{a, b}, IqSample{c, static_cast<std::int16_t>(-a)}});
            }
        }
    }
    for (int n = 0; n < 20000; ++n) {
        const auto r = [&] { return static_cast<std::int16_t>(v(rng)); };
        cases.push_back({IqSample{r(), r()}, IqSample{r(), r()}});
    }
    for (const auto& [x, tmpl] : cases) {
        const std::array<IqSample, 1> f{tmpl};
        t.reset();
        t.learn(f);  // the first frame seeds the template: t = tmpl
        const Mag16 want = batdeck::to_mag16(t.residual(0, x));
        // QSUB16, then the |iq| magnitude (the kernels' form)
        const auto word = [](IqSample s) {
            return static_cast<std::uint32_t>(static_cast<std::uint16_t>(s.q)) |
                   (static_cast<std::uint32_t>(static_cast<std::uint16_t>(s.i)) << 16U);
        };
        const std::uint32_t d = m4::qsub16(word(x), word(tmpl));
        ASSERT_EQ(m4::mag16_from_sum(m4::iq_square_sum(d)), want)
            << x.q << "," << x.i << " - " << tmpl.q << "," << tmpl.i;
        // the difference saturates per component; far from full scale it is exact
        const std::int32_t dq = std::int32_t{x.q} - tmpl.q;
        const std::int32_t di = std::int32_t{x.i} - tmpl.i;
        const IqSample diff = t.difference(0, x);
        ASSERT_EQ(diff.q, std::clamp(dq, -32768, 32767));
        ASSERT_EQ(diff.i, std::clamp(di, -32768, 32767));
    }
}

TEST(AdaptiveKernelHelpers, PeakStepIsTheAsymmetricEmaOnEveryDifference) {
    for (const std::uint32_t p :
         {0U, 1U, 2U, 15U, 16U, 17U, 12345U, 32767U, 32768U, 65534U, 65535U}) {
        for (std::uint32_t h = 0; h <= 0xFFFFU; ++h) {
            const auto d = static_cast<std::int32_t>(h) - static_cast<std::int32_t>(p);
            const std::int32_t want =
                static_cast<std::int32_t>(p) + (d > 0 ? (d + 2) >> 2 : (d + 16) >> 5);
            const std::uint32_t got =
                k4::kdetail::peak_step(h | ((0xFFFFU - h) << 16U), p | (p << 16U));
            const auto d2 = static_cast<std::int32_t>(0xFFFFU - h) - static_cast<std::int32_t>(p);
            const std::int32_t want2 =
                static_cast<std::int32_t>(p) + (d2 > 0 ? (d2 + 2) >> 2 : (d2 + 16) >> 5);
            ASSERT_EQ(got, pack(want, want2)) << "p " << p << " hi " << h;
        }
    }
}

template <std::uint32_t Kt>
void check_template_ema() {
    std::mt19937 rng(static_cast<unsigned>(Kt));
    std::uniform_int_distribution<int> v(-32768, 32767);
    constexpr std::size_t n = 64;
    for (int round = 0; round < 200; ++round) {
        alignas(4) std::array<IqSample, n> x{};
        alignas(4) std::array<IqSample, n> t{};
        for (std::size_t k = 0; k < n; ++k) {
            const bool corner = round % 4 == 0;
            const auto r = [&] {
                return static_cast<std::int16_t>(corner ? (v(rng) % 2 == 0 ? -32768 : 32767)
                                                        : v(rng));
            };
            x[k] = IqSample{r(), r()};
            t[k] = IqSample{r(), r()};
        }
        auto want = t;
        for (std::size_t k = 0; k < n; ++k) {
            want[k].q = static_cast<std::int16_t>(
                want[k].q + batdeck::round_div<Kt>(std::int32_t{x[k].q} - want[k].q));
            want[k].i = static_cast<std::int16_t>(
                want[k].i + batdeck::round_div<Kt>(std::int32_t{x[k].i} - want[k].i));
        }
        const std::size_t count = n - static_cast<std::size_t>(round % 4);  // tails of 1 .. 3 too
        auto dispatched = t;  // this machine's kernel (SSE2 on x86-64) through the dispatch point
        k4::template_ema<Kt>(x.data(), t.data(), count);
        batdeck::kernels::template_ema<Kt>(x.data(), dispatched.data(), count);
        for (std::size_t k = 0; k < count; ++k) {
            ASSERT_EQ(t[k], want[k]) << "K_t " << Kt << " sample " << k;
            ASSERT_EQ(dispatched[k], want[k]) << "K_t " << Kt << " sample " << k << " (dispatched)";
        }
    }
}

TEST(AdaptiveKernels, TemplateEmaIsRoundDivOnBothComponents) {
    check_template_ema<4>();
    check_template_ema<8>();
    check_template_ema<16>();
    check_template_ema<64>();
}

// The noise level's sums over packed band maxima, packed and dispatched (PSUBUSW on x86-64),
// against their definition on every count from 0 (tails of 1 .. 3 words too).
TEST(AdaptiveKernels, NoiseLevelSumsEqualTheirDefinition) {
    const std::vector<std::uint32_t> w = test_words();
    std::mt19937 rng(11);
    for (std::size_t n = 0; n <= 40; ++n) {
        for (int round = 0; round < 40; ++round) {
            const std::size_t at = static_cast<std::size_t>(rng() % (w.size() - n));
            const std::uint32_t* p = w.data() + at;
            const std::uint32_t clip = round == 0 ? 0xFFFFU : (round == 1 ? 0U : rng() & 0xFFFFU);
            const std::uint32_t m = round == 2 ? 0xFFFFU : rng() & 0xFFFFU;
            std::uint32_t sum = 0;
            std::uint32_t clipped = 0;
            std::uint32_t distance = 0;
            for (std::size_t k = 0; k < n; ++k) {
                for (const std::uint32_t v : {ulo(p[k]), uhi(p[k])}) {
                    sum += v;
                    const std::uint32_t c = v < clip ? v : clip;
                    clipped += c;
                    distance += c > m ? c - m : m - c;
                }
            }
            ASSERT_EQ(k4::halves_sum(p, n), sum) << n;
            ASSERT_EQ(batdeck::kernels::halves_sum(p, n), sum) << n;
            for (const bool dispatched : {false, true}) {
                std::uint32_t c = 7;  // both add to what is there
                std::uint32_t d = 9;
                if (dispatched) {
                    batdeck::kernels::clipped_distance(p, n, clip * 0x00010001U, m * 0x00010001U, c,
                                                       d);
                } else {
                    k4::clipped_distance(p, n, clip * 0x00010001U, m * 0x00010001U, c, d);
                }
                ASSERT_EQ(c, clipped + 7) << n << (dispatched ? " dispatched" : "");
                ASSERT_EQ(d, distance + 9) << n << (dispatched ? " dispatched" : "");
            }
        }
    }
}

TEST(AdaptiveKernels, Sum16AndSum8AtBothAlignments) {
    alignas(4) std::array<Mag16, 40> y{};
    std::mt19937 rng(5);
    for (int round = 0; round < 100; ++round) {
        for (auto& v : y) { v = static_cast<Mag16>(round == 0 ? 0xFFFFU : rng()); }
        for (std::size_t at = 0; at + 16 <= y.size(); ++at) {
            std::uint32_t want = 0;
            for (std::size_t k = at; k < at + 16; ++k) { want += y[k]; }
            ASSERT_EQ(k4::sum16(y.data() + at), want) << at;
        }
        for (std::size_t at = 0; at + 8 <= y.size(); ++at) {
            std::uint32_t want = 0;
            for (std::size_t k = at; k < at + 8; ++k) { want += y[k]; }
            ASSERT_EQ(k4::sum8(y.data() + at), want) << at;
        }
    }
}

// The confirmation's packed band test against the per-sample one it stands for: true exactly
// when some y[i] of the band and y[i + 4] both lie above t.
TEST(AdaptiveKernels, BandHasCandidatesIsTheSampleTest) {
    alignas(4) std::array<Mag16, 12> y{};
    std::mt19937 rng(9);
    for (int round = 0; round < 20000; ++round) {
        const auto t = static_cast<std::uint32_t>(round % 7 == 0 ? 0xFFFFU : rng() % 40000U);
        for (auto& v : y) { v = static_cast<Mag16>(rng() % 48000U); }
        bool want = false;
        for (std::size_t i = 0; i < 8; ++i) { want = want || (y[i] > t && y[i + 4] > t); }
        ASSERT_EQ(k4::band_has_candidates(y.data(), t), want) << round;
        ASSERT_EQ(batdeck::kernels::band_has_candidates(y.data(), t), want) << round;  // dispatched
    }
}

// The packed band update (prefilter maxima, then band_pairs) against the one-band-at-a-time
// update of a second tracker, over frames with every clear range, resets of the window's bands
// and rule changes.
TEST(AdaptiveKernels, PackedBandUpdateEqualsTheBandByBandOne) {
    using Tracker = batdeck::BandPeakTracker<340, 8>;
    static_assert(Tracker::packed);
    Tracker packed;
    Tracker portable;
    std::mt19937 rng(11);
    alignas(4) std::array<Mag16, 340> y{};
    for (int frame = 0; frame < 600; ++frame) {
        if (frame % 97 == 5) {
            batdeck::PeakThresholdRule rule{
                static_cast<std::uint32_t>(256 + rng() % 4000), static_cast<Mag16>(rng() % 20000),
                static_cast<Mag16>(rng()), static_cast<std::uint8_t>(1 + rng() % 40)};
            packed.set_rule(rule);
            portable.set_rule(rule);
        }
        if (frame % 151 == 7) {
            packed.reset_bands_before(64);
            portable.reset_bands_before(64);
        }
        if (frame % 233 == 9) {
            packed.reset();
            portable.reset();
        }
        const std::uint32_t scale = frame % 5 == 0 ? 0xFFFFU : 0x3FFFU;
        for (auto& v : y) { v = static_cast<Mag16>(rng() & scale); }
        std::uint32_t maxima[Tracker::pair_words];
        const std::uint32_t flags = packed.prefilter(y, maxima);
        for (std::size_t b = 0; b < Tracker::bands; ++b) {
            Mag16 m = 0;
            for (std::size_t i = 8 * b; i < 8 * b + 8 && i < 340; ++i) { m = std::max(m, y[i]); }
            ASSERT_EQ(static_cast<Mag16>(maxima[b / 2] >> (16U * (b % 2))), m) << "band " << b;
            const bool above = m > packed.threshold(b);
            if (above) { ASSERT_NE(flags & (1U << (b / 2)), 0U) << "band " << b; }
        }
        for (std::size_t k = 0; k < Tracker::pair_words; ++k) {
            const bool any = static_cast<Mag16>(maxima[k]) > packed.threshold(2 * k) ||
                             (2 * k + 1 < Tracker::bands &&
                              static_cast<Mag16>(maxima[k] >> 16U) > packed.threshold(2 * k + 1));
            ASSERT_EQ((flags >> k) & 1U, any ? 1U : 0U) << "pair " << k;
        }
        const std::size_t clear = frame % 3 == 0 ? 340 : rng() % 345;
        packed.update(y, clear, maxima);
        portable.update(y, clear);
        for (std::size_t b = 0; b < Tracker::bands; ++b) {
            ASSERT_EQ(packed.peak(b), portable.peak(b)) << "frame " << frame << " band " << b;
            ASSERT_EQ(packed.frames(b), portable.frames(b)) << "frame " << frame << " band " << b;
            ASSERT_EQ(packed.threshold(b), portable.threshold(b))
                << "frame " << frame << " band " << b;
        }
    }
}

TEST(AdaptiveKernels, MagnitudeAndEmaLoopsEqualThePortableStages) {
    std::mt19937 rng(13);
    std::uniform_int_distribution<int> v(-32768, 32767);
    alignas(4) std::array<IqSample, 340> f{};
    alignas(4) std::array<IqSample, 64> t{};
    alignas(4) std::array<std::uint16_t, 340> amp{};
    alignas(4) std::array<Mag16, 340> y{};
    batdeck::SlowTimeEma<Mag16, 340, 3> ema;
    batdeck::RingdownTemplate<64> tmpl;
    for (int frame = 0; frame < 60; ++frame) {
        for (auto& s : f) {
            s = IqSample{static_cast<std::int16_t>(v(rng)), static_cast<std::int16_t>(v(rng))};
        }
        for (auto& s : t) {
            s = IqSample{static_cast<std::int16_t>(v(rng)), static_cast<std::int16_t>(v(rng))};
        }
        for (auto& a : amp) { a = static_cast<std::uint16_t>(rng()); }
        tmpl.reset();
        tmpl.learn(t);
        const int kind = frame % 3;
        const bool seed = frame % 7 == 0;
        for (std::size_t i = 0; i < 340; ++i) {
            Mag16 x = 0;
            if (kind == 0) {
                x = batdeck::to_mag16(batdeck::SqrtfMagnitude{}(f[i]));
            } else if (kind == 1) {
                x = i < 64 ? batdeck::to_mag16(tmpl.residual(i, f[i]))
                           : batdeck::to_mag16(batdeck::SqrtfMagnitude{}(f[i]));
            } else {
                x = batdeck::to_mag16(std::uint32_t{amp[i]});
            }
            const bool seeded_here = seed && (kind != 1 || i < 64);  // kind 1: the window only
            (void)(seeded_here ? ema.seed(i, x) : ema.update(i, x));
        }
        if (kind == 0) {
            seed ? k4::sqrtf_ema_groups<3, 85, true>(f.data(), y.data())
                 : k4::sqrtf_ema_groups<3, 85>(f.data(), y.data());
        } else if (kind == 1) {
            seed ? k4::residual_ema_groups<3, 16, true>(f.data(), tmpl.values().data(), y.data())
                 : k4::residual_ema_groups<3, 16>(f.data(), tmpl.values().data(), y.data());
            k4::sqrtf_ema_groups<3, 69>(f.data() + 64, y.data() + 64);
        } else {
            seed ? k4::amplitude_ema_groups<3, 85, true>(amp.data(), y.data())
                 : k4::amplitude_ema_groups<3, 85>(amp.data(), y.data());
        }
        for (std::size_t i = 0; i < 340; ++i) {
            ASSERT_EQ(y[i], ema.values()[i])
                << "frame " << frame << " kind " << kind << " sample " << i;
        }
    }
}

TEST(AdaptivePipelineKernels, ProcessEqualsProcessPortableOnGeneratedMeasurements) {
    for (const std::uint64_t seed : {1ULL, 2ULL, 3ULL}) {
        batdeck::golden::AdaptiveStress stress(seed);
        const batdeck::golden::StressResult r = stress.run(700);
        EXPECT_EQ(r.mismatches, 0U) << "seed " << seed << ": first at frame " << r.first_mismatch;
        EXPECT_GE(r.targets, 100U);
        EXPECT_GE(r.calibrated, 150U);
    }
}

}  // namespace

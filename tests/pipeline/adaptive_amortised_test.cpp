// SPDX-License-Identifier: Apache-2.0
// The adaptive pipeline's amortised slow-time learning (steady state): the ringdown template
// learns one half of its window per learning frame (K_t / 2), the band tracker one half of its
// bands per frame (rise 1/2, fall 1/16): the packed kernels against the portable loops, the
// halves alternating, time constants per second close to the every-frame forms', and rejected
// frames leaving the state (halves included) alone.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <batdeck/batdeck.hpp>
#include <batdeck/dsp/kernels/packed_adaptive.hpp>
#include <batdeck/dsp/kernels/packed_bands.hpp>
#include <cstdint>
#include <cstring>
#include <random>
#include <span>

namespace {

using batdeck::IqSample;
using batdeck::Mag16;
namespace k4 = batdeck::packed;

std::uint32_t pack(std::int32_t l, std::int32_t h) {
    return (static_cast<std::uint32_t>(l) & 0xFFFFU) | (static_cast<std::uint32_t>(h) << 16U);
}

TEST(AdaptiveAmortised, AlternatePeakStepIsRoundDivTwoAndSixteenOnEveryDifference) {
    for (const std::uint32_t p :
         {0U, 1U, 2U, 7U, 8U, 9U, 12345U, 32767U, 32768U, 32770U, 65534U, 65535U}) {
        for (std::uint32_t h = 0; h <= 0xFFFFU; ++h) {
            const auto want_of = [p](std::uint32_t hi) {
                const auto d = static_cast<std::int32_t>(hi) - static_cast<std::int32_t>(p);
                return static_cast<std::int32_t>(p) +
                       (d > 0 ? batdeck::round_div<2>(d) : batdeck::round_div<16>(d));
            };
            const std::uint32_t got =
                k4::kdetail::peak_step_alternate(h | ((0xFFFFU - h) << 16U), p | (p << 16U));
            ASSERT_EQ(got, pack(want_of(h), want_of(0xFFFFU - h))) << "p " << p << " hi " << h;
        }
    }
}

// Packed (prefilter maxima, band_pairs) against band by band, mixing both update forms.
TEST(AdaptiveAmortised, PackedAlternateUpdateEqualsTheBandByBandOne) {
    using Tracker = batdeck::BandPeakTracker<340, 8>;
    static_assert(Tracker::packed && Tracker::half_bands == 22);
    Tracker packed;
    Tracker portable;
    std::mt19937 rng(23);
    alignas(4) std::array<Mag16, 340> y{};
    for (int frame = 0; frame < 800; ++frame) {
        if (frame % 101 == 5) {
            const batdeck::PeakThresholdRule rule{
                static_cast<std::uint32_t>(256 + rng() % 4000), static_cast<Mag16>(rng() % 20000),
                static_cast<Mag16>(rng()), static_cast<std::uint8_t>(1 + rng() % 40)};
            packed.set_rule(rule);
            portable.set_rule(rule);
        }
        if (frame % 157 == 7) {
            packed.restart_bands_before(64);
            portable.restart_bands_before(64);
        }
        if (frame % 239 == 9) {
            packed.reset();
            portable.reset();
        }
        const std::uint32_t scale = frame % 5 == 0 ? 0xFFFFU : 0x3FFFU;
        for (auto& v : y) { v = static_cast<Mag16>(rng() & scale); }
        std::uint32_t maxima[Tracker::pair_words];
        (void)packed.prefilter(y, maxima);
        const std::size_t clear = frame % 3 == 0 ? 340 : rng() % 345;
        if (frame % 7 < 2) {
            packed.update(y, clear, maxima);
            portable.update(y, clear);
        } else {
            packed.update_alternate(y, clear, maxima);
            portable.update_alternate(y, clear, nullptr);
        }
        ASSERT_EQ(packed.phase(), portable.phase());
        for (std::size_t b = 0; b < Tracker::bands; ++b) {
            ASSERT_EQ(packed.peak(b), portable.peak(b)) << "frame " << frame << " band " << b;
            ASSERT_EQ(packed.frames(b), portable.frames(b)) << "frame " << frame << " band " << b;
            ASSERT_EQ(packed.threshold(b), portable.threshold(b))
                << "frame " << frame << " band " << b;
        }
    }
}

TEST(AdaptiveAmortised, AlternateUpdateTakesTheHalvesInTurn) {
    using Tracker = batdeck::BandPeakTracker<340, 8>;
    Tracker t;
    alignas(4) std::array<Mag16, 340> y{};
    y.fill(1000);
    t.update(y, 340);  // every band seeded at 1000
    y.fill(3000);
    std::uint32_t maxima[Tracker::pair_words];
    (void)t.prefilter(y, maxima);
    t.update_alternate(y, 340, maxima);
    for (std::size_t b = 0; b < Tracker::bands; ++b) {
        EXPECT_EQ(t.peak(b), b < Tracker::half_bands ? 2000 : 1000) << b;
    }
    t.update_alternate(y, 340, maxima);
    for (std::size_t b = 0; b < Tracker::bands; ++b) { EXPECT_EQ(t.peak(b), 2000) << b; }
    // A detection in band 10: the first half learns up to it, the second half not at all.
    t.update_alternate(y, 10 * 8 + 3, maxima);
    for (std::size_t b = 0; b < Tracker::bands; ++b) {
        EXPECT_EQ(t.peak(b), b < 10 ? 2500 : 2000) << b;
    }
    t.update_alternate(y, 30 * 8, maxima);  // second half: bands 22 .. 29
    for (std::size_t b = 0; b < Tracker::bands; ++b) {
        EXPECT_EQ(t.peak(b), b < 10 || (b >= 22 && b < 30) ? 2500 : 2000) << b;
    }
}

// The time constants per second: frames until a step of the band maximum is 90 % followed
// (rise) or half followed (fall), every frame at 1/4 and 1/32 against every second frame at 1/2
// and 1/16.
TEST(AdaptiveAmortised, BandTimeConstantsPerFrameStayTheSame) {
    using Tracker = batdeck::BandPeakTracker<340, 8>;
    const auto frames_to = [](bool alternate, Mag16 from, Mag16 to, Mag16 until) {
        Tracker t;
        alignas(4) std::array<Mag16, 340> y{};
        y.fill(from);
        t.update(y, 340);
        y.fill(to);
        for (int n = 1; n < 1000; ++n) {
            if (alternate) {
                t.update_alternate(y, 340, nullptr);
            } else {
                t.update(y, 340);
            }
            const Mag16 p = t.peak(0);
            if (to > from ? p >= until : p <= until) { return n; }
        }
        return 1000;
    };
    const int rise = frames_to(false, 1000, 11000, 10000);
    const int rise_alt = frames_to(true, 1000, 11000, 10000);
    const int fall = frames_to(false, 11000, 1000, 6000);
    const int fall_alt = frames_to(true, 11000, 1000, 6000);
    EXPECT_LE(std::abs(rise - rise_alt), 2) << rise << " " << rise_alt;
    EXPECT_LE(std::abs(fall - fall_alt), 3) << fall << " " << fall_alt;
}

TEST(AdaptiveAmortised, TemplateLearnsHalfTheWindowPerCallAlignedOrNot) {
    using Template = batdeck::RingdownTemplate<64>;
    Template aligned;
    Template unaligned;
    std::mt19937 rng(3);
    std::uniform_int_distribution<int> v(-32768, 32767);
    alignas(4) std::array<IqSample, 65> buffer{};
    for (int frame = 0; frame < 300; ++frame) {
        for (auto& s : buffer) {
            s = IqSample{static_cast<std::int16_t>(v(rng)), static_cast<std::int16_t>(v(rng))};
        }
        const std::span<const IqSample> a(buffer.data(), 64);
        // the same values at a 2-byte offset: the portable loop
        alignas(4) std::array<std::uint16_t, 2 * 65 + 1> raw{};
        std::memcpy(raw.data() + 1, buffer.data(), 64 * sizeof(IqSample));
        const auto* shifted = reinterpret_cast<const IqSample*>(raw.data() + 1);
        const std::span<const IqSample> u(shifted, 64);
        const Template before = aligned;
        if (frame % 9 == 0) {
            aligned.learn(a);
            unaligned.learn(u);
        } else {
            aligned.learn_alternate(a);
            unaligned.learn_alternate(u);
            if (frame != 0) {
                const std::size_t from = before.phase() == 0 ? 32 : 0;  // the untouched half
                for (std::size_t i = from; i < from + 32; ++i) {
                    ASSERT_EQ(aligned.values()[i], before.values()[i]) << frame << " " << i;
                }
            }
        }
        ASSERT_EQ(aligned.frames(), unaligned.frames());
        ASSERT_EQ(aligned.phase(), unaligned.phase());
        for (std::size_t i = 0; i < 64; ++i) {
            ASSERT_EQ(aligned.values()[i], unaligned.values()[i]) << frame << " " << i;
        }
    }
}

// After the start-up hover, rejected frames change nothing (filter, template, bands, halves).
TEST(AdaptiveAmortised, RejectedFramesDoNotAdvanceTheHalves) {
    batdeck::adaptive_pipeline p;
    std::mt19937 rng(9);
    std::normal_distribution<float> noise(0.0F, 800.0F);
    alignas(4) std::array<IqSample, 340> frame{};
    const auto fill = [&] {
        for (std::size_t i = 0; i < frame.size(); ++i) {
            const float ring = i < 40 ? 12000.0F * (1.0F - static_cast<float>(i) / 40.0F) : 0.0F;
            frame[i] = IqSample{static_cast<std::int16_t>(ring + noise(rng)),
                                static_cast<std::int16_t>(noise(rng))};
        }
    };
    for (int n = 0; n < 60; ++n) {
        fill();
        (void)p.process(std::span<const IqSample>(frame));
    }
    ASSERT_TRUE(p.calibrated());
    const auto template_phase = p.ringdown_template().phase();
    const auto band_phase = p.noise_peaks().phase();
    const auto peaks = p.noise_peaks();
    alignas(4) std::array<IqSample, 340> zero{};
    EXPECT_FALSE(p.process(std::span<const IqSample>(zero)).valid());
    alignas(4) std::array<IqSample, 340> saturated{};
    saturated.fill(IqSample{32767, 32767});
    EXPECT_FALSE(p.process(std::span<const IqSample>(saturated)).valid());
    EXPECT_FALSE(p.process(std::span<const IqSample>(frame.data(), 100)).valid());
    EXPECT_EQ(p.ringdown_template().phase(), template_phase);
    EXPECT_EQ(p.noise_peaks().phase(), band_phase);
    for (std::size_t b = 0; b < peaks.bands; ++b) {
        EXPECT_EQ(p.noise_peaks().peak(b), peaks.peak(b)) << b;
        EXPECT_EQ(p.noise_peaks().frames(b), peaks.frames(b)) << b;
    }
    fill();
    (void)p.process(std::span<const IqSample>(frame));
    EXPECT_NE(p.noise_peaks().phase(), band_phase);
}

}  // namespace

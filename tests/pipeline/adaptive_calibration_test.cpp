// SPDX-License-Identifier: Apache-2.0
// The adaptive pipeline's calibration on I/Q frames: the ringdown template learns from the first
// 6 valid frames, then the window's bands restart (after that frame's own update, which still saw
// |iq|) and learn the subtracted noise from frames 6-9, so that from frame 10 every window band is
// calibrated and close obstacles (0.20-0.30 m, inside the paper's 20-sample mask) are detected
// in the first frames. The frames: the adaptive golden sequence's synthetic world
// (tests/golden/adaptive_world.hpp: a 3.5k AU floor, a 40-sample ringdown of 30k AU).

#include <batdeck/batdeck.hpp>
#include <batdeck/dsp/adaptive_pipeline.hpp>
#include <gtest/gtest.h>

#include "golden/adaptive_world.hpp"

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace {

using batdeck::Detection;
using batdeck::IqSample;
using batdeck::golden::AdaptiveScene;
using batdeck::golden::AdaptiveWorld;
using Frame = std::array<IqSample, AdaptiveWorld::samples>;

constexpr int template_frames = 10 - 4;  // calibration_frames - floor_frames (the defaults)
constexpr int hover_frames = 10;         // calibration_frames

void hover(batdeck::adaptive_pipeline& p, AdaptiveWorld& w, Frame& f, int frames) {
    for (int n = 0; n < frames; ++n) {
        w(f, AdaptiveScene{});
        (void)p.process(std::span<const IqSample>(f));
    }
}

TEST(AdaptiveCalibration, EveryBandIsCalibratedWhenTheHoverEnds) {
    AdaptiveWorld w(0xCA11B8ULL);
    batdeck::adaptive_pipeline p;
    alignas(4) Frame f{};
    hover(p, w, f, template_frames);
    ASSERT_TRUE(p.ringdown_calibrated());
    EXPECT_FALSE(p.calibrated());
    // The window's bands restarted after the calibration frame's update.
    for (std::size_t b = 0; b * 8 < batdeck::adaptive_pipeline::template_window; ++b) {
        EXPECT_EQ(p.noise_peaks().peak(b), 0U) << "band " << b;
        EXPECT_EQ(p.noise_peaks().frames(b), 1U) << "band " << b;
        EXPECT_FALSE(p.band_calibrated(b * 8)) << "band " << b;
    }
    hover(p, w, f, hover_frames - template_frames);
    EXPECT_TRUE(p.calibrated());
    for (std::size_t i = 0; i < batdeck::adaptive_pipeline::template_window; i += 8) {
        EXPECT_TRUE(p.band_calibrated(i)) << "sample " << i;
    }
    EXPECT_GT(p.noise_level(), 3000.0F);
    // ... and settled: the window's thresholds are close to where 300 more target-free
    // measurements take them (not at the unsubtracted ringdown's peaks, almost twice as high).
    std::array<float, 8> at_end{};
    for (std::size_t b = 0; b < at_end.size(); ++b) {
        at_end[b] = batdeck::from_mag16(p.noise_peaks().threshold(b));
    }
    hover(p, w, f, 300);
    for (std::size_t b = 2; b < at_end.size(); ++b) {  // bands 0, 1 lie inside min_mask
        const float settled = batdeck::from_mag16(p.noise_peaks().threshold(b));
        EXPECT_LT(at_end[b], 1.25F * settled) << "band " << b;
        // restarted from zero, they climbed at least half of the way in 4 frames (the level term is the
        // threshold meanwhile)
        EXPECT_GT(at_end[b], 0.50F * settled) << "band " << b;
    }
}

TEST(AdaptiveCalibration, CloseObstacleDetectedInTheFirstFramesAfterTheHover) {
    // 0.20 .. 0.30 m is sample 19 .. 26 at N = 4 (CIC delay 4): inside or at the edge of the
    // paper's 20-sample mask, under the 40-sample ringdown. A 12k AU echo: the K_s = 3 filter
    // reaches 19/27 of it (8.4k AU) in the third frame and 211/243 (10.4k AU) in the fifth
    // (n = 4), above the settled window thresholds (band peak + 1.5 noise spreads).
    const batdeck::SampleGeometry g;
    for (const float d_m : {0.20F, 0.25F, 0.30F}) {
        const int k = static_cast<int>(std::lround(g.index_at(d_m)));
        AdaptiveWorld w(std::uint64_t{0x0B57AC} + static_cast<std::uint64_t>(k));
        batdeck::adaptive_pipeline p;
        alignas(4) Frame f{};
        hover(p, w, f, hover_frames);
        ASSERT_TRUE(p.ringdown_calibrated());
        ASSERT_TRUE(p.band_calibrated(static_cast<std::size_t>(k)));
        EXPECT_LT(p.mask(), 19U);
        int first_hit = -1;
        int hits = 0;
        constexpr int frames = 12;
        for (int n = 0; n < frames; ++n) {
            AdaptiveScene sc;
            sc.echo_index = k;
            sc.echo_lsb = 12000;
            w(f, sc);
            const Detection d = p.process(std::span<const IqSample>(f));
            const bool at_echo = d.has_target() && static_cast<int>(d.index) + 1 >= k &&
                                 static_cast<int>(d.index) <= k + 8;
            if (at_echo) {
                ++hits;
                if (first_hit < 0) { first_hit = n; }
            }
        }
        EXPECT_GE(first_hit, 0) << d_m << " m";
        EXPECT_LE(first_hit, 4) << d_m << " m";
        EXPECT_GE(hits, frames - 4) << d_m << " m";
    }
}

TEST(AdaptiveCalibration, UntilCalibratedTheFixedThresholdRules) {
    AdaptiveWorld w(0x5AFEULL);
    batdeck::adaptive_pipeline p;
    alignas(4) Frame f{};
    hover(p, w, f, template_frames + 1);
    ASSERT_TRUE(p.ringdown_calibrated());
    ASSERT_FALSE(p.calibrated());
    for (std::size_t i = 16; i < batdeck::adaptive_pipeline::samples; i += 8) {
        EXPECT_EQ(p.threshold(i), p.settings().threshold) << "sample " << i;
    }
    // A rejected frame touches nothing.
    const auto frames_before = p.noise_peaks().frames(2);
    const auto peak_before = p.noise_peaks().peak(2);
    f.fill(IqSample{0, 0});
    EXPECT_NE(p.process(std::span<const IqSample>(f)).status, batdeck::FrameStatus::ok);
    EXPECT_EQ(p.noise_peaks().frames(2), frames_before);
    EXPECT_EQ(p.noise_peaks().peak(2), peak_before);
}

}  // namespace

// SPDX-License-Identifier: Apache-2.0
// Self-calibrating detection on simulated measurements far beyond the paper's conditions:
// noise floors of 1.7-6k AU, ringdown of 20-60 samples, motor-noise bursts. The frames come from
// the simulator's echo model (sim/echo_model.hpp: ringdown, pulse shape, correlated motor noise
// with bursts and a level that varies along the frame), see tests/sim/noisy_sensor.hpp.

#include <batdeck/batdeck.hpp>
#include <batdeck/dsp/adaptive_pipeline.hpp>
#include <gtest/gtest.h>

#include "sim/noisy_sensor.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

namespace {

using batdeck::Detection;
using batdeck::IqSample;

constexpr std::size_t n_samples = 340;
using Frame = std::array<IqSample, n_samples>;

using batdeck_test::Conditions;
// The frames: the simulator's sensor (tests/sim/noisy_sensor.hpp) with the conditions' noise
// floor, ringdown length and burst rate.
using World = batdeck_test::SimulatedSensor;

// The local noise peak: the largest K_s = 3 filtered value within +-8 samples of `index`
// over 300 target-free measurements (bursts included), what "6 dB above the local floor
// peaks" refers to.
float local_noise_peak(Conditions c, int index) {
    World w({c.floor_mean, c.ringdown_len, c.burst_prob, c.seed + 1000});
    batdeck::EchoPipeline<n_samples, 3, 0> p;
    batdeck::PipelineSettings s;
    s.threshold = 32000.0F;
    EXPECT_EQ(p.configure(s), batdeck::ConfigStatus::ok);
    Frame f{};
    float peak = 0.0F;
    for (int n = 0; n < 300; ++n) {
        w(f);
        (void)p.process(f);
        for (int i = std::max(0, index - 8); i < std::min<int>(n_samples, index + 9); ++i) {
            peak = std::max(peak, p.filtered(static_cast<std::size_t>(i)));
        }
    }
    return peak;
}

struct Rates {
    double false_alarm;  // detections in target-free measurements
    double detection;    // echo found at its index (-1 .. +8 samples) once the EMA settled
};

// One run: no free-space start (an echo 6 dB above the local noise peaks at sample 150 in view
// from frame 0 for 30 frames), then 300 target-free measurements, then each echo for 20.
template <class Pipeline>
Rates measure(Conditions c, const std::vector<int>& echo_indices, const std::vector<float>& amps,
              int settle = 4) {
    World w(c);
    Pipeline p;
    alignas(4) Frame f{};
    for (int n = 0; n < 30; ++n) {
        w(f, 150, amps.back());
        (void)p.process(f);
    }
    for (int n = 0; n < 10; ++n) {  // the obstacle leaves; let the filter forget it
        w(f);
        (void)p.process(f);
    }
    int false_alarms = 0;
    constexpr int free_frames = 300;
    for (int n = 0; n < free_frames; ++n) {
        w(f);
        if (p.process(f).has_target()) { ++false_alarms; }
    }
    int hits = 0;
    int trials = 0;
    for (std::size_t e = 0; e < echo_indices.size(); ++e) {
        const int k = echo_indices[e];
        for (int n = 0; n < 20; ++n) {
            w(f, k, amps[e]);
            const Detection d = p.process(f);
            if (n < settle) { continue; }  // the slow-time EMA's rise, the same for every chain
            ++trials;
            if (d.has_target() && d.index + 1 >= k && d.index <= k + 8) { ++hits; }
        }
        for (int n = 0; n < 10; ++n) {
            w(f);
            (void)p.process(f);
        }
    }
    return {static_cast<double>(false_alarms) / free_frames,
            trials > 0 ? static_cast<double>(hits) / trials : 0.0};
}

const std::vector<int> far_echoes = {40, 90, 150, 220, 300};

std::vector<float> echo_amplitudes(Conditions c) {
    std::vector<float> amps;
    for (const int k : far_echoes) { amps.push_back(2.0F * local_noise_peak(c, k)); }
    return amps;
}

constexpr int seeds = 20;

struct SeedSummary {
    double fa_mean = 0, fa_worst = 0, det_mean = 0, det_worst = 1;
};

template <class Pipeline>
SeedSummary over_seeds(Conditions c, const std::vector<float>& amps) {
    SeedSummary s;
    for (int k = 0; k < seeds; ++k) {
        Conditions ck = c;
        ck.seed = c.seed * 100U + static_cast<std::uint32_t>(k);
        const Rates r = measure<Pipeline>(ck, far_echoes, amps);
        s.fa_mean += r.false_alarm / seeds;
        s.det_mean += r.detection / seeds;
        s.fa_worst = std::max(s.fa_worst, r.false_alarm);
        s.det_worst = std::min(s.det_worst, r.detection);
    }
    return s;
}

class AdaptiveConditions : public ::testing::TestWithParam<Conditions> {};

// 20 seeds per condition, the bounds on the worst seed; the fixed chain on the same runs.
TEST_P(AdaptiveConditions, FewFalseAlarmsAndReliableDetectionOnEverySeed) {
    const Conditions c = GetParam();
    const std::vector<float> amps = echo_amplitudes(c);
    const SeedSummary a = over_seeds<batdeck::adaptive_pipeline>(c, amps);
    const SeedSummary f = over_seeds<batdeck::reference_pipeline>(c, amps);
    std::printf(
        "floor %.0f AU, ringdown %.0f samples, bursts %.0f %%: adaptive false alarms %.2f %% "
        "(worst %.2f), detection %.1f %% (worst %.1f); fixed %.2f %% (worst %.2f), %.1f %% "
        "(worst %.1f)\n",
        static_cast<double>(c.floor_mean), static_cast<double>(c.ringdown_len),
        static_cast<double>(c.burst_prob) * 100.0, a.fa_mean * 100.0, a.fa_worst * 100.0,
        a.det_mean * 100.0, a.det_worst * 100.0, f.fa_mean * 100.0, f.fa_worst * 100.0,
        f.det_mean * 100.0, f.det_worst * 100.0);
    // This revision's worst seeds with a margin (docs/results.md#detectors), not the issue's
    // targets: a change that makes the detector worse here fails.
    EXPECT_LE(a.fa_worst, 0.10) << "floor " << c.floor_mean;
    EXPECT_GE(a.det_worst, 0.80) << "floor " << c.floor_mean;
    // The fixed chain fails here: phantom obstacles in most target-free measurements.
    EXPECT_GT(f.fa_mean, 0.5) << "floor " << c.floor_mean;
}

INSTANTIATE_TEST_SUITE_P(BeyondThePaper, AdaptiveConditions,
                         ::testing::Values(Conditions{4000.0F, 50.0F, 0.15F, 4},
                                           Conditions{6000.0F, 60.0F, 0.1F, 5},
                                           Conditions{6000.0F, 20.0F, 0.2F, 6}));

TEST(AdaptivePipeline, SeesObstaclesInsideTheOldMaskAfterCalibration) {
    // 0.20 .. 0.30 m is sample 19 .. 26 at N = 4 (CIC delay 4): inside or at the edge of the
    // 20-sample mask, under a 40-sample ringdown.
    const batdeck::SampleGeometry g;
    for (const float d_m : {0.20F, 0.25F, 0.30F}) {
        const int k = static_cast<int>(std::lround(g.index_at(d_m)));
        const Conditions c{1700.0F, 40.0F, 0.0F, 21};
        World w(c);
        batdeck::adaptive_pipeline p;
        Frame f{};
        for (int n = 0; n < 80; ++n) {
            w(f);
            (void)p.process(f);
        }
        ASSERT_TRUE(p.ringdown_calibrated());
        EXPECT_LT(p.mask(), 19U);
        int hits = 0;
        for (int n = 0; n < 20; ++n) {
            w(f, k, 9000.0F);
            const Detection d = p.process(f);
            if (n >= 4 && d.has_target() && d.index + 1 >= k && d.index <= k + 8) { ++hits; }
        }
        // 16 measured frames; at 0.30 m 10 of them (the 8-sample confirmation reaches into the
        // residual ringdown; the detector before the no-free-space redesign found 15): a known
        // regression, docs/detectors.md.
        EXPECT_GE(hits, d_m < 0.28F ? 15 : 8) << d_m << " m";
    }
}

TEST(AdaptivePipeline, UntilCalibratedItIsTheReferenceChain) {
    // I/Q: identical until the ringdown template is learned (6 frames; afterwards the window
    // holds |iq - template| while the reference rule still decides until frame 10).
    World w({2500.0F, 30.0F, 0.1F, 31});
    batdeck::reference_pipeline reference;
    batdeck::adaptive_pipeline adaptive;
    Frame f{};
    for (int n = 0; n < 6; ++n) {
        w(f, n % 3 == 0 ? 120 : -1, 9000.0F);
        const Detection a = reference.process(f);
        const Detection b = adaptive.process(f);
        EXPECT_EQ(a.status, b.status);
        EXPECT_EQ(a.target, b.target) << n;
        EXPECT_EQ(a.index, b.index) << n;
        EXPECT_EQ(a.distance_m, b.distance_m) << n;
        EXPECT_EQ(a.amplitude, b.amplitude) << n;
    }
    EXPECT_FALSE(adaptive.calibrated());
    EXPECT_EQ(adaptive.mask(), 20U);
    // Amplitudes: identical for the first calibration_frames frames.
    batdeck::reference_pipeline ref_amp;
    batdeck::adaptive_pipeline ada_amp;
    alignas(4) std::array<std::uint16_t, n_samples> amp{};
    const batdeck::SqrtfMagnitude mag{};
    for (int n = 0; n < 10; ++n) {
        w(f, n % 3 == 0 ? 120 : -1, 9000.0F);
        for (std::size_t i = 0; i < n_samples; ++i) {
            amp[i] = static_cast<std::uint16_t>(std::min(65535.0F, mag(f[i])));
        }
        const Detection a = ref_amp.process(std::span<const std::uint16_t>(amp));
        const Detection b = ada_amp.process(std::span<const std::uint16_t>(amp));
        EXPECT_EQ(a.target, b.target) << n;
        EXPECT_EQ(a.index, b.index) << n;
        EXPECT_EQ(a.amplitude, b.amplitude) << n;
    }
    EXPECT_TRUE(ada_amp.calibrated());
}

TEST(AdaptivePipeline, BrokenFramesNeverLowerTheThreshold) {
    World w({3000.0F, 30.0F, 0.0F, 41});
    batdeck::adaptive_pipeline p;
    Frame f{};
    for (int n = 0; n < 80; ++n) {
        w(f);
        (void)p.process(f);
    }
    std::array<float, n_samples> before{};
    for (std::size_t i = 0; i < n_samples; ++i) { before[i] = p.threshold(i); }
    Frame zero{};
    Frame saturated{};
    saturated.fill(IqSample{-32768, 32767});
    for (int n = 0; n < 50; ++n) {
        EXPECT_EQ(p.process(zero).status, batdeck::FrameStatus::all_zero);
        EXPECT_EQ(p.process(saturated).status, batdeck::FrameStatus::saturated);
    }
    for (std::size_t i = 0; i < n_samples; ++i) { EXPECT_EQ(p.threshold(i), before[i]) << i; }
}

// The constructor stores its members' initializers (the defaults applied, computed at compile
// time); configuring the default settings, also after other settings, must give the same state.
TEST(AdaptivePipeline, DefaultStateIsTheDefaultSettingsApplied) {
    batdeck::adaptive_pipeline built;
    batdeck::adaptive_pipeline configured;
    batdeck::PipelineSettings other;
    other.threshold = 9000.0F;
    batdeck::AdaptiveSettings other_adaptive;
    other_adaptive.min_threshold = 2500.0F;
    other_adaptive.floor_frames = 6;
    other_adaptive.level_spreads = 1.5F;
    ASSERT_EQ(configured.configure(other), batdeck::ConfigStatus::ok);
    ASSERT_EQ(configured.configure(other_adaptive), batdeck::ConfigStatus::ok);
    ASSERT_NE(configured.level_threshold(), built.level_threshold());
    ASSERT_EQ(configured.configure(batdeck::PipelineSettings{}), batdeck::ConfigStatus::ok);
    ASSERT_EQ(configured.configure(batdeck::AdaptiveSettings{}), batdeck::ConfigStatus::ok);
    const auto same_state = [&](const char* when) {
        EXPECT_EQ(built.level_threshold(), configured.level_threshold()) << when;
        const batdeck::PeakThresholdRule& a = built.noise_peaks().rule();
        const batdeck::PeakThresholdRule& b = configured.noise_peaks().rule();
        EXPECT_EQ(a.margin_q8, b.margin_q8) << when;
        EXPECT_EQ(a.min, b.min) << when;
        EXPECT_EQ(a.fixed, b.fixed) << when;
        EXPECT_EQ(a.floor_frames, b.floor_frames) << when;
        for (std::size_t i = 0; i < n_samples; ++i) {
            EXPECT_EQ(built.threshold(i), configured.threshold(i)) << when << " sample " << i;
        }
    };
    same_state("before any frame");
    World w({3000.0F, 30.0F, 0.1F, 43});
    Frame f{};
    for (int n = 0; n < 60; ++n) {
        w(f, n % 2 == 0 ? 150 : -1, 9000.0F);
        const Detection a = built.process(f);
        const Detection b = configured.process(f);
        EXPECT_EQ(a.target, b.target) << n;
        EXPECT_EQ(a.index, b.index) << n;
        EXPECT_EQ(a.amplitude, b.amplitude) << n;
    }
    EXPECT_TRUE(built.calibrated());
    same_state("after 60 frames");
}

TEST(AdaptivePipeline, StateFitsTheBudget) {
    static_assert(sizeof(batdeck::adaptive_pipeline) <= 1400, "adaptive state over 1.4 kB");
    EXPECT_LE(sizeof(batdeck::adaptive_pipeline), 1400U);
}

TEST(AdaptivePipeline, SettingsAreValidated) {
    batdeck::adaptive_pipeline p;
    batdeck::AdaptiveSettings a;
    a.peak_spreads = -0.5F;
    EXPECT_EQ(p.configure(a), batdeck::ConfigStatus::bad_threshold);
    a = {};
    a.min_threshold = std::nanf("");
    EXPECT_EQ(p.configure(a), batdeck::ConfigStatus::bad_threshold);
    a = {};
    a.calibration_frames = 0;
    EXPECT_EQ(p.configure(a), batdeck::ConfigStatus::bad_timing);
    EXPECT_EQ(p.adaptive_settings().calibration_frames, 10);
    // a mask beyond the frame is refused, not replaced by R (it was, silently)
    a = {};
    a.min_mask = 12;
    ASSERT_EQ(p.configure(a), batdeck::ConfigStatus::ok);
    a.min_mask = 340;
    EXPECT_EQ(p.configure(a), batdeck::ConfigStatus::bad_mask);
    EXPECT_EQ(p.adaptive_settings().min_mask, 12);
    a.min_mask = 339;
    EXPECT_EQ(p.configure(a), batdeck::ConfigStatus::ok);
    EXPECT_EQ(p.adaptive_settings().min_mask, 339);
}

}  // namespace

// SPDX-License-Identifier: Apache-2.0
// Float-state pipelines (host studies) and the other magnitude stages / box lengths.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <random>
#include <span>
#include <type_traits>
#include <vector>

#include "batdeck/batdeck.hpp"
#include "support/iq.hpp"

namespace {

using batdeck::AlphaMaxBetaMin;
using batdeck::ConfigStatus;
using batdeck::Detection;
using batdeck::EchoPipeline;
using batdeck::ExactMagnitude;
using batdeck::FrameStatus;
using batdeck::IqSample;
using batdeck::Mag16;
using batdeck::PipelineSettings;
using batdeck::SqrtfMagnitude;

constexpr std::size_t n_samples = 340;
using Frame = std::array<IqSample, n_samples>;
constexpr double pi = 3.14159265358979323846;

using batdeck_test::polar;

Frame noise_frame(std::mt19937& rng) {
    std::uniform_real_distribution<double> mag(1400.0, 2000.0);
    std::uniform_real_distribution<double> phase(0.0, 2.0 * pi);
    Frame f{};
    for (std::size_t k = 0; k < n_samples; ++k) {
        f[k] = polar(k < 20 ? 30000.0 : mag(rng), phase(rng));
    }
    return f;
}

Frame flat_frame(std::int16_t m) {
    Frame f{};
    for (auto& s : f) { s = IqSample{m, 0}; }
    return f;
}

template <class Pipeline>
std::vector<float> snapshot(const Pipeline& p) {
    std::vector<float> v(n_samples);
    for (std::size_t k = 0; k < n_samples; ++k) { v[k] = p.filtered(k); }
    return v;
}

template <class Pipeline>
void detects_echoes(std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> phase(0.0, 2.0 * pi);
    for (const std::size_t k : {20U, 33U, 146U, 250U, 339U}) {
        Pipeline p;
        for (int frame = 0; frame < 3; ++frame) {
            EXPECT_FALSE(p.process(noise_frame(rng)).target);
        }
        // a persistent echo of 12000 LSB: 1700 -> 5133 -> 7422 crosses 6000 on the 2nd frame
        // (K_s = 3; AlphaMaxBetaMin's 4 % error does not change that)
        Detection d{};
        int frames = 0;
        do {
            Frame f = noise_frame(rng);
            for (std::size_t j = k; j < std::min(n_samples, k + 5); ++j) {
                f[j] = polar(12000.0, phase(rng));
            }
            d = p.process(f);
            ++frames;
        } while (!d.target && frames < 10);
        ASSERT_TRUE(d.has_target()) << k;
        EXPECT_EQ(frames, 2) << k;
        EXPECT_EQ(d.index, k);
        EXPECT_EQ(d.distance_m, batdeck::SampleGeometry{}.distance_m(static_cast<float>(k)));
        EXPECT_EQ(d.amplitude, p.filtered(k));
        EXPECT_GT(d.amplitude, 6000.0F);
    }
}

TEST(FloatPipeline, ReferenceFloatPipelineIsThePapersChain) {
    using P = batdeck::reference_float_pipeline;
    static_assert(std::is_same_v<P::value_type, float>);
    static_assert(std::is_same_v<P::magnitude_type, SqrtfMagnitude>);
    static_assert(P::samples == 340 && P::ringdown == 20 && P::slow_time_length == 3 &&
                  P::fast_time_length == 1);
    const P p;
    EXPECT_EQ(p.settings().threshold, 6000.0F);
}

TEST(FloatPipeline, DetectsEchoes) {
    detects_echoes<batdeck::reference_float_pipeline>(1);
    detects_echoes<EchoPipeline<340, 3, 20, 1, ExactMagnitude, float>>(2);
    detects_echoes<EchoPipeline<340, 3, 20, 1, AlphaMaxBetaMin, float>>(3);
    detects_echoes<EchoPipeline<340, 3, 20, 1, ExactMagnitude>>(4);
    detects_echoes<EchoPipeline<340, 3, 20, 1, AlphaMaxBetaMin>>(5);
}

TEST(FloatPipeline, FilteredValuesAreTheMagnitudeStage) {
    std::mt19937 rng(6);
    const Frame f = noise_frame(rng);
    batdeck::reference_float_pipeline s;
    EchoPipeline<340, 3, 20, 1, ExactMagnitude, float> e;
    EchoPipeline<340, 3, 20, 1, AlphaMaxBetaMin, float> a;
    (void)s.process(f);
    (void)e.process(f);
    (void)a.process(f);
    for (std::size_t k = 20; k < n_samples; ++k) {
        EXPECT_EQ(s.filtered(k), SqrtfMagnitude{}(f[k]));
        EXPECT_EQ(e.filtered(k), static_cast<float>(ExactMagnitude{}(f[k])));
        EXPECT_EQ(a.filtered(k), AlphaMaxBetaMin{}(f[k]));
    }
    // second frame: y + (x - y) / 3
    const Frame g = noise_frame(rng);
    (void)s.process(g);
    for (std::size_t k = 20; k < n_samples; ++k) {
        const double y = static_cast<double>(SqrtfMagnitude{}(f[k]));
        const double x = static_cast<double>(SqrtfMagnitude{}(g[k]));
        EXPECT_NEAR(static_cast<double>(s.filtered(k)), y + (x - y) / 3.0, 1e-3) << k;
    }
}

TEST(FloatPipeline, RejectionsLeaveTheState) {
    std::mt19937 rng(7);
    batdeck::reference_float_pipeline p;
    (void)p.process(noise_frame(rng));
    const auto before = snapshot(p);
    const Frame zero{};
    EXPECT_EQ(p.process(zero).status, FrameStatus::all_zero);
    Frame sat{};
    for (auto& s : sat) { s = IqSample{-32768, -32768}; }
    EXPECT_EQ(p.process(sat).status, FrameStatus::saturated);
    std::vector<float> m(n_samples, 1700.0F);
    m[200] = std::numeric_limits<float>::quiet_NaN();
    EXPECT_EQ(p.process(std::span<const float>(m)).status, FrameStatus::non_finite);
    m[200] = -3.0F;
    EXPECT_EQ(p.process(std::span<const float>(m)).status, FrameStatus::non_finite);
    const std::vector<IqSample> short_frame(339, IqSample{1, 1});
    EXPECT_EQ(p.process(std::span<const IqSample>(short_frame)).status, FrameStatus::wrong_length);
    EXPECT_EQ(snapshot(p), before);
}

TEST(FloatPipeline, FloatThresholdHasNoMag16Ceiling) {
    batdeck::reference_float_pipeline p;
    PipelineSettings s{};
    s.threshold = 40000.0F;  // above int16 full scale: fine for float state
    EXPECT_EQ(p.configure(s), ConfigStatus::ok);
    Frame f = flat_frame(1700);
    f[100] = IqSample{-32768, -32768};  // 46340.95 LSB, no Mag16 saturation in float state
    const Detection d = p.process(f);
    ASSERT_TRUE(d.target);
    EXPECT_EQ(d.index, 100);
    EXPECT_NEAR(static_cast<double>(d.amplitude), 46340.95, 0.01);
    for (const float bad : {0.0F, -1.0F, std::numeric_limits<float>::quiet_NaN(),
                            std::numeric_limits<float>::infinity()}) {
        s.threshold = bad;
        EXPECT_EQ(p.configure(s), ConfigStatus::bad_threshold) << bad;
        EXPECT_EQ(p.settings().threshold, 40000.0F);
    }
}

TEST(FloatPipeline, FloatMagnitudeInputIsUsedAsIs) {
    batdeck::reference_float_pipeline p;
    std::vector<float> m(n_samples, 1700.25F);
    m[77] = 6000.0F;
    m[78] = 6000.001F;
    const Detection d = p.process(std::span<const float>(m));
    ASSERT_TRUE(d.target);
    EXPECT_EQ(d.index, 78);
    EXPECT_EQ(d.amplitude, 6000.001F);
    EXPECT_EQ(p.filtered(20), 1700.25F);
    EXPECT_FLOAT_EQ(d.refined_index, 77.0F + 0.0F);  // crossing right at 77 (before == threshold)
}

TEST(FloatPipeline, RefineOnFloatState) {
    batdeck::reference_float_pipeline p;
    PipelineSettings s{};
    s.refine = true;
    ASSERT_EQ(p.configure(s), ConfigStatus::ok);
    std::vector<float> m(n_samples, 1700.0F);
    m[120] = 4000.0F;
    m[121] = 10000.0F;
    const Detection d = p.process(std::span<const float>(m));
    ASSERT_TRUE(d.target);
    EXPECT_EQ(d.index, 121);
    EXPECT_FLOAT_EQ(d.refined_index, 120.0F + 2000.0F / 6000.0F);
    EXPECT_EQ(d.distance_m, batdeck::SampleGeometry{}.distance_m(d.refined_index));
}

// ----- K_f = 3 (the box the paper evaluated) -------------------------------------------------

TEST(FloatPipeline, BoxKf3HandComputed) {
    // one frame (seeds the EMA, so filtered = box output), flat 1700 with echoes:
    //  - a single sample of 9000 at 100: means 4133.3, 4133.3, 4133.3 -> not detected
    //  - three samples of 9000 at 200..202: 4133.3, 6566.7 -> detected at 201
    using P = EchoPipeline<340, 3, 20, 3, SqrtfMagnitude, float>;
    static_assert(P::fast_time_length == 3);
    static_assert(P::first_computed == 18);
    P p;
    Frame f = flat_frame(1700);
    f[100] = IqSample{9000, 0};
    for (std::size_t k = 200; k < 203; ++k) { f[k] = IqSample{0, 9000}; }
    const Detection d = p.process(f);
    ASSERT_TRUE(d.target);
    EXPECT_EQ(d.index, 201);
    EXPECT_NEAR(static_cast<double>(p.filtered(100)), (1700.0 * 2 + 9000.0) / 3.0, 1e-3);
    EXPECT_NEAR(static_cast<double>(p.filtered(101)), (1700.0 * 2 + 9000.0) / 3.0, 1e-3);
    EXPECT_NEAR(static_cast<double>(p.filtered(102)), (1700.0 * 2 + 9000.0) / 3.0, 1e-3);
    EXPECT_NEAR(static_cast<double>(p.filtered(103)), 1700.0, 1e-3);
    EXPECT_NEAR(static_cast<double>(p.filtered(200)), (1700.0 * 2 + 9000.0) / 3.0, 1e-3);
    EXPECT_NEAR(static_cast<double>(p.filtered(201)), (1700.0 + 9000.0 * 2) / 3.0, 1e-3);
    EXPECT_NEAR(static_cast<double>(p.filtered(202)), 9000.0, 1e-3);
    EXPECT_NEAR(static_cast<double>(d.amplitude), (1700.0 + 18000.0) / 3.0, 1e-3);

    // the same chain with 16-bit state
    EchoPipeline<340, 3, 20, 3> q;
    const Detection e = q.process(f);
    ASSERT_TRUE(e.target);
    EXPECT_EQ(e.index, 201);
    // (3400 + 18000 * 2) / 3 = 13133.3 steps -> 13133 = 6566.5 LSB
    EXPECT_EQ(q.filtered(201), 6566.5F);
    EXPECT_EQ(q.filtered(100), 4133.5F);  // 24800 / 3 = 8266.7 -> 8267
}

TEST(FloatPipeline, BoxHistoryReachesIntoTheMask) {
    // The box at sample R averages samples R - K_f + 1 .. R, i.e. the last K_f - 1 ringdown
    // samples (pipeline.hpp: first_computed). A strong ringdown tail therefore shows in the
    // first K_f - 1 samples after the mask when K_f > 1, and never when K_f = 1.
    Frame f = flat_frame(1700);
    f[18] = IqSample{9000, 0};
    f[19] = IqSample{9000, 0};
    EchoPipeline<340, 3, 20, 3, SqrtfMagnitude, float> box3;
    const Detection d = box3.process(f);
    ASSERT_TRUE(d.target);
    EXPECT_EQ(d.index, 20);
    EXPECT_NEAR(static_cast<double>(box3.filtered(20)), (9000.0 * 2 + 1700.0) / 3.0, 1e-3);
    EXPECT_NEAR(static_cast<double>(box3.filtered(21)), (9000.0 + 1700.0 * 2) / 3.0, 1e-3);
    batdeck::reference_float_pipeline box1;
    EXPECT_FALSE(box1.process(f).target);
    // samples before R - K_f + 1 are not used at all
    Frame g = flat_frame(1700);
    g[17] = IqSample{32767, 0};
    EchoPipeline<340, 3, 20, 3, SqrtfMagnitude, float> box3b;
    EXPECT_FALSE(box3b.process(g).target);
    EXPECT_NEAR(static_cast<double>(box3b.filtered(20)), 1700.0, 1e-3);
}

TEST(FloatPipeline, BoxLongerThanTheMaskPadsWithZeros) {
    // K_f - 1 > R: the box starts at sample 0 and the samples before it count as zero.
    using P = EchoPipeline<16, 1, 4, 8, SqrtfMagnitude, float>;
    static_assert(P::first_computed == 0);
    P p;
    std::array<IqSample, 16> f{};
    for (auto& s : f) { s = IqSample{800, 0}; }
    (void)p.process(f);
    EXPECT_NEAR(static_cast<double>(p.filtered(4)), 800.0 * 5 / 8, 1e-3);
    EXPECT_NEAR(static_cast<double>(p.filtered(6)), 800.0 * 7 / 8, 1e-3);
    EXPECT_NEAR(static_cast<double>(p.filtered(7)), 800.0, 1e-3);
    EXPECT_NEAR(static_cast<double>(p.filtered(15)), 800.0, 1e-3);
    // every frame starts from zero padding again, not from the previous frame's last samples
    std::array<IqSample, 16> g{};
    for (auto& s : g) { s = IqSample{0, 1600}; }
    (void)p.process(g);
    EXPECT_NEAR(static_cast<double>(p.filtered(4)), 1600.0 * 5 / 8, 1e-3);
    EXPECT_NEAR(static_cast<double>(p.filtered(6)), 1600.0 * 7 / 8, 1e-3);
    EXPECT_NEAR(static_cast<double>(p.filtered(7)), 1600.0, 1e-3);
}

TEST(FloatPipeline, BoxStateDoesNotLeakAcrossFrames) {
    // The box restarts with every frame: the last samples of one frame never enter the next.
    EchoPipeline<340, 1, 20, 3, SqrtfMagnitude, float> p;  // K_s = 1: filtered = box output
    Frame f = flat_frame(1700);
    f[338] = IqSample{32767, 0};
    f[339] = IqSample{32767, 0};
    (void)p.process(f);
    const Frame g = flat_frame(1700);
    const Detection d = p.process(g);
    EXPECT_FALSE(d.target);
    EXPECT_NEAR(static_cast<double>(p.filtered(20)), 1700.0, 1e-3);
}

}  // namespace

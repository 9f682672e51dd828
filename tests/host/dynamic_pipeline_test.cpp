// SPDX-License-Identifier: Apache-2.0
// The runtime-shaped host pipeline must agree bit for bit with the firmware EchoPipeline.

#include <batdeck/batdeck.hpp>
#include <batdeck/host/dynamic_pipeline.hpp>
#include <batdeck/host/synthetic_echo.hpp>
#include <gtest/gtest.h>

#include <array>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using batdeck::Detection;
using batdeck::IqSample;
using batdeck::host::DynamicEchoPipeline;
using batdeck::host::MagnitudeKind;
using batdeck::host::PipelineShape;

void expect_same(const Detection& a, const Detection& b, int frame) {
    EXPECT_EQ(a.status, b.status) << frame;
    EXPECT_EQ(a.target, b.target) << frame;
    EXPECT_EQ(a.index, b.index) << frame;
    EXPECT_EQ(a.distance_m, b.distance_m) << frame;
    EXPECT_EQ(a.amplitude, b.amplitude) << frame;
    EXPECT_EQ(a.refined_index, b.refined_index) << frame;
}

template <class Fixed>
void compare(PipelineShape shape, unsigned seed) {
    Fixed fixed;
    ASSERT_EQ(shape, Fixed::shape());  // one shape type: the fixed pipeline's own
    DynamicEchoPipeline dynamic(shape);
    batdeck::host::SyntheticEcho echo(seed);
    std::vector<IqSample> frame(Fixed::samples);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> wall(0.2F, 5.0F);
    for (int n = 0; n < 300; ++n) {
        echo(frame, n % 17 == 0 ? -1.0F : wall(rng));
        if (n == 50) { std::fill(frame.begin(), frame.end(), IqSample{0, 0}); }
        if (n == 60) { std::fill(frame.begin(), frame.end(), IqSample{-32768, -32768}); }
        expect_same(fixed.process(frame), dynamic.process(frame), n);
        for (std::size_t i = 0; i < Fixed::samples; ++i) {
            ASSERT_EQ(fixed.filtered(i), dynamic.filtered(i)) << "frame " << n << " sample " << i;
        }
    }
}

TEST(DynamicEchoPipeline, MatchesTheReferencePipeline) {
    compare<batdeck::reference_pipeline>({}, 1);
}

TEST(DynamicEchoPipeline, MatchesOtherShapes) {
    using batdeck::AlphaMaxBetaMin;
    using batdeck::EchoPipeline;
    using batdeck::ExactMagnitude;
    using batdeck::Mag16;
    using batdeck::SqrtfMagnitude;
    compare<EchoPipeline<340, 5, 20, 3>>({340, 20, 5, 3, MagnitudeKind::sqrtf}, 2);
    compare<EchoPipeline<200, 1, 30, 1, ExactMagnitude>>({200, 30, 1, 1, MagnitudeKind::exact}, 3);
    compare<EchoPipeline<170, 4, 10, 2, AlphaMaxBetaMin>>(
        {170, 10, 4, 2, MagnitudeKind::alpha_max_beta_min}, 4);
    compare<EchoPipeline<340, 3, 2, 5>>({340, 2, 3, 5, MagnitudeKind::sqrtf}, 5);
}

TEST(DynamicEchoPipeline, AmplitudeFramesMatch) {
    batdeck::reference_pipeline fixed;
    DynamicEchoPipeline dynamic;
    std::mt19937 rng(9);
    std::uniform_int_distribution<int> amp(0, 40000);
    std::vector<std::uint16_t> frame(340);
    for (int n = 0; n < 200; ++n) {
        for (auto& a : frame) { a = static_cast<std::uint16_t>(amp(rng) / (1 + n % 7)); }
        expect_same(fixed.process(frame), dynamic.process(frame), n);
    }
}

TEST(DynamicEchoPipeline, ShapeProblemsAreNamed) {
    using batdeck::ShapeStatus;
    EXPECT_EQ((PipelineShape{340, 340, 3, 1, MagnitudeKind::sqrtf}).validate(),
              ShapeStatus::bad_ringdown);
    EXPECT_EQ((PipelineShape{340, 20, 6, 1, MagnitudeKind::sqrtf}).validate(),
              ShapeStatus::bad_slow_time);
    EXPECT_EQ((PipelineShape{340, 20, 0, 1, MagnitudeKind::sqrtf}).validate(),
              ShapeStatus::bad_slow_time);
    EXPECT_EQ((PipelineShape{340, 20, 3, 0, MagnitudeKind::sqrtf}).validate(),
              ShapeStatus::bad_fast_time);
    EXPECT_EQ((PipelineShape{1, 0, 3, 1, MagnitudeKind::sqrtf}).validate(),
              ShapeStatus::bad_sample_count);
    EXPECT_EQ((PipelineShape{340, 20, 3, 1, MagnitudeKind::custom}).validate(),
              ShapeStatus::bad_magnitude);
    // a value that is no MagnitudeKind (cast from a number) was accepted and run as sqrtf
    EXPECT_EQ((PipelineShape{340, 20, 3, 1, static_cast<MagnitudeKind>(9)}).validate(),
              ShapeStatus::bad_magnitude);
    EXPECT_THROW(batdeck::host::DynamicEchoPipeline(
                     PipelineShape{340, 20, 3, 1, static_cast<MagnitudeKind>(9)}),
                 std::invalid_argument);
    EXPECT_EQ((PipelineShape{340, 20, 3, 1, MagnitudeKind::exact}).validate(), ShapeStatus::ok);
    EXPECT_EQ((PipelineShape{340, 20, 3, 1, MagnitudeKind::alpha_max_beta_min}).validate(),
              ShapeStatus::ok);
    EXPECT_EQ((PipelineShape{}).validate(), ShapeStatus::ok);
    EXPECT_EQ(PipelineShape{}, batdeck::reference_pipeline::shape());
}

TEST(DynamicEchoPipeline, RefusesAnInvalidShapeWithTheReason) {
    // K_s = 6 has no division-free exact rounding: refused, never run as another K_s.
    try {
        const DynamicEchoPipeline p(PipelineShape{340, 20, 6, 1, MagnitudeKind::sqrtf});
        FAIL() << "K_s = 6 was accepted as " << p.shape().ks;
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("K_s must be"), std::string::npos) << e.what();
    }
    EXPECT_THROW(DynamicEchoPipeline(PipelineShape{340, 340, 3, 1, MagnitudeKind::sqrtf}),
                 std::invalid_argument);
}

TEST(DynamicEchoPipeline, SetThresholdKeepsTheRestAndRefusesNonsense) {
    DynamicEchoPipeline p;
    batdeck::PipelineSettings s;
    s.refine = true;
    ASSERT_EQ(p.configure(s), batdeck::ConfigStatus::ok);
    ASSERT_EQ(p.set_threshold(8000.0F), batdeck::ConfigStatus::ok);
    EXPECT_EQ(p.settings().threshold, 8000.0F);
    EXPECT_TRUE(p.settings().refine);
    EXPECT_EQ(p.set_threshold(0.0F), batdeck::ConfigStatus::bad_threshold);
    EXPECT_EQ(p.settings().threshold, 8000.0F);
}

TEST(DynamicEchoPipeline, FilteredValuesCoverTheWholeFrame) {
    DynamicEchoPipeline p;
    std::vector<IqSample> frame(340, IqSample{300, 400});
    (void)p.process(frame);
    const auto v = p.filtered_values();
    ASSERT_EQ(v.size(), 340U);
    EXPECT_EQ(v[0], 0);
    EXPECT_EQ(v[19], 0);
    EXPECT_EQ(v[20], batdeck::to_mag16(500.0F));
    EXPECT_EQ(batdeck::from_mag16(v[339]), p.filtered(339));
}

TEST(DynamicEchoPipeline, WrongLengthIsRejected) {
    DynamicEchoPipeline p;
    std::vector<IqSample> frame(339, IqSample{100, 100});
    EXPECT_EQ(p.process(frame).status, batdeck::FrameStatus::wrong_length);
}

}  // namespace

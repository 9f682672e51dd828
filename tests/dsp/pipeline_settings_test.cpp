// SPDX-License-Identifier: Apache-2.0
// PipelineSettings validation, the threshold in the filters' number type, and how a crossing
// becomes a Detection (shared by EchoPipeline and the host's runtime-sized pipeline).

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>

#include "batdeck/dsp/pipeline_settings.hpp"

namespace {

using batdeck::ConfigStatus;
using batdeck::Detection;
using batdeck::Mag16;
using batdeck::PipelineSettings;

TEST(PipelineSettings, DefaultsAreThePapers) {
    const PipelineSettings s{};
    EXPECT_EQ(s.threshold, 6000.0F);
    EXPECT_EQ(s.geometry.f_op_hz, 50000.0F);
    EXPECT_EQ(s.geometry.odr, batdeck::OdrDivider::div4);
    EXPECT_FALSE(s.refine);
    EXPECT_EQ(s.validate(batdeck::mag16_full_scale), ConfigStatus::ok);
}

TEST(PipelineSettings, ThresholdRange) {
    PipelineSettings s{};
    for (const float t : {0.0F, -0.0F, -5.0F, std::numeric_limits<float>::quiet_NaN(),
                          std::numeric_limits<float>::infinity(), 32767.5F, 1.0e9F}) {
        s.threshold = t;
        EXPECT_EQ(s.validate(batdeck::mag16_full_scale), ConfigStatus::bad_threshold) << t;
    }
    s.threshold = std::nextafter(32767.5F, 0.0F);
    EXPECT_EQ(s.validate(batdeck::mag16_full_scale), ConfigStatus::ok);
    s.threshold = std::numeric_limits<float>::denorm_min();
    EXPECT_EQ(s.validate(batdeck::mag16_full_scale), ConfigStatus::ok);
    s.threshold = 1.0e9F;
    EXPECT_EQ(s.validate(3.0e38F), ConfigStatus::ok) << "float state has no Mag16 ceiling";
}

TEST(PipelineSettings, GeometryIsCheckedFirst) {
    PipelineSettings s{};
    s.threshold = -1.0F;
    s.geometry.odr = static_cast<batdeck::OdrDivider>(5);
    EXPECT_EQ(s.validate(batdeck::mag16_full_scale), ConfigStatus::bad_odr_divider);
    s.geometry.odr = batdeck::OdrDivider::div2;
    EXPECT_EQ(s.validate(batdeck::mag16_full_scale), ConfigStatus::bad_threshold);
}

TEST(PipelineSettings, ThresholdAsMag16) {
    // y / 2 > t  <=>  y > floor(2 t): check the equivalence for every y and several t
    for (const float t : {0.25F, 1.0F, 1699.7F, 6000.0F, 6000.3F, 6000.5F, 32767.0F, 32767.4F}) {
        const Mag16 thr = batdeck::threshold_as<Mag16>(t);
        EXPECT_EQ(thr, static_cast<Mag16>(std::floor(2.0 * static_cast<double>(t)))) << t;
        for (std::uint32_t y = 0; y <= 65535U; ++y) {
            ASSERT_EQ(y > thr, static_cast<double>(y) / 2.0 > static_cast<double>(t))
                << t << " y=" << y;
        }
    }
    EXPECT_EQ(batdeck::threshold_as<float>(6000.3F), 6000.3F);
}

TEST(PipelineSettings, ValueToLsb) {
    EXPECT_EQ(batdeck::value_to_lsb(Mag16{12001}), 6000.5F);
    EXPECT_EQ(batdeck::value_to_lsb(Mag16{65535}), 32767.5F);
    EXPECT_EQ(batdeck::value_to_lsb(1234.25F), 1234.25F);
}

TEST(CrossingDetection, NoTarget) {
    const std::array<Mag16, 4> v{1, 2, 3, 4};
    const PipelineSettings s{};
    const Detection d =
        batdeck::crossing_detection<Mag16>(v, batdeck::no_crossing, 20, Mag16{12000}, s);
    EXPECT_TRUE(d.valid());
    EXPECT_FALSE(d.target);
    EXPECT_EQ(d.index, 0);
    EXPECT_EQ(d.distance_m, 0.0F);
    // an offset past the end is "no target" too, never an out-of-bounds read
    const Detection e = batdeck::crossing_detection<Mag16>(v, 4, 20, Mag16{12000}, s);
    EXPECT_FALSE(e.target);
}

TEST(CrossingDetection, Mag16Values) {
    // filtered samples 20..: 3400, 10000, 16000 half steps = 1700, 5000, 8000 LSB
    const std::array<Mag16, 3> v{3400, 10000, 16000};
    PipelineSettings s{};
    const Mag16 thr = batdeck::threshold_as<Mag16>(s.threshold);
    const Detection d = batdeck::crossing_detection<Mag16>(v, 2, 20, thr, s);
    EXPECT_TRUE(d.has_target());
    EXPECT_EQ(d.index, 22);
    EXPECT_EQ(d.amplitude, 8000.0F);
    EXPECT_FLOAT_EQ(d.refined_index, 21.0F + 1.0F / 3.0F);
    EXPECT_EQ(d.distance_m, s.geometry.distance_m(22.0F));
    s.refine = true;
    const Detection r = batdeck::crossing_detection<Mag16>(v, 2, 20, thr, s);
    EXPECT_EQ(r.distance_m, s.geometry.distance_m(21.0F + 1.0F / 3.0F));
    EXPECT_LT(r.distance_m, d.distance_m);
    // first sample after the mask: no predecessor, refined = index
    const Detection f = batdeck::crossing_detection<Mag16>(v, 0, 20, Mag16{1000}, s);
    EXPECT_EQ(f.index, 20);
    EXPECT_EQ(f.refined_index, 20.0F);
    EXPECT_EQ(f.distance_m, s.geometry.distance_m(20.0F));
}

TEST(CrossingDetection, FloatValues) {
    const std::array<float, 4> v{1700.0F, 4000.0F, 10000.0F, 9000.0F};
    PipelineSettings s{};
    s.geometry.cic_correction = false;
    const Detection d = batdeck::crossing_detection<float>(v, 2, 7, 6000.0F, s);
    EXPECT_EQ(d.index, 9);
    EXPECT_EQ(d.amplitude, 10000.0F);
    EXPECT_FLOAT_EQ(d.refined_index, 8.0F + 2000.0F / 6000.0F);
    EXPECT_NEAR(static_cast<double>(d.distance_m), 9.0 * 0.01372, 1e-6);
}

}  // namespace

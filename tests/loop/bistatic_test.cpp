// SPDX-License-Identifier: Apache-2.0
// Pitch-catch echoes as ranges: the ellipse geometry on known cases, and every refusal.

#include <batdeck/hal/bistatic.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

namespace {

using batdeck::control::RangeMeasurement;
using batdeck::hal::BistaticGeometry;
using batdeck::hal::BistaticSettings;
using batdeck::hal::BistaticStatus;
using batdeck::hal::PitchCatchEcho;
using batdeck::hal::SensorMount;

constexpr float kDeg = 0.0174532925F;

// the geometry must be constinit-able (the Crazyflie runs no global constructors)
constinit BistaticGeometry<4> g_static_geometry;

// a sensor `radius_m` from the deck's centre along its axis
SensorMount on_deck(float yaw_deg, float radius_m) {
    return {yaw_deg, radius_m * std::cos(yaw_deg * kDeg), radius_m * std::sin(yaw_deg * kDeg),
            50000.0F};
}

PitchCatchEcho heard(std::uint8_t tx, std::uint8_t rx, float half_path_m) {
    PitchCatchEcho e;
    e.transmitter = tx;
    e.listener = rx;
    e.heard = RangeMeasurement::obstacle_at(half_path_m);
    e.listen_us = 1'000'000;
    e.transmit_us = 1'000'000;
    return e;
}

float dist(float ax, float ay, float bx, float by) { return std::hypot(ax - bx, ay - by); }

TEST(Bistatic, AWallAheadSeenByTheFrontLeftAndFrontRightPair) {
    // front-left (+30°) transmits, front-right (-30°) listens, 2 cm from the centre; a wall
    // 1.2 m ahead reflects specularly: the path is T -> wall -> L, i.e. T to L's mirror image
    constexpr float r = 0.02F;
    constexpr float wall_x = 1.2F;
    SensorMount m[4] = {on_deck(30.0F, r), on_deck(-30.0F, r)};
    BistaticGeometry<4> g;
    ASSERT_EQ(g.configure(m, 2), BistaticStatus::ok);
    ASSERT_TRUE(g.fusable(0, 1) && g.fusable(1, 0));
    EXPECT_NEAR(g.bearing_deg(0, 1), 0.0F, 1e-4F);
    EXPECT_NEAR(g.baseline_m(0, 1), 2.0F * r * std::sin(30.0F * kDeg), 1e-6F);
    const float path = dist(m[0].x_m, m[0].y_m, 2.0F * wall_x - m[1].x_m, m[1].y_m);
    const auto b = g(heard(0, 1, 0.5F * path));
    ASSERT_EQ(b.status, BistaticStatus::ok);
    ASSERT_EQ(b.range.kind, RangeMeasurement::Kind::obstacle);
    EXPECT_NEAR(b.bearing_deg, 0.0F, 1e-4F);
    // from the baseline's midpoint (x = r cos 30°) to the wall
    EXPECT_NEAR(b.range.distance_m, wall_x - r * std::cos(30.0F * kDeg), 2e-5F);
    // the half path itself would be wrong by the baseline: the conversion matters at short range
    const float close_wall = 0.15F;
    const float close_path = dist(m[0].x_m, m[0].y_m, 2.0F * close_wall - m[1].x_m, m[1].y_m);
    const auto c = g(heard(1, 0, 0.5F * close_path));
    ASSERT_TRUE(c.ok());
    EXPECT_NEAR(c.range.distance_m, close_wall - r * std::cos(30.0F * kDeg), 2e-5F);
    EXPECT_GT(0.5F * close_path - c.range.distance_m, 1e-4F);
}

TEST(Bistatic, SensorsAtTheCentreSeeACircle) {
    SensorMount m[4] = {{0.0F, 0.0F, 0.0F, 50000.0F}, {90.0F, 0.0F, 0.0F, 50000.0F}};
    BistaticGeometry<4> g;
    ASSERT_EQ(g.configure(m, 2), BistaticStatus::ok);
    EXPECT_NEAR(g.bearing_deg(0, 1), 45.0F, 1e-4F);
    EXPECT_NEAR(g.bearing_deg(1, 0), 45.0F, 1e-4F);
    const auto b = g(heard(0, 1, 0.73F));
    ASSERT_TRUE(b.ok());
    EXPECT_FLOAT_EQ(b.range.distance_m, 0.73F);
}

TEST(Bistatic, AReflectorOnTheBisectorOfAnAsymmetricPair) {
    // two sensors anywhere, yaws 10° and 70° (bisector 40°), a point reflector 0.8 m out
    // along the bisector from the baseline's midpoint: the range is that distance
    SensorMount m[4] = {{10.0F, 0.02F, 0.01F, 50000.0F}, {70.0F, -0.01F, 0.03F, 50000.0F}};
    BistaticGeometry<4> g;
    ASSERT_EQ(g.configure(m, 2), BistaticStatus::ok);
    EXPECT_NEAR(g.bearing_deg(0, 1), 40.0F, 1e-4F);
    const float mx = 0.5F * (m[0].x_m + m[1].x_m);
    const float my = 0.5F * (m[0].y_m + m[1].y_m);
    const float px = mx + 0.8F * std::cos(40.0F * kDeg);
    const float py = my + 0.8F * std::sin(40.0F * kDeg);
    const float path = dist(px, py, m[0].x_m, m[0].y_m) + dist(px, py, m[1].x_m, m[1].y_m);
    const auto b = g(heard(0, 1, 0.5F * path));
    ASSERT_TRUE(b.ok());
    EXPECT_NEAR(b.range.distance_m, 0.8F, 2e-5F);
}

TEST(Bistatic, TheVertexOfTheEllipseAlongTheBaseline) {
    // both looking forward, one behind the other: the bisector runs along the baseline, the
    // reflector sits at the ellipse's vertex, a (half the path) from the centre
    SensorMount m[4] = {{0.0F, 0.05F, 0.0F, 50000.0F}, {0.0F, -0.05F, 0.0F, 50000.0F}};
    BistaticGeometry<4> g;
    ASSERT_EQ(g.configure(m, 2), BistaticStatus::ok);
    const auto b = g(heard(1, 0, 0.5F));
    ASSERT_TRUE(b.ok());
    EXPECT_NEAR(b.range.distance_m, 0.5F, 1e-5F);
    // side by side instead: the co-vertex, sqrt(a^2 - f^2)
    SensorMount side[4] = {{0.0F, 0.0F, 0.05F, 50000.0F}, {0.0F, 0.0F, -0.05F, 50000.0F}};
    ASSERT_EQ(g.configure(side, 2), BistaticStatus::ok);
    const auto c = g(heard(0, 1, 0.5F));
    ASSERT_TRUE(c.ok());
    EXPECT_NEAR(c.range.distance_m, std::sqrt(0.25F - 0.0025F), 1e-5F);
}

TEST(Bistatic, NothingHeardIsFreeAtTheBisector) {
    SensorMount m[4] = {on_deck(0.0F, 0.02F), on_deck(90.0F, 0.02F)};
    BistaticGeometry<4> g;
    ASSERT_EQ(g.configure(m, 2), BistaticStatus::ok);
    PitchCatchEcho e = heard(0, 1, 0.0F);
    e.heard = RangeMeasurement::free_range();
    const auto b = g(e);
    ASSERT_TRUE(b.ok());
    EXPECT_EQ(b.range.kind, RangeMeasurement::Kind::free);
    EXPECT_NEAR(b.bearing_deg, 45.0F, 1e-4F);
}

TEST(Bistatic, RefusesWhatCannotBeFused) {
    // front, left, back: front and back have no overlap
    SensorMount m[4] = {on_deck(0.0F, 0.02F), on_deck(90.0F, 0.02F), on_deck(180.0F, 0.02F)};
    BistaticGeometry<4> g;
    EXPECT_EQ(g(heard(0, 1, 1.0F)).status, BistaticStatus::not_configured);
    EXPECT_EQ(g.configure(m, 0), BistaticStatus::bad_count);
    EXPECT_EQ(g.configure(m, 5), BistaticStatus::bad_count);
    BistaticSettings bad;
    bad.max_separation_deg = 180.0F;
    EXPECT_EQ(g.configure(m, 3, bad), BistaticStatus::bad_settings);
    bad = BistaticSettings{};
    bad.min_excess_m = NAN;
    EXPECT_EQ(g.configure(m, 3, bad), BistaticStatus::bad_settings);
    SensorMount nan_mount[4] = {on_deck(0.0F, 0.02F), {NAN, 0.0F, 0.0F, 50000.0F}};
    EXPECT_EQ(g.configure(nan_mount, 2), BistaticStatus::bad_mount);
    EXPECT_EQ(g.sensor_count(), 0U);
    EXPECT_EQ(g(heard(0, 1, 1.0F)).status, BistaticStatus::not_configured);

    ASSERT_EQ(g.configure(m, 3), BistaticStatus::ok);
    EXPECT_TRUE(g(heard(0, 1, 1.0F)).ok());
    EXPECT_EQ(g(heard(0, 0, 1.0F)).status, BistaticStatus::bad_pair);
    EXPECT_EQ(g(heard(0, 3, 1.0F)).status, BistaticStatus::bad_pair);  // not configured
    EXPECT_EQ(g(heard(0, 2, 1.0F)).status, BistaticStatus::no_overlap);
    EXPECT_FALSE(g.fusable(0, 2));
    BistaticSettings narrow;
    narrow.max_separation_deg = 60.0F;
    ASSERT_EQ(g.configure(m, 3, narrow), BistaticStatus::ok);
    EXPECT_EQ(g(heard(0, 1, 1.0F)).status, BistaticStatus::no_overlap);
    ASSERT_EQ(g.configure(m, 3), BistaticStatus::ok);

    // a path no longer than the baseline (+ 1 cm): the direct path, or nothing real
    const float half_baseline = 0.5F * g.baseline_m(0, 1);
    EXPECT_EQ(g(heard(0, 1, half_baseline)).status, BistaticStatus::inside_baseline);
    EXPECT_EQ(g(heard(0, 1, half_baseline + 0.004F)).status, BistaticStatus::inside_baseline);
    EXPECT_TRUE(g(heard(0, 1, half_baseline + 0.006F)).ok());

    PitchCatchEcho e = heard(0, 1, 1.0F);
    e.stale = true;
    EXPECT_EQ(g(e).status, BistaticStatus::stale);
    e = heard(0, 1, 1.0F);
    e.pinged = false;
    EXPECT_EQ(g(e).status, BistaticStatus::no_ping);
    e = heard(0, 1, 1.0F);
    e.heard = RangeMeasurement::missing();
    EXPECT_EQ(g(e).status, BistaticStatus::no_reading);
    e = heard(0, 1, NAN);
    EXPECT_EQ(g(e).status, BistaticStatus::no_reading);
    e = heard(0, 1, 1.0F);
    e.listen_us += 200;  // the limit
    EXPECT_TRUE(g(e).ok());
    e.listen_us += 1;
    EXPECT_EQ(g(e).status, BistaticStatus::out_of_sync);
    e = heard(0, 1, 1.0F);
    e.transmit_us += 5000;  // the listener started before the ping
    const auto late = g(e);
    EXPECT_EQ(late.status, BistaticStatus::out_of_sync);
    EXPECT_EQ(late.range.kind, RangeMeasurement::Kind::no_data);
    EXPECT_NEAR(late.bearing_deg, 45.0F, 1e-4F);
    for (auto s : {BistaticStatus::ok, BistaticStatus::no_overlap, BistaticStatus::inside_baseline,
                   BistaticStatus::out_of_sync}) {
        EXPECT_STRNE(batdeck::hal::to_string(s), "unknown");
    }
}

}  // namespace

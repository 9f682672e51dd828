// SPDX-License-Identifier: Apache-2.0
// The obstacle picture: fusion of ultrasound and ToF ranges per bearing, ages and trust.

#include <batdeck/control/obstacle_picture.hpp>
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>

namespace {

using batdeck::control::ObstaclePicture;
using batdeck::control::PictureStatus;
using batdeck::control::RangeMeasurement;
using batdeck::control::RangeSensorKind;
using batdeck::control::RangeSource;
using batdeck::control::SectorRange;
using batdeck::control::Trust;
using Kind = RangeMeasurement::Kind;

constexpr std::uint64_t t0 = 5'000'000;

// ultrasound front, ToF front, ToF left, ToF right
ObstaclePicture<4> front_pair() {
    const RangeSource s[4] = {{0.0F, RangeSensorKind::ultrasound, 0.1F},
                              {0.0F, RangeSensorKind::tof, 0.1F},
                              {90.0F, RangeSensorKind::tof, 0.1F},
                              {-90.0F, RangeSensorKind::tof, 0.1F}};
    ObstaclePicture<4> p;
    EXPECT_EQ(p.configure(s, 4), PictureStatus::ok);
    return p;
}

TEST(ObstaclePicture, TofNoReturnDoesNotEraseAnUltrasoundEcho) {
    ObstaclePicture<4> p = front_pair();
    p.update(0, RangeMeasurement::obstacle_at(0.6F), t0);
    p.update(1, RangeMeasurement::free_range(), t0 + 1000);
    const auto f = p.sector(0.0F, 30.0F, t0 + 2000);
    ASSERT_EQ(f.range.kind, Kind::obstacle);
    EXPECT_FLOAT_EQ(f.range.distance_m, 0.6F);
    EXPECT_EQ(f.source, 0U);
    EXPECT_EQ(f.fresh_sources, 2U);
}

TEST(ObstaclePicture, TofFarReturnThroughGlassDoesNotEraseAnUltrasoundEcho) {
    ObstaclePicture<4> p = front_pair();
    p.update(0, RangeMeasurement::obstacle_at(0.5F), t0);        // the glass door
    p.update(1, RangeMeasurement::obstacle_at(3.2F), t0 + 100);  // the wall behind it
    const auto f = p.sector(0.0F, 30.0F, t0 + 200);
    EXPECT_FLOAT_EQ(f.range.distance_m, 0.5F);
}

TEST(ObstaclePicture, UltrasoundMissOnASoftObstacleDoesNotEraseATofReturn) {
    ObstaclePicture<4> p = front_pair();
    p.update(1, RangeMeasurement::obstacle_at(0.7F), t0);  // the chair, seen by the laser
    p.update(0, RangeMeasurement::free_range(), t0 + 10);  // the upholstery swallowed the ping
    const auto f = p.sector(0.0F, 30.0F, t0 + 20);
    ASSERT_EQ(f.range.kind, Kind::obstacle);
    EXPECT_FLOAT_EQ(f.range.distance_m, 0.7F);
    EXPECT_EQ(f.source, 1U);
}

TEST(ObstaclePicture, FreeOnlyWhenEveryFreshSourceIsFree) {
    ObstaclePicture<4> p = front_pair();
    EXPECT_EQ(p.sector(0.0F, 30.0F, t0).range.kind, Kind::no_data);  // nothing measured
    p.update(0, RangeMeasurement::free_range(), t0);
    p.update(1, RangeMeasurement::free_range(), t0);
    EXPECT_EQ(p.sector(0.0F, 30.0F, t0).range.kind, Kind::free);
    // the side sensors are not in the forward sector
    p.update(2, RangeMeasurement::obstacle_at(0.2F), t0);
    EXPECT_EQ(p.sector(0.0F, 30.0F, t0).range.kind, Kind::free);
    EXPECT_FLOAT_EQ(p.sector(90.0F, 45.0F, t0).range.distance_m, 0.2F);
    EXPECT_FLOAT_EQ(p.sector(90.0F, 45.0F, t0).clearance_m(4.6F), 0.2F);
    EXPECT_FLOAT_EQ(p.sector(0.0F, 30.0F, t0).clearance_m(4.6F), 4.6F);
    EXPECT_FLOAT_EQ(p.sector(-90.0F, 45.0F, t0).clearance_m(4.6F), 0.0F);
}

TEST(ObstaclePicture, StaleDataExpires) {
    ObstaclePicture<4> p = front_pair();
    p.update(0, RangeMeasurement::obstacle_at(0.6F), t0);
    p.update(1, RangeMeasurement::obstacle_at(1.5F), t0 + 60'000);
    EXPECT_FLOAT_EQ(p.sector(0.0F, 30.0F, t0 + 100'000).range.distance_m, 0.6F);
    EXPECT_NEAR(p.age_s(0, t0 + 100'000), 0.1F, 1e-6F);
    // 0.101 s after the ultrasound reading it expires; the ToF's is still fresh
    EXPECT_FLOAT_EQ(p.sector(0.0F, 30.0F, t0 + 101'000).range.distance_m, 1.5F);
    EXPECT_EQ(p.sector(0.0F, 30.0F, t0 + 170'000).range.kind, Kind::no_data);
}

TEST(ObstaclePicture, FailuresDropAReadingAndUnconfirmedKeepsThePrevious) {
    ObstaclePicture<4> p = front_pair();
    p.update(0, RangeMeasurement::obstacle_at(0.9F), t0);
    p.update(0, RangeMeasurement::obstacle_at(0.3F), t0 + 30'000, Trust::unconfirmed);
    EXPECT_FLOAT_EQ(p.sector(0.0F, 10.0F, t0 + 30'000).range.distance_m, 0.9F);
    EXPECT_EQ(p.reading(0).timestamp_us, t0);
    p.update(0, RangeMeasurement::missing(), t0 + 60'000);
    EXPECT_EQ(p.sector(0.0F, 10.0F, t0 + 60'000).range.kind, Kind::no_data);
    p.update(0, RangeMeasurement::obstacle_at(0.8F), t0 + 90'000);
    EXPECT_TRUE(p.fresh(0, t0 + 90'000));
    for (const float bad :
         {std::numeric_limits<float>::quiet_NaN(), -1.0F, std::numeric_limits<float>::infinity()}) {
        p.update(0, RangeMeasurement::obstacle_at(bad), t0 + 120'000);
        EXPECT_FALSE(p.fresh(0, t0 + 120'000)) << bad;
        p.update(0, RangeMeasurement::obstacle_at(0.8F), t0 + 130'000);
    }
    p.update(0, RangeMeasurement::obstacle_at(0.8F), t0, Trust::none);
    EXPECT_FALSE(p.fresh(0, t0));
    p.update(9, RangeMeasurement::obstacle_at(0.1F), t0);  // out of range: ignored
    EXPECT_EQ(p.source_count(), 4U);
}

TEST(ObstaclePicture, WithoutMemoryAReadingStaysAtItsSensorsBearing) {
    ObstaclePicture<4> p = front_pair();
    EXPECT_FLOAT_EQ(p.memory_hold_s(), 0.0F);
    p.set_pose(0.0F, 0.0F, 0.0F);
    p.update(0, RangeMeasurement::free_range(), t0);
    p.update(2, RangeMeasurement::obstacle_at(0.6F), t0);  // left
    p.set_pose(0.0F, 0.0F, 90.0F);                         // turned toward it
    p.update(0, RangeMeasurement::free_range(), t0 + 30'000);
    EXPECT_EQ(p.sector(0.0F, 35.0F, t0 + 30'000).range.kind, Kind::free);
}

TEST(ObstaclePicture, MemoryKeepsWhatASideSensorSawWhenTheDroneTurnsTowardIt) {
    ObstaclePicture<4> p = front_pair();
    ASSERT_EQ(p.set_memory_hold(1.5F), PictureStatus::ok);
    p.set_pose(1.0F, 2.0F, 0.0F);
    p.update(0, RangeMeasurement::free_range(), t0);
    p.update(2, RangeMeasurement::obstacle_at(0.6F), t0);  // left: the point (1.0, 2.6)
    EXPECT_EQ(p.sector(0.0F, 35.0F, t0).range.kind, Kind::free);
    p.set_pose(1.0F, 2.0F, 80.0F);  // turned 80° left: the point 10° left of the nose
    p.update(0, RangeMeasurement::free_range(), t0 + 300'000);  // the glancing edge: no echo
    p.update(2, RangeMeasurement::free_range(), t0 + 300'000);
    SectorRange f = p.sector(0.0F, 35.0F, t0 + 300'000);
    ASSERT_EQ(f.range.kind, Kind::obstacle);
    EXPECT_NEAR(f.range.distance_m, 0.6F, 1e-5F);
    EXPECT_EQ(f.source, 2U);
    // sectors with the front sensors in them: the point counts only where it now lies
    EXPECT_EQ(p.sector(10.0F, 12.0F, t0 + 300'000).range.kind, Kind::obstacle);
    EXPECT_EQ(p.sector(-10.0F, 12.0F, t0 + 300'000).range.kind, Kind::free);
    // flying toward it: closer; a fresh closer reading wins
    p.set_pose(1.0F, 2.2F, 90.0F);
    p.update(0, RangeMeasurement::free_range(), t0 + 600'000);
    EXPECT_NEAR(p.sector(0.0F, 35.0F, t0 + 600'000).range.distance_m, 0.4F, 1e-5F);
    p.update(0, RangeMeasurement::obstacle_at(0.3F), t0 + 630'000);
    EXPECT_FLOAT_EQ(p.sector(0.0F, 35.0F, t0 + 630'000).range.distance_m, 0.3F);
    // the hold runs out
    p.update(0, RangeMeasurement::free_range(), t0 + 1'600'000);
    p.update(1, RangeMeasurement::free_range(), t0 + 1'600'000);
    EXPECT_EQ(p.sector(0.0F, 35.0F, t0 + 1'600'000).range.kind, Kind::obstacle);  // 0.3 m point
    p.update(0, RangeMeasurement::free_range(), t0 + 2'200'000);
    p.update(1, RangeMeasurement::free_range(), t0 + 2'200'000);
    EXPECT_EQ(p.sector(0.0F, 35.0F, t0 + 2'200'000).range.kind, Kind::free);
}

TEST(ObstaclePicture, MemoryNeverMakesASectorKnownOrFree) {
    ObstaclePicture<4> p = front_pair();
    ASSERT_EQ(p.set_memory_hold(2.0F), PictureStatus::ok);
    p.set_pose(0.0F, 0.0F, 0.0F);
    p.update(0, RangeMeasurement::obstacle_at(1.0F), t0);
    p.update(0, RangeMeasurement::missing(), t0 + 30'000);  // the sensor fails
    // the remembered obstacle ahead does not stand in for fresh data (no forward motion)
    EXPECT_EQ(p.sector(0.0F, 35.0F, t0 + 30'000).range.kind, Kind::no_data);
    p.update(1, RangeMeasurement::free_range(), t0 + 40'000);  // the ToF: free
    const SectorRange f = p.sector(0.0F, 35.0F, t0 + 40'000);
    ASSERT_EQ(f.range.kind, Kind::obstacle);  // the miss does not erase it
    EXPECT_FLOAT_EQ(f.range.distance_m, 1.0F);
    EXPECT_EQ(f.fresh_sources, 1U);
    // no pose, no memory
    ObstaclePicture<4> q = front_pair();
    ASSERT_EQ(q.set_memory_hold(2.0F), PictureStatus::ok);
    q.update(0, RangeMeasurement::obstacle_at(1.0F), t0);
    q.update(0, RangeMeasurement::free_range(), t0 + 30'000);
    EXPECT_EQ(q.sector(0.0F, 35.0F, t0 + 30'000).range.kind, Kind::free);
}

TEST(ObstaclePicture, MemoryKeepsTheClosestOfEachInterval) {
    ObstaclePicture<4> p = front_pair();
    ASSERT_EQ(p.set_memory_hold(1.2F), PictureStatus::ok);  // 4 intervals of 0.3 s
    p.set_pose(0.0F, 0.0F, 0.0F);
    p.update(2, RangeMeasurement::obstacle_at(0.5F), t0);
    p.update(2, RangeMeasurement::obstacle_at(0.9F), t0 + 100'000);  // farther: not kept
    p.set_pose(0.0F, 0.0F, 90.0F);
    p.update(0, RangeMeasurement::free_range(), t0 + 200'000);
    EXPECT_NEAR(p.sector(0.0F, 35.0F, t0 + 200'000).range.distance_m, 0.5F, 1e-5F);
    // more readings than points: the oldest go
    for (int k = 1; k <= 5; ++k) {
        p.set_pose(0.0F, 0.0F, 0.0F);
        p.update(2, RangeMeasurement::obstacle_at(2.0F),
                 t0 + static_cast<std::uint64_t>(k) * 310'000);
    }
    p.set_pose(0.0F, 0.0F, 90.0F);
    p.update(0, RangeMeasurement::free_range(), t0 + 1'600'000);
    EXPECT_NEAR(p.sector(0.0F, 35.0F, t0 + 1'600'000).range.distance_m, 2.0F, 1e-5F);
}

TEST(ObstaclePicture, BadMemorySettingsAreRefused) {
    ObstaclePicture<4> p = front_pair();
    for (const float bad : {-0.1F, 10.5F, std::numeric_limits<float>::quiet_NaN(),
                            std::numeric_limits<float>::infinity()}) {
        EXPECT_EQ(p.set_memory_hold(bad), PictureStatus::bad_age) << bad;
    }
    EXPECT_FLOAT_EQ(p.memory_hold_s(), 0.0F);
    ASSERT_EQ(p.set_memory_hold(1.0F), PictureStatus::ok);
    // a pose that is not finite is ignored: the previous one stays
    p.set_pose(0.0F, 0.0F, 0.0F);
    p.set_pose(std::numeric_limits<float>::quiet_NaN(), 0.0F, 0.0F);
    p.update(2, RangeMeasurement::obstacle_at(0.5F), t0);
    p.set_pose(0.0F, 0.0F, std::numeric_limits<float>::infinity());
    p.set_pose(0.0F, 0.0F, 90.0F);
    p.update(0, RangeMeasurement::free_range(), t0 + 30'000);
    EXPECT_NEAR(p.sector(0.0F, 35.0F, t0 + 30'000).range.distance_m, 0.5F, 1e-5F);
}

TEST(ObstaclePicture, BadConfigurationIsNamed) {
    ObstaclePicture<2> p;
    RangeSource s[2] = {{0.0F, RangeSensorKind::ultrasound, 0.1F}, {}};
    EXPECT_EQ(p.configure(s, 0), PictureStatus::bad_count);
    EXPECT_EQ(p.configure(s, 3), PictureStatus::bad_count);
    s[1].max_age_s = 0.0F;
    EXPECT_EQ(p.configure(s, 2), PictureStatus::bad_age);
    s[1].max_age_s = 0.1F;
    s[1].bearing_deg = std::numeric_limits<float>::quiet_NaN();
    EXPECT_EQ(p.configure(s, 2), PictureStatus::bad_bearing);
    EXPECT_STRNE(to_string(PictureStatus::bad_age), "unknown");
    static constinit ObstaclePicture<4> global{};
    EXPECT_EQ(global.source_count(), 0U);
}

}  // namespace

namespace {

// A pitch-catch pair (front transmits, left listens: bisector 45°) is one more source, fused by
// the same rules as the others: a ToF "no return" does not erase its echo, its "free" does not
// erase another's obstacle, it expires with its own max age, and a failed listen drops it.
TEST(ObstaclePicture, ABistaticSourceIsFusedByTheSameRules) {
    const RangeSource s[4] = {{0.0F, RangeSensorKind::ultrasound, 0.1F},
                              {45.0F, RangeSensorKind::bistatic, 0.3F},
                              {45.0F, RangeSensorKind::tof, 0.1F},
                              {90.0F, RangeSensorKind::ultrasound, 0.1F}};
    ObstaclePicture<4> p;
    ASSERT_EQ(p.configure(s, 4), PictureStatus::ok);
    EXPECT_EQ(p.source(1).kind, RangeSensorKind::bistatic);
    p.update(1, RangeMeasurement::obstacle_at(0.45F), t0);
    p.update(2, RangeMeasurement::free_range(), t0 + 100);  // the laser through glass
    auto d = p.sector(45.0F, 10.0F, t0 + 200);
    ASSERT_EQ(d.range.kind, Kind::obstacle);
    EXPECT_FLOAT_EQ(d.range.distance_m, 0.45F);
    EXPECT_EQ(d.source, 1U);
    EXPECT_EQ(d.fresh_sources, 2U);
    // the front sensor sees a chair at 0.7 m; the pair, now hearing nothing, cannot erase it
    p.update(0, RangeMeasurement::obstacle_at(0.7F), t0 + 1000);
    p.update(1, RangeMeasurement::free_range(), t0 + 1000);
    d = p.sector(20.0F, 30.0F, t0 + 2000);
    ASSERT_EQ(d.range.kind, Kind::obstacle);
    EXPECT_FLOAT_EQ(d.range.distance_m, 0.7F);
    EXPECT_EQ(d.source, 0U);
    // the pair's own max age (0.3 s): still fresh at 0.25 s, gone at 0.35 s
    p.update(1, RangeMeasurement::obstacle_at(0.5F), t0 + 10'000);
    EXPECT_TRUE(p.fresh(1, t0 + 260'000));
    EXPECT_FALSE(p.fresh(1, t0 + 360'000));
    EXPECT_EQ(p.sector(45.0F, 10.0F, t0 + 360'000).range.kind, Kind::no_data);
    // unconfirmed keeps the previous trusted reading; a refused echo (fail) drops it at once
    p.update(1, RangeMeasurement::obstacle_at(0.5F), t0 + 400'000);
    p.update(1, RangeMeasurement::obstacle_at(0.2F), t0 + 430'000, Trust::unconfirmed);
    EXPECT_FLOAT_EQ(p.reading(1).distance_m, 0.5F);
    p.fail(1, t0 + 460'000);
    EXPECT_FALSE(p.fresh(1, t0 + 460'000));
    EXPECT_EQ(p.sector(45.0F, 10.0F, t0 + 460'000).range.kind, Kind::no_data);
}

}  // namespace

// SPDX-License-Identifier: Apache-2.0
// Flights with several sensors: configurations, cross-talk in the echo model, and the
// single-sensor flight of the new path being the old one bit for bit.

#include <batdeck/sim/experiments.hpp>
#include <batdeck/sim/office.hpp>
#include <batdeck/sim/simulator.hpp>
#include <batdeck/sim/spatial.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace {

using batdeck::sim::EchoModel;
using batdeck::sim::FlightOptions;
using batdeck::sim::SensorKind;
using batdeck::sim::SensorPose;
using batdeck::sim::SensorSetup;

SensorSetup setup(const std::string& spec) {
    std::string error;
    const auto s = batdeck::sim::parse_sensor_setup(spec, error);
    EXPECT_TRUE(s.has_value()) << error;
    return s.value_or(SensorSetup{});
}

TEST(SensorSetup, NamedConfigurationsAndLists) {
    EXPECT_EQ(setup("us-front").count(SensorKind::ultrasound), 1U);
    const SensorSetup mr = setup("us-front+multiranger");
    EXPECT_EQ(mr.count(SensorKind::ultrasound), 1U);
    EXPECT_EQ(mr.count(SensorKind::tof), 4U);
    EXPECT_TRUE(mr.multiranger);
    EXPECT_EQ(setup("us-x4").count(SensorKind::ultrasound), 4U);
    const SensorSetup x2 = setup("us-x2+tof");
    EXPECT_EQ(x2.count(SensorKind::ultrasound), 2U);
    EXPECT_EQ(x2.count(SensorKind::tof), 1U);
    const SensorSetup list = setup("us@10,tof@-45.5:all/1000");
    EXPECT_EQ(list.trigger_spacing_us, 1000U);
    ASSERT_EQ(list.mounts.size(), 2U);
    EXPECT_DOUBLE_EQ(list.mounts[1].yaw_deg, -45.5);
    EXPECT_EQ(list.schedule, batdeck::hal::ScheduleMode::all_together);
    std::string error;
    EXPECT_FALSE(batdeck::sim::parse_sensor_setup("us-x9", error));
    EXPECT_NE(error.find("unknown sensor configuration"), std::string::npos);
    EXPECT_FALSE(batdeck::sim::parse_sensor_setup("us@north", error));
    EXPECT_NE(error.find("yaw"), std::string::npos);
    EXPECT_FALSE(batdeck::sim::parse_sensor_setup("us@0,us@1,us@2,us@3,us@4", error));
    EXPECT_FALSE(batdeck::sim::parse_sensor_setup("us-x4:sometimes", error));
    EXPECT_FALSE(batdeck::sim::parse_sensor_setup("us-x4:all/-5", error));
}

TEST(Crosstalk, ASideSensorsPingReachesTheFrontSensorOffAWall) {
    // a wall 0.6 m to the left: the left sensor's ping comes back to the front sensor
    // through its -10 dB side lobe, far stronger than the front sensor's own echo of it
    const batdeck::sim::Scene scene = batdeck::sim::wall_scene(0.6, 90.0, "concrete");
    EchoModel model;
    SensorPose front;  // looking along +x at the wall... turn the wall to the left instead
    front.yaw = -std::numbers::pi / 2.0;
    SensorPose left = front;
    left.yaw = 0.0;
    left.position.y() += 0.02;
    std::vector<batdeck::sim::Echo> own;
    std::vector<batdeck::sim::Echo> foreign;
    model.echoes(scene, front, own);
    model.crosstalk_echoes(scene, left, front, 0.0, foreign);
    const auto strongest_wall = [](const std::vector<batdeck::sim::Echo>& e) {
        double a = 0.0;
        for (const auto& x : e) {
            if (x.obstacle == 0 && !x.multipath) { a = std::max(a, std::abs(x.amplitude)); }
        }
        return a;
    };
    EXPECT_GT(strongest_wall(foreign), 2.5 * strongest_wall(own));
    // a later transmitter's paths arrive later by its delay
    std::vector<batdeck::sim::Echo> late;
    model.crosstalk_echoes(scene, left, front, 1e-3, late);
    ASSERT_EQ(late.size(), foreign.size());
    for (std::size_t i = 0; i < late.size(); ++i) {
        EXPECT_NEAR(late[i].delay_samples - foreign[i].delay_samples,
                    1e-3 / model.sample_period_s(), 1e-9);
    }
    // the direct path across the deck is there, and lands inside the ringdown mask in sync
    bool direct = false;
    for (const auto& x : foreign) {
        if (x.obstacle == EchoModel::direct_path) {
            direct = true;
            EXPECT_LT(x.delay_samples, 20.0);
        }
    }
    EXPECT_TRUE(direct);
}

TEST(Crosstalk, MonostaticEchoesAreUnchanged) {
    // crosstalk_echoes of a sensor with itself at the same spot = its own echoes (no direct)
    const batdeck::sim::Scene scene = batdeck::sim::office_scene();
    EchoModel model;
    SensorPose p;
    p.position = {2.0, 2.0, 0.7};
    p.yaw = 0.7;
    std::vector<batdeck::sim::Echo> own;
    std::vector<batdeck::sim::Echo> self;
    model.echoes(scene, p, own);
    model.crosstalk_echoes(scene, p, p, 0.0, self);
    ASSERT_EQ(own.size(), self.size());
    for (std::size_t i = 0; i < own.size(); ++i) {
        EXPECT_EQ(own[i].amplitude, self[i].amplitude);
        EXPECT_EQ(own[i].delay_samples, self[i].delay_samples);
    }
}

class OneSensorSetup : public ::testing::TestWithParam<SensorKind> {};

TEST_P(OneSensorSetup, FliesTheOldFlightBitForBit) {
    const batdeck::sim::Scene scene = batdeck::sim::office_scene();
    SensorSetup s = setup(GetParam() == SensorKind::tof ? "tof-front" : "us-front");
    s.deck_radius_m = 0.0;
    for (const std::uint64_t seed : {3U, 8U}) {
        FlightOptions o;
        o.sensor = GetParam();
        o.seed = seed;
        o.max_time_s = 25.0;
        const batdeck::sim::FlightResult a = batdeck::sim::fly(scene, o);
        const batdeck::sim::SpatialResult b = batdeck::sim::fly_setup(scene, o, s);
        EXPECT_EQ(a.time_s, b.flight.time_s) << seed;
        EXPECT_EQ(a.distance_m, b.flight.distance_m) << seed;
        EXPECT_EQ(a.cause, b.flight.cause) << seed;
        EXPECT_EQ(a.detections, b.flight.detections) << seed;
        EXPECT_EQ(a.truth.phantoms, b.flight.truth.phantoms) << seed;
        ASSERT_EQ(a.path.size(), b.flight.path.size());
        EXPECT_EQ(a.path.back().x, b.flight.path.back().x);
    }
}

INSTANTIATE_TEST_SUITE_P(Sensors, OneSensorSetup,
                         ::testing::Values(SensorKind::ultrasound, SensorKind::tof));

TEST(SpatialFlight, FourSensorsFlyWithTheComputedSchedule) {
    const batdeck::sim::Scene scene = batdeck::sim::office_scene();
    FlightOptions o;
    o.seed = 5;
    o.max_time_s = 15.0;
    const batdeck::sim::SpatialResult r = batdeck::sim::fly_setup(scene, o, setup("us-x4"));
    EXPECT_EQ(r.slots, 2U);
    EXPECT_GT(r.crosstalk.measurements, 600U);  // ~2 sensors x 450 periods after the hover
    EXPECT_EQ(r.crosstalk.exposed, r.crosstalk.measurements);
    EXPECT_GT(r.flight.distance_m, 1.0);
}

}  // namespace

namespace {

TEST(FlightModel, TiltLimitCapsTheAcceleration) {
    // a step to 1.15 m/s: the 0.2 s lag asks 5.75 m/s^2; a 20° tilt allows g tan 20° = 3.57
    for (const double tilt : {0.0, 20.0}) {
        batdeck::sim::DroneParams p;
        p.drift_sigma_mps = 0.0;
        p.max_tilt_deg = tilt;
        batdeck::sim::FlightModel m(p, 0.7, batdeck::sim::Rng(1));
        batdeck::control::Setpoint sp;
        sp.forward_mps = 1.15F;
        for (int k = 0; k < 20; ++k) { m.advance(sp, 0.005); }  // 0.1 s
        const double v = m.state().tracked.norm();
        if (tilt > 0.0) {
            EXPECT_NEAR(v, 9.81 * std::tan(20.0 * std::numbers::pi / 180.0) * 0.1, 1e-6);
        } else {
            EXPECT_GT(v, 0.45);  // 1.15 (1 - e^-0.5)
        }
    }
}

}  // namespace

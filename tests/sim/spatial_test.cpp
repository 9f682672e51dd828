// SPDX-License-Identifier: Apache-2.0
// Flights with several sensors: configurations, cross-talk in the echo model, and the
// single-sensor flight of the new path being the old one bit for bit.

#include <batdeck/batdeck.hpp>
#include <batdeck/control/direction_controller.hpp>
#include <batdeck/hal/sensor_array.hpp>
#include <batdeck/sim/experiments.hpp>
#include <batdeck/sim/office.hpp>
#include <batdeck/sim/sim_port.hpp>
#include <batdeck/sim/simulator.hpp>
#include <batdeck/sim/spatial.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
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

TEST(SensorSetup, ThePicturesMemoryIsOnWithSeveralSensorsOnly) {
    // one sensor: the paper's flight (no memory); several: the default hold; or as set
    EXPECT_DOUBLE_EQ(setup("us-front").memory_hold(), 0.0);
    EXPECT_DOUBLE_EQ(setup("tof-front").memory_hold(), 0.0);
    EXPECT_DOUBLE_EQ(setup("us-x4").memory_hold(), SensorSetup::default_memory_hold_s);
    EXPECT_DOUBLE_EQ(setup("us-front+multiranger").memory_hold(),
                     SensorSetup::default_memory_hold_s);
    SensorSetup x4 = setup("us-x4");
    x4.memory_hold_s = 0.0;
    EXPECT_DOUBLE_EQ(x4.memory_hold(), 0.0);
    // a hold the picture refuses ends the flight with the reason
    x4.memory_hold_s = 20.0;
    FlightOptions o;
    o.max_time_s = 1.0;
    const batdeck::sim::SpatialResult r =
        batdeck::sim::fly_setup(batdeck::sim::office_scene(), o, x4);
    EXPECT_EQ(r.flight.cause, "invalid sensor setup");
    x4.memory_hold_s = -1.0;
    x4.side_stop_m = 200.0;  // the controller refuses it
    EXPECT_EQ(batdeck::sim::fly_setup(batdeck::sim::office_scene(), o, x4).flight.cause,
              "invalid controller settings");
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

// fly() is fly_setup() with one sensor; that flight is the paper's single-sensor firmware
// loop because, on the same frames, the one-sensor array + picture + direction controller
// gives hal::SensingLoop + OaController's setpoints bit for bit.
TEST(OneSensorSetup, GivesTheSensingLoopsSetpointsBitForBit) {
    const batdeck::sim::Scene scene = batdeck::sim::office_scene();
    batdeck::sim::SimWorld world;
    world.scene = &scene;
    world.pose.position = {1.5, 1.5, scene.flight_height_m};
    world.pose.yaw = 0.3;
    batdeck::sim::DeckWorld deck;
    deck.scene = &scene;
    deck.poses = {world.pose};
    EchoModel model_a;
    EchoModel model_b;
    batdeck::sim::MotorNoise noise_a;
    batdeck::sim::MotorNoise noise_b;
    batdeck::sim::SimPort port_a(world, model_a, noise_a, 77);
    batdeck::sim::DeckPort port_b(deck, 0, model_b, noise_b, 77);
    batdeck::reference_pipeline pipe_a;
    batdeck::reference_pipeline pipe_b;
    batdeck::control::OaController oa(5);
    batdeck::control::DirectionController dc(5);
    std::vector<batdeck::IqSample> buf_a(340);
    std::vector<batdeck::IqSample> buf_b(340);
    batdeck::hal::SensingLoop<batdeck::sim::SimPort, batdeck::reference_pipeline> loop(
        port_a, pipe_a, oa, buf_a);
    using Array = batdeck::hal::SensorArray<batdeck::sim::DeckPort, batdeck::reference_pipeline, 1>;
    batdeck::sim::DeckPort* ports[1]{&port_b};
    batdeck::reference_pipeline* pipes[1]{&pipe_b};
    Array array(ports, pipes, std::span<batdeck::IqSample>(buf_b));
    const batdeck::hal::MeasurementConfig config{};
    ASSERT_TRUE(loop.start(config).ok());
    const batdeck::hal::SensorMount mount[1]{};
    ASSERT_EQ(array.start(mount, 1, config, batdeck::hal::ArraySettings{}),
              batdeck::hal::PortStatus::ok);
    const batdeck::control::RangeSource src[1]{
        {0.0F, batdeck::control::RangeSensorKind::ultrasound, 0.07F}};
    batdeck::control::ObstaclePicture<1> picture;
    ASSERT_EQ(picture.configure(src, 1), batdeck::control::PictureStatus::ok);
    const std::uint8_t own[1]{0};
    const std::uint8_t none[1]{0xFF};
    int turns = 0;
    for (int k = 0; k < 600; ++k) {
        const batdeck::hal::LoopStep a = loop.step();
        const auto st = array.step();
        Array::publish(st, picture, own, none);
        const batdeck::control::Setpoint b = dc(picture, st.readings[0].timestamp_us, st.dt_s);
        ASSERT_EQ(st.count, 1U);
        ASSERT_EQ(a.detection.distance_m, st.readings[0].detection.distance_m) << k;
        ASSERT_EQ(a.setpoint.forward_mps, b.forward_mps) << k;
        ASSERT_EQ(a.setpoint.yaw_rate_dps, b.yaw_rate_dps) << k;
        if (b.yaw_rate_dps != 0.0F) { ++turns; }
        // fly the setpoint for one period (kinematics only), both worlds alike
        SensorPose& p = world.pose;
        p.yaw += static_cast<double>(a.setpoint.yaw_rate_dps) * std::numbers::pi / 180.0 * 0.03;
        p.position.x() += static_cast<double>(a.setpoint.forward_mps) * std::cos(p.yaw) * 0.03;
        p.position.y() += static_cast<double>(a.setpoint.forward_mps) * std::sin(p.yaw) * 0.03;
        world.time_s += 0.03;
        deck.poses[0] = p;
        deck.time_s = world.time_s;
    }
    EXPECT_GT(turns, 10);  // the office made it turn: the rules were exercised
}

TEST(SpatialFlight, FourSensorsFlyWithTheComputedSchedule) {
    const batdeck::sim::Scene scene = batdeck::sim::office_scene();
    FlightOptions o;
    o.seed = 5;
    o.max_time_s = 15.0;
    const batdeck::sim::SpatialResult r = batdeck::sim::fly_setup(scene, o, setup("us-x4"));
    // the horn's back lobe does not isolate: one sensor per slot, the front one in two of three
    EXPECT_EQ(r.slots, 9U);
    EXPECT_GT(r.crosstalk.measurements, 300U);  // 1 sensor x 450 periods after the hover
    EXPECT_EQ(r.crosstalk.exposed, 0U);
    EXPECT_EQ(r.crosstalk.phantoms, 0U);
    EXPECT_GT(r.flight.distance_m, 1.0);
}

}  // namespace

namespace {

TEST(FlightModel, TiltLimitCapsTheAcceleration) {
    // a step to 1.15 m/s: the 0.2 s lag asks 5.75 m/s^2; a 20° tilt allows g tan 20° = 3.57
    for (const double tilt : {0.0, 20.0}) {
        batdeck::sim::DroneParams p;
        p.drift_mps.sigma = 0.0;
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

namespace {

// Issue 13's cross-talk targets over 20 seeds, every seed bounded: under the computed
// schedule <= 0.5 % of the ultrasound measurements are cross-talk phantoms (after the gate:
// what reaches the obstacle picture as trusted, and before it: what the pipeline reports),
// and all four sensors firing together gives >= 10x more.
TEST(Crosstalk, TheComputedScheduleKeepsPhantomsUnderHalfAPercentOverTwentySeeds) {
    const batdeck::sim::Scene scene = batdeck::sim::office_scene();
    batdeck::sim::CrosstalkTruth computed_sum;
    batdeck::sim::CrosstalkTruth all_sum;
    double worst_computed = 0.0;
    double lowest_all = 1.0;
    std::vector<double> all_rates;
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
        FlightOptions o;
        o.seed = seed;
        o.max_time_s = 6.0;  // the start-up hover, then ~180 periods
        o.stop_on_crash = false;
        const auto computed = batdeck::sim::fly_setup(scene, o, setup("us-x4")).crosstalk;
        const auto all = batdeck::sim::fly_setup(scene, o, setup("us-x4:all")).crosstalk;
        ASSERT_GT(computed.measurements, 100U) << seed;
        ASSERT_GT(all.measurements, 400U) << seed;
        const double rc =
            static_cast<double>(computed.phantoms) / static_cast<double>(computed.measurements);
        const double ra = static_cast<double>(all.phantoms) / static_cast<double>(all.measurements);
        EXPECT_LE(rc, 0.005) << "seed " << seed;
        EXPECT_GE(ra, 10.0 * rc) << "seed " << seed;
        EXPECT_GT(all.phantoms, 0U) << "seed " << seed;  // cross-talk is there to be avoided
        worst_computed = std::max(worst_computed, rc);
        lowest_all = std::min(lowest_all, ra);
        all_rates.push_back(ra);
        computed_sum += computed;
        all_sum += all;
    }
    const auto rate = [](std::size_t k, std::size_t n) {
        return static_cast<double>(k) / static_cast<double>(n);
    };
    const double computed_rate = rate(computed_sum.phantoms, computed_sum.measurements);
    const double all_rate = rate(all_sum.phantoms, all_sum.measurements);
    double mean = 0.0;
    for (const double r : all_rates) { mean += r / static_cast<double>(all_rates.size()); }
    double var = 0.0;
    for (const double r : all_rates) {
        var += (r - mean) * (r - mean) / static_cast<double>(all_rates.size() - 1);
    }
    const double half = 1.96 * std::sqrt(var / static_cast<double>(all_rates.size()));
    // scripts/results_spatial.py reads this line into docs/results.md
    std::printf("cross-talk phantoms over 20 seeds: computed %zu / %zu, trusted %zu (worst seed "
                "%.4f); all together %zu / %zu, trusted %zu (per seed mean %.4f, 95 %% interval "
                "%.4f-%.4f, lowest %.4f)\n",
                computed_sum.phantoms, computed_sum.measurements, computed_sum.trusted_phantoms,
                worst_computed, all_sum.phantoms, all_sum.measurements, all_sum.trusted_phantoms,
                mean, mean - half, mean + half, lowest_all);
    EXPECT_LE(computed_rate, 0.005);
    EXPECT_LE(rate(computed_sum.trusted_phantoms, computed_sum.measurements), 0.005);
    // >= 10x: all together against the computed schedule's bound itself
    EXPECT_GE(all_rate, 10.0 * std::max(computed_rate, 0.005));
}

}  // namespace

namespace {

// `:pc`: each sensor listens to its partner's pings, and what it hears is fused as a bistatic
// range at the pair's bisector; the listeners' ranges match the transmitter's paths to them
// (the truth the echo model rendered), and own-ping measurements stay clean.
TEST(SpatialFlight, PitchCatchFusesTheListenersEchoes) {
    const batdeck::sim::Scene scene = batdeck::sim::office_scene();
    const SensorSetup pc = setup("us-x4:pc");
    EXPECT_EQ(pc.schedule, batdeck::hal::ScheduleMode::pitch_catch);
    FlightOptions o;
    o.seed = 5;
    o.max_time_s = 15.0;
    o.stop_on_crash = false;
    const batdeck::sim::SpatialResult r = batdeck::sim::fly_setup(scene, o, pc);
    EXPECT_EQ(r.slots, 9U);  // the computed schedule's order, each slot with its listener
    EXPECT_EQ(r.crosstalk.exposed, 0U);
    EXPECT_EQ(r.crosstalk.phantoms, 0U);
    const batdeck::sim::BistaticTruth& b = r.bistatic;
    EXPECT_GT(b.listens, 300U);  // one listener per slot after the hover
    EXPECT_GT(b.fused, b.listens * 9 / 10);
    EXPECT_GT(b.obstacles, 20U);
    EXPECT_GE(b.matched, b.obstacles * 8 / 10);
    EXPECT_LE(b.phantoms, b.obstacles / 20);
    // without pitch-catch nothing listens
    const batdeck::sim::SpatialResult g = batdeck::sim::fly_setup(scene, o, setup("us-x4"));
    EXPECT_EQ(g.bistatic.listens, 0U);
    std::printf("us-x4:pc seed 5, 15 s: %zu listens, %zu fused, %zu obstacles, %zu matched, "
                "%zu phantoms\n",
                b.listens, b.fused, b.obstacles, b.matched, b.phantoms);
}

}  // namespace

namespace {

// The adaptive settings of a flight reach the pitch-catch listen pipelines too (they were
// configured for the sensors' own pipelines only: the listeners ran the defaults). With a
// minimum threshold far above the echoes, the listeners stop reporting obstacles once calibrated.
TEST(SpatialFlight, PitchCatchListenersRunTheFlightsAdaptiveSettings) {
    const batdeck::sim::Scene scene = batdeck::sim::office_scene();
    FlightOptions o;
    o.seed = 5;
    o.max_time_s = 8.0;
    o.stop_on_crash = false;
    o.detector = batdeck::sim::Detector::adaptive;
    const batdeck::sim::SpatialResult usual = batdeck::sim::fly_setup(scene, o, setup("us-x4:pc"));
    o.adaptive.min_threshold = 30000.0F;
    const batdeck::sim::SpatialResult deaf = batdeck::sim::fly_setup(scene, o, setup("us-x4:pc"));
    ASSERT_GT(usual.bistatic.obstacles, 20U);
    EXPECT_GT(deaf.bistatic.listens, 100U);
    EXPECT_LT(deaf.bistatic.obstacles, usual.bistatic.obstacles / 4);
}

}  // namespace

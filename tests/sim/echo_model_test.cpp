// SPDX-License-Identifier: Apache-2.0
// The ultrasonic echo model: echo index vs geometry, the 45° closest-point echo, glass, the
// motor-noise statistics of the paper, and the sim port flying the firmware's sensing loop.

#include <batdeck/batdeck.hpp>
#include <batdeck/sim/echo_model.hpp>
#include <batdeck/sim/experiments.hpp>
#include <batdeck/sim/sim_port.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <span>
#include <string>
#include <vector>

namespace {

using batdeck::Detection;
using batdeck::IqSample;
using batdeck::sim::EchoModel;
using batdeck::sim::MotorNoise;
using batdeck::sim::Rng;
using batdeck::sim::Scene;
using batdeck::sim::SensorPose;
using batdeck::sim::UltrasoundSensor;

// Detections of `frames` measurements of a hovering sensor at the origin looking along +x.
std::vector<Detection> measure(const Scene& scene, const UltrasoundSensor& sensor, int frames,
                               std::uint64_t seed = 5) {
    EchoModel model(sensor, scene.air);
    MotorNoise noise(sensor.noise);
    Rng rng(seed);
    batdeck::reference_pipeline pipeline;
    batdeck::PipelineSettings ps;
    ps.geometry = model.geometry();  // the true speed of sound and this sensor's f_op
    EXPECT_EQ(pipeline.configure(ps), batdeck::ConfigStatus::ok);
    std::vector<IqSample> frame(sensor.samples);
    std::vector<Detection> out;
    SensorPose pose;
    pose.position = {0.0, 0.0, 0.7};
    for (int i = 0; i < frames; ++i) {
        model.measure(scene, pose, frame, noise, rng);
        out.push_back(pipeline.process(std::span<const IqSample>(frame)));
    }
    return out;
}

TEST(EchoModel, EchoIndexMatchesTheGeometryWithinOneSample) {
    for (const double fop : {50000.0, 47500.0}) {
        UltrasoundSensor sensor;
        sensor.f_op_hz = fop;
        // echoes from 0.5 to 2 m: at least twice the threshold (at 2.5 m the 8600 LSB echo
        // crosses 6000 late in its rise, the amplitude walk of any threshold detector)
        for (const double d : {0.5, 1.0, 1.5, 2.0}) {
            const Scene wall = batdeck::sim::wall_scene(d, 90.0, "concrete");
            const EchoModel model(sensor, wall.air);
            const double expected = model.index_at(d);
            // the model places the echo there: round trip x ODR + CIC delay
            const double ts = 4.0 / fop;
            EXPECT_NEAR(expected, 2.0 * d / model.speed_of_sound_mps() / ts + 4.0, 1e-9);
            const auto dets = measure(wall, sensor, 8);
            for (const Detection& det : dets) {
                ASSERT_TRUE(det.has_target()) << "d = " << d << ", f_op = " << fop;
                // the threshold crossing (sub-sample) within one sample of the geometry; the
                // first sample above it can only be later, by less than one more sample
                EXPECT_NEAR(static_cast<double>(det.refined_index), expected, 1.0)
                    << "d = " << d << " m, f_op = " << fop << " Hz";
                EXPECT_NEAR(static_cast<double>(det.index), expected, 1.6)
                    << "d = " << d << " m, f_op = " << fop << " Hz";
            }
        }
    }
}

TEST(EchoModel, AtFortyFiveDegreesTheEchoComesFromTheClosestPoint) {
    const UltrasoundSensor sensor;
    const double d = 1.0;  // along the axis; the closest point is d cos 45° = 0.71 m away
    const Scene wall = batdeck::sim::wall_scene(d, 45.0, "concrete");
    const EchoModel model(sensor, wall.air);
    const double closest = batdeck::sim::wall_closest_m(d, 45.0);
    ASSERT_NEAR(closest, d * std::cos(M_PI / 4.0), 1e-9);
    for (const Detection& det : measure(wall, sensor, 10)) {
        ASSERT_TRUE(det.has_target());
        EXPECT_NEAR(static_cast<double>(det.refined_index), model.index_at(closest), 1.0);
    }
    // and the echo model's strongest component is that point, not the beam's centre
    std::vector<batdeck::sim::Echo> echoes;
    SensorPose pose;
    model.echoes(wall, pose, echoes);
    ASSERT_FALSE(echoes.empty());
    const auto* strongest = &echoes.front();
    for (const auto& e : echoes) {
        if (std::abs(e.amplitude) > std::abs(strongest->amplitude)) { strongest = &e; }
    }
    EXPECT_NEAR(strongest->distance_m, closest, 0.01);
}

TEST(EchoModel, GlassIsVisibleToTheUltrasound) {
    const UltrasoundSensor sensor;
    for (const double d : {0.6, 1.5, 2.0}) {
        const Scene glass = batdeck::sim::wall_scene(d, 90.0, "glass");
        const EchoModel model(sensor, glass.air);
        for (const Detection& det : measure(glass, sensor, 6)) {
            ASSERT_TRUE(det.has_target()) << d;
            EXPECT_NEAR(static_cast<double>(det.refined_index), model.index_at(d), 1.0);
        }
    }
}

TEST(EchoModel, NothingBeyondTheRingdownInAnEmptyRoom) {
    Scene empty;
    empty.finalize();
    const UltrasoundSensor sensor;
    int targets = 0;
    for (const Detection& det : measure(empty, sensor, 60)) { targets += det.has_target() ? 1 : 0; }
    EXPECT_EQ(targets, 0);  // ringdown masked, floor below far under the threshold
}

TEST(EchoModel, FramesCarryPhase) {
    const UltrasoundSensor sensor;
    const Scene wall = batdeck::sim::wall_scene(1.0, 90.0, "concrete");
    EchoModel model(sensor, wall.air);
    MotorNoise noise(sensor.noise);
    Rng rng(3);
    std::vector<IqSample> frame(sensor.samples);
    SensorPose pose;
    model.measure(wall, pose, frame, noise, rng);
    const auto k = static_cast<std::size_t>(model.index_at(1.0) + 4.0);
    const double phase0 = std::atan2(frame[k].q, frame[k].i);
    pose.position.x() += model.wavelength_m() / 8.0;  // a quarter wavelength less round trip
    model.measure(wall, pose, frame, noise, rng);
    const double phase1 = std::atan2(frame[k].q, frame[k].i);
    const double turn = std::remainder(phase1 - phase0, 2.0 * M_PI);
    EXPECT_NEAR(std::abs(turn), M_PI / 2.0, 0.35);
}

TEST(MotorNoise, HasThePapersStatistics) {
    batdeck::sim::NoiseOptions o;
    o.measurements = 400;
    const auto stats = batdeck::sim::noise_study(o);
    ASSERT_EQ(stats.size(), 6U);
    const auto& raw = stats[0];  // K_s 1, K_f 1
    const auto& ks3 = stats[1];  // K_s 3, K_f 1
    ASSERT_EQ(raw.ks, 1U);
    ASSERT_EQ(ks3.ks, 3U);
    EXPECT_NEAR(raw.mean, 1700.0, 60.0);        // floor mean ~1700 AU
    EXPECT_NEAR(ks3.mean, 1700.0, 60.0);        // the mean stays
    EXPECT_NEAR(ks3.std / raw.std, 0.5, 0.05);  // K_s = 3 halves the std
    EXPECT_LT(ks3.max, 6000.0);                 // below the 6000 threshold after K_s = 3
    EXPECT_GT(raw.max, 4000.0);                 // raw outliers approach it
    EXPECT_LT(stats[2].std, ks3.std);           // K_s = 5 filters more
}

TEST(SimPort, TheFirmwareSensingLoopRunsOnIt) {
    static_assert(batdeck::hal::IqPort<batdeck::sim::SimPort>);
    const Scene wall = batdeck::sim::wall_scene(1.5, 90.0, "concrete");
    batdeck::sim::SimWorld world;
    world.scene = &wall;
    world.pose.position = {0.0, 0.0, 0.7};
    UltrasoundSensor sensor;
    sensor.f_op_hz = 48800.0;  // a sensor off the nominal 50 kHz
    EchoModel model(sensor, wall.air);
    MotorNoise noise(sensor.noise);
    batdeck::sim::SimPort port(world, model, noise, 9);
    batdeck::reference_pipeline pipeline;
    batdeck::control::OaController controller(1);
    std::vector<IqSample> buffer(340);
    batdeck::hal::SensingLoop<batdeck::sim::SimPort, batdeck::reference_pipeline> loop(
        port, pipeline, controller, buffer);
    ASSERT_TRUE(loop.start(batdeck::hal::MeasurementConfig{}).ok());
    EXPECT_FLOAT_EQ(pipeline.settings().geometry.f_op_hz, 48800.0F);  // the port's f_op
    for (int i = 0; i < 5; ++i) {
        world.time_s += 0.030;
        const auto step = loop.step();
        ASSERT_TRUE(step.fresh());
        ASSERT_TRUE(step.detection.has_target());
        // the pipeline assumes 343 m/s; the air is at 22 °C: within 1 % of 1.5 m
        EXPECT_NEAR(step.detection.distance_m, 1.5F, 0.03F);
        EXPECT_GT(step.setpoint.forward_mps, 0.0F);
    }
}

}  // namespace

// SPDX-License-Identifier: Apache-2.0
// The sensing loop against a port that injects every fault the HAL can report.

#include <batdeck/batdeck.hpp>
#include <batdeck/host/synthetic_echo.hpp>
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace {

using batdeck::IqSample;
using batdeck::hal::LoopStep;
using batdeck::hal::MeasurementConfig;
using batdeck::hal::PortStatus;
using batdeck::hal::ReadResult;
using batdeck::hal::StartStatus;

enum class Fault {
    none,
    timeout,
    bus_error,
    trigger_error,
    short_read,
    repeated_timestamp,
    earlier_timestamp,  // 60 ms before the previous frame's (a buffer delivered again)
    saturated,
    all_zero
};

// A port whose next measurements follow a script. Its clock advances one period per trigger.
class FaultPort {
public:
    float wall_m = 2.0F;
    std::vector<Fault> script;  // consumed front to back; none when empty
    float calibrated_f_op_hz = 49500.0F;
    bool configured = false;

    bool refuse = false;

    PortStatus configure(const MeasurementConfig& c) {
        if (refuse) { return PortStatus::bus_error; }
        period_us_ = std::uint64_t{c.period_ms} * 1000U;
        samples_ = c.samples;
        configured = true;
        return PortStatus::ok;
    }
    PortStatus trigger() {
        now_us_ += period_us_;
        fault_ = Fault::none;
        if (next_ < script.size()) { fault_ = script[next_++]; }
        return fault_ == Fault::trigger_error ? PortStatus::bus_error : PortStatus::ok;
    }
    PortStatus wait_ready(std::uint32_t timeout_ms) {
        last_timeout_ms = timeout_ms;
        return fault_ == Fault::timeout ? PortStatus::timeout : PortStatus::ok;
    }
    ReadResult read(std::span<IqSample> frame) {
        if (fault_ == Fault::bus_error) { return {PortStatus::bus_error, 0, 0}; }
        echo_(frame, wall_m);
        if (fault_ == Fault::saturated) {
            for (auto& s : frame) { s = IqSample{32767, -32768}; }
        }
        if (fault_ == Fault::all_zero) {
            for (auto& s : frame) { s = IqSample{0, 0}; }
        }
        if (fault_ == Fault::earlier_timestamp) {
            frame_ts_us_ -= 60'000;
        } else if (fault_ != Fault::repeated_timestamp) {
            frame_ts_us_ = now_us_;
        }
        const auto n =
            static_cast<std::uint16_t>(fault_ == Fault::short_read ? samples_ / 2 : samples_);
        return {PortStatus::ok, n, frame_ts_us_};
    }
    [[nodiscard]] float operating_frequency_hz() const { return calibrated_f_op_hz; }
    [[nodiscard]] std::uint64_t now_us() const { return now_us_; }

    std::uint32_t last_timeout_ms = 0;

private:
    batdeck::host::SyntheticEcho echo_{7};
    std::uint64_t now_us_ = 1'000'000;
    std::uint64_t period_us_ = 30'000;
    std::uint64_t frame_ts_us_ = 0;
    std::uint16_t samples_ = 340;
    std::size_t next_ = 0;
    Fault fault_ = Fault::none;
};

static_assert(batdeck::hal::IqPort<FaultPort>);

struct Rig {
    FaultPort port;
    batdeck::reference_pipeline pipeline;
    batdeck::control::OaController controller{5};
    std::array<IqSample, 340> buffer{};
    batdeck::hal::SensingLoop<FaultPort, batdeck::reference_pipeline> loop{port, pipeline,
                                                                           controller, buffer};
};

TEST(SensingLoop, StartTakesTheCalibratedFrequency) {
    Rig rig;
    ASSERT_EQ(rig.loop.start(MeasurementConfig{}), StartStatus::ok);
    EXPECT_EQ(rig.pipeline.settings().geometry.f_op_hz, 49500.0F);
    EXPECT_TRUE(rig.loop.configured());
}

TEST(SensingLoop, RefusesAMismatchedOrInvalidConfiguration) {
    Rig rig;
    MeasurementConfig c;
    c.samples = 200;  // the buffer holds 340
    EXPECT_EQ(rig.loop.start(c), StartStatus::buffer_mismatch);
    c = {};
    c.period_ms = 10;  // shorter than the 27.2 ms of listening
    const batdeck::hal::StartResult r = rig.loop.start(c);
    EXPECT_EQ(r, StartStatus::bad_measurement);
    EXPECT_EQ(r.measurement, batdeck::hal::MeasurementConfigStatus::bad_period);
    EXPECT_STREQ(to_string(r), to_string(batdeck::hal::MeasurementConfigStatus::bad_period));
    EXPECT_FALSE(rig.port.configured);

    // A 200-sample buffer and measurement, but a pipeline built for 340: another cause.
    std::array<IqSample, 200> small{};
    batdeck::hal::SensingLoop<FaultPort, batdeck::reference_pipeline> other{rig.port, rig.pipeline,
                                                                            rig.controller, small};
    c.period_ms = 30;
    c.samples = 200;
    EXPECT_EQ(other.start(c), StartStatus::pipeline_mismatch);

    rig.port.refuse = true;
    const batdeck::hal::StartResult refused = rig.loop.start(MeasurementConfig{});
    EXPECT_EQ(refused, StartStatus::port_refused);
    EXPECT_EQ(refused.port, PortStatus::bus_error);
    EXPECT_TRUE(refused == PortStatus::bus_error);  // callers written against a port status
    EXPECT_FALSE(refused == PortStatus::ok);
    EXPECT_FALSE(r == PortStatus::ok);
    EXPECT_FALSE(rig.loop.configured());
}

TEST(SensingLoop, StepBeforeStartIsNotConfiguredAndSafe) {
    Rig rig;
    const LoopStep s = rig.loop.step();
    EXPECT_EQ(s.port, PortStatus::not_configured);
    EXPECT_EQ(s.setpoint.forward_mps, 0.0F);
    EXPECT_FALSE(s.fresh());
}

TEST(SensingLoop, GoodFramesDriveTheController) {
    Rig rig;
    ASSERT_EQ(rig.loop.start(MeasurementConfig{}), StartStatus::ok);
    LoopStep s;
    for (int k = 0; k < 40; ++k) { s = rig.loop.step(); }
    ASSERT_TRUE(s.fresh());
    ASSERT_TRUE(s.detection.has_target());
    EXPECT_NEAR(s.detection.distance_m, 2.0F, 0.1F);
    EXPECT_NEAR(s.setpoint.forward_mps, s.detection.distance_m / 4.0F, 1e-5F);
    EXPECT_NEAR(s.dt_s, 0.030F, 1e-6F);
    EXPECT_EQ(rig.port.last_timeout_ms, 50U);
}

TEST(SensingLoop, EveryFaultStopsForwardMotionWithinOnePeriodAndGoodDataResumes) {
    const Fault faults[] = {Fault::timeout,    Fault::bus_error,          Fault::trigger_error,
                            Fault::short_read, Fault::repeated_timestamp, Fault::saturated,
                            Fault::all_zero};
    for (const Fault f : faults) {
        Rig rig;
        rig.port.script.assign(30, Fault::none);
        rig.port.script.push_back(f);
        ASSERT_EQ(rig.loop.start(MeasurementConfig{}), StartStatus::ok);
        LoopStep s;
        for (int k = 0; k < 30; ++k) { s = rig.loop.step(); }
        ASSERT_GT(s.setpoint.forward_mps, 0.4F) << "fault " << static_cast<int>(f);
        s = rig.loop.step();  // the faulty measurement
        EXPECT_FALSE(s.fresh()) << "fault " << static_cast<int>(f);
        EXPECT_EQ(s.setpoint.forward_mps, 0.0F) << "fault " << static_cast<int>(f);
        s = rig.loop.step();  // good data again
        EXPECT_TRUE(s.fresh()) << "fault " << static_cast<int>(f);
        EXPECT_NEAR(s.setpoint.forward_mps, 0.05F, 1e-6F) << "fault " << static_cast<int>(f);
    }
}

TEST(SensingLoop, StatusesNameTheFault) {
    Rig rig;
    rig.port.script = {Fault::none,       Fault::timeout, Fault::bus_error,
                       Fault::short_read, Fault::none,    Fault::repeated_timestamp,
                       Fault::saturated,  Fault::all_zero};
    ASSERT_EQ(rig.loop.start(MeasurementConfig{}), StartStatus::ok);
    EXPECT_TRUE(rig.loop.step().fresh());
    EXPECT_EQ(rig.loop.step().port, PortStatus::timeout);
    EXPECT_EQ(rig.loop.step().port, PortStatus::bus_error);
    EXPECT_EQ(rig.loop.step().port, PortStatus::wrong_length);
    EXPECT_TRUE(rig.loop.step().fresh());
    EXPECT_TRUE(rig.loop.step().stale);
    EXPECT_EQ(rig.loop.step().detection.status, batdeck::FrameStatus::saturated);
    EXPECT_EQ(rig.loop.step().detection.status, batdeck::FrameStatus::all_zero);
}

// A frame older than the previous one is an old frame (or a clock that jumped back): stale, the
// drone does not speed up on it; the next frame, newer again, is fresh.
TEST(SensingLoop, AnOlderTimestampIsStale) {
    Rig rig;
    rig.port.script = {Fault::none, Fault::none, Fault::earlier_timestamp, Fault::none};
    ASSERT_EQ(rig.loop.start(MeasurementConfig{}), StartStatus::ok);
    (void)rig.loop.step();
    const auto before = rig.loop.step();
    ASSERT_TRUE(before.fresh());
    const auto older = rig.loop.step();
    EXPECT_LT(older.timestamp_us, before.timestamp_us);
    EXPECT_TRUE(older.stale);
    EXPECT_FALSE(older.fresh());
    EXPECT_EQ(older.setpoint.forward_mps, 0.0F);
    EXPECT_TRUE(rig.loop.step().fresh());
}

TEST(SensingLoop, LongOutageHoversAfterTheTimeout) {
    Rig rig;
    rig.port.wall_m = 0.6F;  // turning
    rig.port.script.assign(30, Fault::none);
    for (int k = 0; k < 10; ++k) { rig.port.script.push_back(Fault::timeout); }
    ASSERT_EQ(rig.loop.start(MeasurementConfig{}), StartStatus::ok);
    LoopStep s;
    for (int k = 0; k < 30; ++k) { s = rig.loop.step(); }
    ASSERT_NE(s.setpoint.yaw_rate_dps, 0.0F);
    for (int k = 0; k < 10; ++k) {
        s = rig.loop.step();
        EXPECT_EQ(s.setpoint.forward_mps, 0.0F);
        if (k >= 3) {  // > 100 ms without data
            EXPECT_EQ(s.setpoint.yaw_rate_dps, 0.0F);
            EXPECT_EQ(s.mode, batdeck::control::OaMode::failsafe);
        }
    }
    s = rig.loop.step();
    EXPECT_TRUE(s.fresh());
    EXPECT_NE(s.setpoint.yaw_rate_dps, 0.0F);
}

TEST(SensingLoop, SinkReceivesEverySetpoint) {
    Rig rig;
    ASSERT_EQ(rig.loop.start(MeasurementConfig{}), StartStatus::ok);
    int calls = 0;
    batdeck::control::Setpoint last{};
    for (int k = 0; k < 5; ++k) {
        const LoopStep s = rig.loop.step([&](const batdeck::control::Setpoint& sp) {
            ++calls;
            last = sp;
        });
        EXPECT_EQ(last, s.setpoint);
    }
    EXPECT_EQ(calls, 5);
}

TEST(SensingLoop, SenseRunsThePipelineWithoutTheController) {
    Rig rig;
    ASSERT_EQ(rig.loop.start(MeasurementConfig{}), StartStatus::ok);
    for (int k = 0; k < 10; ++k) {
        const LoopStep s = rig.loop.sense();
        EXPECT_TRUE(s.fresh());
        EXPECT_TRUE(s.detection.has_target());
        EXPECT_EQ(s.setpoint, batdeck::control::Setpoint{});
    }
    EXPECT_EQ(rig.controller.elapsed_s(), 0.0F);  // the controller never ran
    const LoopStep s = rig.loop.step();
    EXPECT_NEAR(s.setpoint.forward_mps, 0.05F, 1e-6F);  // speeds up from zero
}

TEST(SensingLoop, PipelineSettingsRefusedAreNamed) {
    Rig rig;
    batdeck::PipelineSettings s;
    s.threshold = -1.0F;
    const batdeck::hal::StartResult r = rig.loop.start(MeasurementConfig{}, s);
    EXPECT_EQ(r, StartStatus::settings_refused);
    EXPECT_EQ(r.settings, batdeck::ConfigStatus::bad_threshold);
    EXPECT_FALSE(rig.loop.configured());
}

TEST(SensingLoop, SetThresholdKeepsTheCalibratedGeometry) {
    Rig rig;
    ASSERT_EQ(rig.loop.start(MeasurementConfig{}), StartStatus::ok);
    ASSERT_EQ(rig.pipeline.set_threshold(7000.0F), batdeck::ConfigStatus::ok);
    EXPECT_EQ(rig.pipeline.settings().threshold, 7000.0F);
    EXPECT_EQ(rig.pipeline.settings().geometry.f_op_hz, 49500.0F);
    EXPECT_EQ(rig.pipeline.set_threshold(0.0F), batdeck::ConfigStatus::bad_threshold);
    EXPECT_EQ(rig.pipeline.settings().threshold, 7000.0F);
}

TEST(SensingLoop, StartKeepsAThresholdSetBefore) {
    Rig rig;
    ASSERT_EQ(rig.pipeline.set_threshold(8000.0F), batdeck::ConfigStatus::ok);
    ASSERT_EQ(rig.loop.start(MeasurementConfig{}), StartStatus::ok);
    EXPECT_EQ(rig.pipeline.settings().threshold, 8000.0F);  // not put back to 6000
    EXPECT_EQ(rig.pipeline.settings().geometry.f_op_hz, 49500.0F);
    // Settings given to start() are taken as given, f_op and ODR from the sensor.
    batdeck::PipelineSettings s;
    s.threshold = 7000.0F;
    ASSERT_EQ(rig.loop.start(MeasurementConfig{}, s), StartStatus::ok);
    EXPECT_EQ(rig.pipeline.settings().threshold, 7000.0F);
    EXPECT_EQ(rig.pipeline.settings().geometry.f_op_hz, 49500.0F);
}

// An amplitude port that, like a careless SonicLib port, reads whatever format it was told.
struct AnyFormatAmplitudePort {
    bool configured = false;
    PortStatus configure(const MeasurementConfig&) {
        configured = true;
        return PortStatus::ok;
    }
    PortStatus trigger() { return PortStatus::ok; }
    PortStatus wait_ready(std::uint32_t) { return PortStatus::ok; }
    ReadResult read(std::span<std::uint16_t> frame) {
        for (std::size_t k = 0; k < frame.size(); ++k) { frame[k] = k >= 150 ? 9849 : 1442; }
        now += 30000;
        return {PortStatus::ok, static_cast<std::uint16_t>(frame.size()), now};
    }
    [[nodiscard]] float operating_frequency_hz() const { return 50000.0F; }
    [[nodiscard]] std::uint64_t now_us() const { return now; }
    std::uint64_t now = 0;
};

TEST(SensingLoop, RefusesAMeasurementFormatThatIsNotTheLoopsSampleType) {
    // An amplitude loop started with the default (I/Q) measurement: the sensor would be set
    // up for I/Q and its pairs read as amplitudes. Refused before the port is touched.
    AnyFormatAmplitudePort port;
    batdeck::reference_pipeline pipeline;
    batdeck::control::OaController controller{5};
    std::array<std::uint16_t, 340> buffer{};
    batdeck::hal::SensingLoop<AnyFormatAmplitudePort, batdeck::reference_pipeline,
                              batdeck::control::OaController, std::uint16_t>
        loop{port, pipeline, controller, buffer};
    const batdeck::hal::StartResult r = loop.start(MeasurementConfig{});
    EXPECT_EQ(r, StartStatus::format_mismatch);
    EXPECT_STREQ(to_string(r), "measurement's sample format differs from the loop's sample type");
    EXPECT_FALSE(port.configured);
    EXPECT_FALSE(loop.configured());
    MeasurementConfig amp;
    amp.format = batdeck::SampleFormat::amplitude;
    ASSERT_EQ(loop.start(amp), StartStatus::ok);  // the controller was not kept claimed
    EXPECT_EQ(loop.step().detection.index, 150);

    // And the reverse: an I/Q loop told to measure amplitudes.
    Rig rig;
    EXPECT_EQ(rig.loop.start(amp), StartStatus::format_mismatch);
    EXPECT_FALSE(rig.port.configured);
}

TEST(SensingLoop, AStartRefusedBeforeThePortKeepsARunningLoopRunning) {
    // A refused start() stopped a running loop (the next step: not_configured), although it
    // had changed nothing; now only a refusal by the port or the pipeline stops it.
    Rig rig;
    ASSERT_EQ(rig.loop.start(MeasurementConfig{}), StartStatus::ok);
    ASSERT_TRUE(rig.loop.step().fresh());
    MeasurementConfig amp;
    amp.format = batdeck::SampleFormat::amplitude;
    EXPECT_EQ(rig.loop.start(amp), StartStatus::format_mismatch);
    MeasurementConfig shorter;
    shorter.samples = 200;
    EXPECT_EQ(rig.loop.start(shorter), StartStatus::buffer_mismatch);
    EXPECT_TRUE(rig.loop.configured());
    EXPECT_TRUE(rig.controller.claimed());
    const batdeck::hal::LoopStep s = rig.loop.step();
    EXPECT_EQ(s.port, PortStatus::ok);
    EXPECT_TRUE(s.fresh());
    // refused by the port: stopped, the controller released
    rig.port.refuse = true;
    EXPECT_EQ(rig.loop.start(MeasurementConfig{}), StartStatus::port_refused);
    EXPECT_FALSE(rig.loop.configured());
    EXPECT_FALSE(rig.controller.claimed());
}

TEST(SensingLoop, AControllerIsSteppedByOneLoopOnly) {
    Rig rig;
    FaultPort port_b;
    batdeck::reference_pipeline pipeline_b;
    std::array<IqSample, 340> buffer_b{};
    batdeck::hal::SensingLoop<FaultPort, batdeck::reference_pipeline> second{
        port_b, pipeline_b, rig.controller, buffer_b};
    ASSERT_EQ(rig.loop.start(MeasurementConfig{}), StartStatus::ok);
    EXPECT_EQ(second.start(MeasurementConfig{}), StartStatus::controller_in_use);
    EXPECT_FALSE(second.configured());
    EXPECT_FALSE(port_b.configured);  // refused before touching the sensor
    // Stepping both anyway: the refused loop does not move the controller.
    for (int k = 0; k < 5; ++k) {
        (void)rig.loop.step();
        (void)second.step();
    }
    EXPECT_NEAR(rig.controller.last().forward_mps, 0.25F, 1e-6F);  // 5 x 0.05, not 0.50
    EXPECT_NEAR(rig.controller.elapsed_s(), 0.15F, 1e-6F);
    // Restarting the owner is fine; after stop() the other loop may take over.
    ASSERT_EQ(rig.loop.start(MeasurementConfig{}), StartStatus::ok);
    rig.loop.stop();
    EXPECT_FALSE(rig.loop.configured());
    EXPECT_EQ(second.start(MeasurementConfig{}), StartStatus::ok);
}

// Two sensors, one controller.
struct TwoSensorRig {
    using Channel = batdeck::hal::SensorChannel<FaultPort, batdeck::reference_pipeline>;
    std::array<FaultPort, 2> ports;
    std::array<batdeck::reference_pipeline, 2> pipelines;
    batdeck::control::OaController controller{5};
    std::array<std::array<IqSample, 340>, 2> buffers{};
    batdeck::hal::MultiSensorLoop<Channel, 2> loop{
        {Channel{ports[0], pipelines[0], buffers[0]}, Channel{ports[1], pipelines[1], buffers[1]}},
        controller};
};

TEST(MultiSensorLoop, StepsTheControllerOncePerPeriodWithTheNearestObstacle) {
    TwoSensorRig rig;
    rig.ports[0].wall_m = 3.0F;
    rig.ports[1].wall_m = 1.0F;
    ASSERT_EQ(rig.loop.start(MeasurementConfig{}), StartStatus::ok);
    EXPECT_TRUE(rig.loop.configured());
    batdeck::hal::MultiLoopStep<2> s;
    for (int k = 0; k < 5; ++k) { s = rig.loop.step(); }
    ASSERT_TRUE(s.fresh());
    ASSERT_TRUE(s.sensors[0].detection.has_target());
    ASSERT_TRUE(s.sensors[1].detection.has_target());
    EXPECT_EQ(s.measurement.distance_m, s.sensors[1].detection.distance_m);
    EXPECT_LT(s.sensors[1].detection.distance_m, s.sensors[0].detection.distance_m);
    EXPECT_NEAR(s.setpoint.forward_mps, 0.25F, 1e-6F);  // once per period: 5 x 0.05
    EXPECT_NEAR(rig.controller.elapsed_s(), 0.15F, 1e-6F);
    EXPECT_NEAR(rig.controller.distance_m(), s.sensors[1].detection.distance_m, 1e-6F);
}

TEST(MultiSensorLoop, OneSensorWithoutFreshDataStopsForwardMotion) {
    TwoSensorRig rig;
    ASSERT_EQ(rig.loop.start(MeasurementConfig{}), StartStatus::ok);
    for (int k = 0; k < 5; ++k) { (void)rig.loop.step(); }
    rig.ports[1].script = {Fault::timeout};
    const batdeck::hal::MultiLoopStep<2> s = rig.loop.step();
    EXPECT_TRUE(s.sensors[0].fresh());
    EXPECT_EQ(s.sensors[1].port, PortStatus::timeout);
    EXPECT_FALSE(s.fresh());
    EXPECT_EQ(s.setpoint.forward_mps, 0.0F);
    EXPECT_EQ(s.mode, batdeck::control::OaMode::dropout);
}

TEST(MultiSensorLoop, SaysWhichSensorRefusedAndReleasesTheController) {
    TwoSensorRig rig;
    rig.ports[1].refuse = true;
    std::size_t which = 9;
    const batdeck::hal::StartResult r = rig.loop.start(MeasurementConfig{}, &which);
    EXPECT_EQ(r, StartStatus::port_refused);
    EXPECT_EQ(which, 1U);
    EXPECT_FALSE(rig.loop.configured());
    EXPECT_FALSE(rig.controller.claimed());
}

TEST(MultiSensorLoop, AStartRefusedBeforeThePortsKeepsTheLoopRunning) {
    TwoSensorRig rig;
    ASSERT_EQ(rig.loop.start(MeasurementConfig{}), StartStatus::ok);
    MeasurementConfig shorter;
    shorter.samples = 200;  // no buffer holds 200
    std::size_t which = 9;
    EXPECT_EQ(rig.loop.start(shorter, &which), StartStatus::buffer_mismatch);
    EXPECT_EQ(which, 0U);
    EXPECT_TRUE(rig.loop.configured());
    EXPECT_TRUE(rig.controller.claimed());
    EXPECT_TRUE(rig.loop.step().fresh());
    // A loop that was not started stays unstarted and does not keep the controller.
    TwoSensorRig idle;
    EXPECT_EQ(idle.loop.start(shorter), StartStatus::buffer_mismatch);
    EXPECT_FALSE(idle.loop.configured());
    EXPECT_FALSE(idle.controller.claimed());
}

TEST(MultiSensorLoop, NearestOfNeedsEverySensor) {
    std::array<LoopStep, 3> steps{};
    EXPECT_EQ(batdeck::hal::nearest_of(steps).kind, batdeck::control::RangeMeasurement::Kind::free);
    steps[1].detection.target = true;
    steps[1].detection.distance_m = 2.0F;
    steps[2].detection.target = true;
    steps[2].detection.distance_m = 0.5F;
    EXPECT_EQ(batdeck::hal::nearest_of(steps).distance_m, 0.5F);
    steps[0].stale = true;
    EXPECT_EQ(batdeck::hal::nearest_of(steps).kind,
              batdeck::control::RangeMeasurement::Kind::no_data);
}

}  // namespace

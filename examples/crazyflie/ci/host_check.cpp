// SPDX-License-Identifier: Apache-2.0
// Host check of the BatDeck Crazyflie app's portable part: the sensor port (IcuPort) over a
// fake SonicLib bus, the flight rules of OaApp and the setpoint conversion. Built and run by
// ci/check.sh with the host compiler and sanitizers; exits non-zero on the first failure.

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <span>

#include "batdeck_cf_shared.h"
#include "icu_port.hpp"
#include "oa_app.hpp"
#include "spatial_app.hpp"
#include "velocity_command.hpp"

// The C file of LOG/PARAM groups owns these on the drone.
batdeck_cf_log_t batdeck_cf_log;
batdeck_cf_param_t batdeck_cf_param;

namespace {

int failures = 0;

#define CHECK(cond)                                                                                \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            std::fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond);          \
            ++failures;                                                                            \
        }                                                                                          \
    } while (false)

bool near(float a, float b, float tol = 1.0e-4F) { return std::fabs(a - b) <= tol; }

using batdeck::IqSample;
using batdeck::hal::MeasurementConfig;
using batdeck::hal::PortStatus;
using batdeck_cf::BusWait;
using batdeck_cf::FlightState;

/// A fake ICU-30201: a noise floor of |z| = 1442 LSB and, optionally, one echo of 9849 LSB.
struct FakeBus {
    bool open_ok = true;
    bool write_ok = true;
    bool read_ok = true;
    BusWait wait = BusWait::ready;
    std::uint32_t freq_hz = 50000;
    int echo_index = -1;  // -1: nothing in range
    std::uint64_t time_us = 1000000;
    int opens = 0;
    int writes = 0;
    int triggers = 0;
    int listens = 0;
    batdeck_cf::IcuMeasurement last{};

    bool open() {
        ++opens;
        return open_ok;
    }
    bool write_measurement(const batdeck_cf::IcuMeasurement& m) {
        ++writes;
        last = m;
        return write_ok;
    }
    bool trigger() {
        ++triggers;
        return true;
    }
    // receive only (pitch-catch): the fake hears the same echo as when it transmits
    bool listen() {
        ++listens;
        return true;
    }
    BusWait wait_data_ready(std::uint32_t) { return wait; }
    bool read_iq(IqSample* dst, std::uint16_t n) {
        for (std::uint16_t k = 0; k < n; ++k) {
            const bool echo = echo_index >= 0 && k >= echo_index && k < echo_index + 8;
            dst[k] = echo ? IqSample{9000, 4000} : IqSample{1200, -800};
        }
        return read_ok;
    }
    std::uint32_t frequency_hz() { return freq_hz; }
    std::uint64_t now_us() { return time_us; }
};

static_assert(batdeck_cf::IcuBus<FakeBus>);
static_assert(batdeck::hal::IqPort<batdeck_cf::IcuPort<FakeBus>>);

/// Sample index of an echo at `d_m` (N = 4 at 50 kHz, CIC delay 4).
int index_for(float d_m) { return static_cast<int>(d_m / 0.01372F) + 4; }

void check_measurement_mapping() {
    const batdeck_cf::IcuMeasurement m = batdeck_cf::to_icu_measurement(MeasurementConfig{});
    CHECK(m.odr_code == 5);  // CH_ODR_FREQ_DIV_4
    CHECK(m.tx_cycles == 512);
    CHECK(m.samples == 340);
    CHECK(m.optimize_ringdown);
    MeasurementConfig c;
    c.odr = batdeck::OdrDivider::div8;
    c.damping_cycles = 0;
    c.samples = 170;
    c.period_ms = 60;
    const batdeck_cf::IcuMeasurement m8 = batdeck_cf::to_icu_measurement(c);
    CHECK(m8.odr_code == 4);
    CHECK(m8.samples == 170);
    CHECK(!m8.optimize_ringdown);
}

void check_port() {
    std::array<IqSample, 340> frame{};
    {
        FakeBus bus;
        batdeck_cf::IcuPort<FakeBus> port(bus);
        CHECK(port.trigger() == PortStatus::not_configured);
        CHECK(port.read(frame).status == PortStatus::not_configured);
        MeasurementConfig amp;
        amp.format = batdeck::hal::SampleFormat::amplitude;
        CHECK(port.configure(amp) == PortStatus::bad_config);
        MeasurementConfig too_many;
        too_many.samples = 400;
        CHECK(port.configure(too_many) == PortStatus::bad_config);
        CHECK(bus.opens == 0);
        bus.open_ok = false;
        CHECK(port.configure(MeasurementConfig{}) == PortStatus::bus_error);
        bus.open_ok = true;
        bus.freq_hz = 0;  // not calibrated
        CHECK(port.configure(MeasurementConfig{}) == PortStatus::bus_error);
        bus.freq_hz = 48700;
        CHECK(port.configure(MeasurementConfig{}) == PortStatus::ok);
        CHECK(bus.opens == 2);  // opened once successfully, not again
        CHECK(port.configure(MeasurementConfig{}) == PortStatus::ok);
        CHECK(bus.opens == 2);
        CHECK(near(port.operating_frequency_hz(), 48700.0F));
        bus.time_us = 5000;
        CHECK(port.trigger() == PortStatus::ok);
        bus.time_us = 35000;
        CHECK(port.wait_ready(50) == PortStatus::ok);
        const batdeck::hal::ReadResult r = port.read(frame);
        CHECK(r.status == PortStatus::ok && r.samples == 340 && r.timestamp_us == 5000);
        CHECK(port.read(std::span<IqSample>(frame.data(), 100)).status == PortStatus::wrong_length);
        bus.wait = BusWait::timeout;
        CHECK(port.wait_ready(50) == PortStatus::timeout);
        bus.wait = BusWait::error;
        CHECK(port.wait_ready(50) == PortStatus::bus_error);
        bus.read_ok = false;
        CHECK(port.read(frame).status == PortStatus::bus_error);
        bus.write_ok = false;
        CHECK(port.configure(MeasurementConfig{}) == PortStatus::bus_error);
        CHECK(port.trigger() == PortStatus::not_configured);
    }
}

void check_conversion() {
    using batdeck_cf::to_velocity_command;
    const batdeck::control::Setpoint sp{0.5F, 0.0F, 30.0F, true};
    const batdeck_cf::VelocityCommand c = to_velocity_command(sp, 0.3F);
    CHECK(near(c.vx_mps, 0.5F) && near(c.vy_mps, 0.0F) && near(c.z_m, 0.3F) &&
          near(c.yaw_rate_dps, 30.0F) && !c.motors_off);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const batdeck_cf::VelocityCommand bad =
        to_velocity_command(batdeck::control::Setpoint{nan, 1.0e31F, 500.0F, true}, nan);
    CHECK(bad.vx_mps == 0.0F && bad.vy_mps == 0.0F && bad.z_m == 0.0F);
    CHECK(near(bad.yaw_rate_dps, 120.0F));  // limited
    CHECK(batdeck_cf::hover_at(-1.0F).z_m == 0.0F);
    CHECK(near(batdeck_cf::hover_at(9.0F).z_m, 1.5F));
    CHECK(batdeck_cf::motors_off().motors_off);
}

struct Rig {
    FakeBus bus;
    batdeck_cf::IcuPort<FakeBus> port{bus};
    std::array<IqSample, 340> frame{};
    batdeck_cf::OaApp<batdeck_cf::IcuPort<FakeBus>> app{port, frame, 7};
    batdeck_cf::AppParams params{};

    batdeck_cf::AppOutput tick() {
        bus.time_us += 30000;
        return app.tick(params);
    }
};

void check_flight() {
    Rig rig;
    CHECK(rig.app.start(batdeck_cf::paper_measurement()).ok());
    batdeck_cf::AppOutput o = rig.tick();
    CHECK(!o.send && o.state == FlightState::idle && o.step.fresh());

    // Take-off: hover setpoints only, height ramped at 0.3 m/s (9 mm per 30 ms).
    rig.params.enable = true;
    float z = 0.0F;
    int ticks = 0;
    do {
        o = rig.tick();
        CHECK(o.send && !o.command.motors_off);
        CHECK(o.command.vx_mps == 0.0F && o.command.yaw_rate_dps == 0.0F);
        CHECK(o.command.z_m >= z && o.command.z_m <= z + 0.0091F);
        z = o.command.z_m;
    } while (o.state == FlightState::takeoff && ++ticks < 100);
    CHECK(o.state == FlightState::flying && near(z, 0.30F));
    CHECK(ticks >= 30 && ticks <= 36);

    // Free range: forward speed rises by at most 0.05 m/s per period, to 1.15 m/s.
    float v = 0.0F;
    for (int k = 0; k < 30; ++k) {
        o = rig.tick();
        CHECK(o.send && o.state == FlightState::flying);
        CHECK(o.command.vx_mps <= v + 0.0501F && near(o.command.z_m, 0.30F));
        CHECK(o.command.yaw_rate_dps == 0.0F);
        v = o.command.vx_mps;
    }
    CHECK(near(v, 1.15F));

    // An obstacle at 0.30 m: stop and turn at 83.25 deg/s (after the EMA has risen).
    rig.bus.echo_index = index_for(0.30F);
    for (int k = 0; k < 3; ++k) { o = rig.tick(); }
    CHECK(o.step.detection.has_target() && near(o.step.detection.distance_m, 0.30F, 0.02F));
    CHECK(o.command.vx_mps == 0.0F && near(std::fabs(o.command.yaw_rate_dps), 83.25F));

    // Telemetry.
    rig.app.publish(batdeck_cf_log);
    CHECK(batdeck_cf_log.target == 1 && batdeck_cf_log.frame == 0 && batdeck_cf_log.port == 0);
    CHECK(batdeck_cf_log.state == static_cast<std::uint8_t>(FlightState::flying));
    CHECK(batdeck_cf_log.mode == static_cast<std::uint8_t>(batdeck::control::OaMode::blocked));
    CHECK(near(batdeck_cf_log.distance_m, 0.30F, 0.02F) && batdeck_cf_log.amplitude > 6000.0F);

    // A threshold above the echo: free again; an invalid one is ignored.
    rig.params.threshold_lsb = 20000.0F;
    o = rig.tick();
    CHECK(!o.step.detection.has_target() && near(rig.app.threshold_lsb(), 20000.0F));
    rig.params.threshold_lsb = -1.0F;
    o = rig.tick();
    CHECK(near(rig.app.threshold_lsb(), 20000.0F));
    rig.params.threshold_lsb = batdeck::paper_threshold;
    rig.bus.echo_index = -1;

    // Disable: land at 0.2 m/s, motors off for 10 periods, relax the priority, idle.
    rig.params.enable = false;
    z = 0.30F;
    ticks = 0;
    do {
        o = rig.tick();
        CHECK(o.send && o.command.vx_mps == 0.0F && o.command.yaw_rate_dps == 0.0F);
        CHECK(o.command.z_m <= z);
        z = o.command.z_m;
    } while (o.state == FlightState::landing && ++ticks < 200);
    CHECK(o.state == FlightState::motors_off && z <= 0.05F);
    int off = 0;
    do {
        o = rig.tick();
        CHECK(o.send && o.command.motors_off);
        ++off;
    } while (!o.relax_priority && off < 50);
    CHECK(off == 10 && o.state == FlightState::idle);
    o = rig.tick();
    CHECK(!o.send && !o.relax_priority && o.state == FlightState::idle);
}

void check_sensor_loss() {
    Rig rig;
    CHECK(rig.app.start(batdeck_cf::paper_measurement()).ok());
    rig.params.enable = true;
    batdeck_cf::AppOutput o;
    for (int k = 0; k < 60; ++k) { o = rig.tick(); }
    CHECK(o.state == FlightState::flying && o.command.vx_mps > 0.0F);

    // The sensor stops answering: no forward motion at once, hover, then land after 1 s.
    rig.bus.wait = BusWait::timeout;
    o = rig.tick();
    CHECK(o.send && o.command.vx_mps == 0.0F && o.state == FlightState::flying);
    int ticks = 1;
    while (o.state == FlightState::flying && ticks < 100) {
        o = rig.tick();
        CHECK(o.command.vx_mps == 0.0F);
        ++ticks;
    }
    CHECK(o.state == FlightState::landing && ticks >= 33 && ticks <= 35);
    // Data returns, enable is still set: the landing goes on (locked out), no take-off.
    rig.bus.wait = BusWait::ready;
    while (o.state == FlightState::landing || o.state == FlightState::motors_off) {
        o = rig.tick();
    }
    CHECK(o.state == FlightState::locked_out);
    for (int k = 0; k < 5; ++k) {
        o = rig.tick();
        CHECK(!o.send && o.state == FlightState::locked_out);
    }
    rig.params.enable = false;
    o = rig.tick();
    CHECK(o.state == FlightState::idle && !o.send);
    rig.params.enable = true;
    o = rig.tick();
    CHECK(o.state == FlightState::takeoff && o.send);
}

void check_no_sensor() {
    Rig rig;
    rig.bus.open_ok = false;
    {
        const batdeck::hal::StartResult r = rig.app.start(batdeck_cf::paper_measurement());
        CHECK(r == batdeck::hal::StartStatus::port_refused && r.port == PortStatus::bus_error);
    }
    rig.params.enable = true;
    batdeck_cf::AppOutput o = rig.tick();
    CHECK(!o.send && o.state == FlightState::locked_out);
    CHECK(o.step.port == PortStatus::not_configured);
    // The sensor appears later: the app retries on the ground, but stays locked out while
    // enable is still set.
    rig.params.enable = false;
    rig.bus.open_ok = true;
    for (int k = 0; k < 40; ++k) { o = rig.tick(); }
    CHECK(o.state == FlightState::idle && o.step.fresh() && rig.bus.writes >= 1);
    CHECK(!o.send);
}

// The several-sensor app: four ICU-30201s (one fake bus each) and the Multi-ranger's ranges.
template <bool PitchCatch = false>
struct SpatialRigOf {
    std::array<FakeBus, 4> bus{};
    std::array<batdeck_cf::IcuPort<FakeBus>, 4> port{
        batdeck_cf::IcuPort<FakeBus>{bus[0]}, batdeck_cf::IcuPort<FakeBus>{bus[1]},
        batdeck_cf::IcuPort<FakeBus>{bus[2]}, batdeck_cf::IcuPort<FakeBus>{bus[3]}};
    batdeck_cf::IcuPort<FakeBus>* ports[4]{&port[0], &port[1], &port[2], &port[3]};
    std::array<IqSample, 340> frame{};
    batdeck_cf::SpatialApp<batdeck_cf::IcuPort<FakeBus>, 4, PitchCatch> app{ports, frame, 7};
    batdeck_cf::AppParams params{};
    batdeck_cf::TofRanges tof{32.767F, 32.767F, 32.767F, 32.767F};  // out of range: free
    bool with_tof = true;
    const batdeck_cf::EstimatedPose* pose = nullptr;  // the state estimate, when fed

    batdeck_cf::SpatialOutput<4> tick() {
        for (FakeBus& b : bus) { b.time_us += 30000; }
        return app.tick(params, with_tof ? &tof : nullptr, pose);
    }
};
using SpatialRig = SpatialRigOf<false>;

// The picture's memory: an obstacle the left sensor saw at 0.8 m stays in the picture when the
// drone turns toward it (the state estimate's yaw), although no sensor hears it any more; without
// a pose nothing is remembered.
bool remembers_after_turn(bool with_pose, const batdeck::hal::SensorMount (&x4)[4]) {
    SpatialRig rig;
    batdeck_cf::EstimatedPose pose{};
    rig.pose = with_pose ? &pose : nullptr;
    rig.with_tof = false;
    CHECK(rig.app.start(x4, 4, false, batdeck_cf::paper_measurement()) == PortStatus::ok);
    CHECK(rig.app.picture().memory_hold_s() == 1.5F);
    rig.params.enable = true;
    batdeck_cf::SpatialOutput<4> o = rig.tick();
    int ticks = 0;
    while (o.state != FlightState::flying && ++ticks < 100) { o = rig.tick(); }
    CHECK(o.state == FlightState::flying);
    rig.bus[1].echo_index = index_for(0.8F);          // the left sensor (yaw 90)
    for (int k = 0; k < 27; ++k) { o = rig.tick(); }  // three of its slots
    rig.bus[1].echo_index = -1;
    pose.yaw_deg = 90.0F;                            // the drone has turned toward it
    for (int k = 0; k < 3; ++k) { o = rig.tick(); }  // the front sensor fires: fresh, no echo
    return o.view.forward.range.kind == batdeck::control::RangeMeasurement::Kind::obstacle &&
           near(o.view.forward.range.distance_m, 0.8F, 0.1F);
}

// Pitch-catch: each sensor listens to its clockwise neighbour's pings; what the left sensor hears
// of the front's ping becomes a range at their bisector (45°); a listener out of sync with its
// transmitter is refused and its pair drops out; an app without listen pipelines refuses the
// schedule.
void check_pitch_catch(const batdeck::hal::SensorMount (&x4)[4]) {
    batdeck_cf::SpatialSettings pc;
    pc.array.schedule.mode = batdeck::hal::ScheduleMode::pitch_catch;
    SpatialRig plain;
    CHECK(plain.app.start(x4, 4, false, batdeck_cf::paper_measurement(), batdeck::paper_threshold,
                          pc) == PortStatus::bad_config);

    SpatialRigOf<true> rig;
    rig.with_tof = false;
    CHECK(rig.app.start(x4, 4, false, batdeck_cf::paper_measurement(), batdeck::paper_threshold,
                        pc) == PortStatus::ok);
    CHECK(rig.app.array().schedule().slot_count() == 9);
    CHECK(rig.app.picture().source_count() == 8);  // 4 own + 4 pairs
    const std::uint8_t left_pair = rig.app.listen_source(1);
    CHECK(left_pair == 5);
    CHECK(near(rig.app.picture().source(left_pair).bearing_deg, 45.0F, 0.01F));
    CHECK(rig.app.picture().source(left_pair).kind == batdeck::control::RangeSensorKind::bistatic);
    rig.params.enable = true;
    batdeck_cf::SpatialOutput<4> o = rig.tick();
    int ticks = 0;
    while (o.state != FlightState::flying && ++ticks < 100) { o = rig.tick(); }
    CHECK(o.state == FlightState::flying);
    CHECK(rig.bus[1].listens > 0 && rig.bus[0].listens > 0);
    rig.bus[1].echo_index = index_for(0.5F);
    for (int k = 0; k < 9; ++k) { o = rig.tick(); }
    using Kind = batdeck::control::RangeMeasurement::Kind;
    const batdeck::control::SourceReading& r = rig.app.picture().reading(left_pair);
    CHECK(r.kind == Kind::obstacle && near(r.distance_m, 0.5F, 0.03F));
    const batdeck::control::SectorRange s45 = rig.app.picture().sector(45.0F, 5.0F, o.step.now_us);
    CHECK(s45.range.kind == Kind::obstacle && s45.source == left_pair);
    // the left sensor's clock 1 ms ahead: not in sync with the front's ping, refused
    rig.bus[1].time_us += 1000;
    for (int k = 0; k < 3; ++k) { o = rig.tick(); }
    CHECK(rig.app.picture().reading(left_pair).kind == Kind::no_data);
    CHECK(rig.app.picture().sector(45.0F, 5.0F, o.step.now_us).range.kind == Kind::no_data);
}

void check_spatial() {
    SpatialRig rig;
    constexpr batdeck::hal::SensorMount x4[4] = {{0.0F, 0.02F, 0.0F, 50000.0F},
                                                 {90.0F, 0.0F, 0.02F, 50000.0F},
                                                 {180.0F, -0.02F, 0.0F, 50000.0F},
                                                 {-90.0F, 0.0F, -0.02F, 50000.0F}};
    CHECK(rig.app.start(x4, 4, true, batdeck_cf::paper_measurement()) == PortStatus::ok);
    // one f_op, back lobes that do not isolate: one sensor per slot, the front one in two of three
    CHECK(rig.app.array().schedule().slot_count() == 9);
    CHECK(rig.app.picture().source_count() == 8);
    batdeck_cf::SpatialOutput<4> o = rig.tick();
    CHECK(!o.send && o.state == FlightState::idle && o.step.count == 1);
    CHECK(o.step.readings[0].timestamp_us == rig.bus[0].time_us);

    rig.params.enable = true;
    int ticks = 0;
    do { o = rig.tick(); } while (o.state != FlightState::flying && ++ticks < 100);
    CHECK(o.state == FlightState::flying);
    for (int k = 0; k < 40; ++k) { o = rig.tick(); }
    CHECK(o.send && o.command.vx_mps > 1.0F && o.command.yaw_rate_dps == 0.0F);

    // Glass ahead: the ultrasound sees it at 0.30 m, the front ToF reads through it (far return):
    // the echo is not erased; stop and turn toward the freer side (the right: the left ToF sees
    // a wall at 0.5 m).
    rig.bus[0].echo_index = index_for(0.30F);
    rig.tof.front_m = 3.2F;
    rig.tof.left_m = 0.5F;
    for (int k = 0; k < 12; ++k) { o = rig.tick(); }
    CHECK(o.view.forward.range.kind == batdeck::control::RangeMeasurement::Kind::obstacle);
    CHECK(near(o.view.forward.range.distance_m, 0.30F, 0.03F));
    CHECK(o.command.vx_mps == 0.0F && o.command.yaw_rate_dps < 0.0F);
    rig.app.publish(batdeck_cf_log);
    CHECK(batdeck_cf_log.target == 1 && near(batdeck_cf_log.distance_m, 0.30F, 0.03F));

    // Upholstery ahead: the ultrasound misses it, the ToF sees it at 0.4 m: still an obstacle.
    rig.bus[0].echo_index = -1;
    rig.tof.front_m = 0.4F;
    for (int k = 0; k < 8; ++k) { o = rig.tick(); }
    CHECK(o.command.vx_mps == 0.0F && near(o.view.forward.range.distance_m, 0.4F, 0.01F));

    // Every forward source gone (front sensor times out, the Multi-ranger not read): no forward
    // motion at once, then the landing after 1 s.
    rig.tof.front_m = 32.767F;
    for (int k = 0; k < 8; ++k) { o = rig.tick(); }
    CHECK(o.command.vx_mps > 0.0F);
    rig.bus[0].wait = BusWait::timeout;
    rig.with_tof = false;
    for (int k = 0; k < 8; ++k) {
        o = rig.tick();
        if (k >= 4) { CHECK(o.command.vx_mps == 0.0F && !o.view.forward.known()); }
    }
    ticks = 0;
    while (o.state == FlightState::flying && ++ticks < 100) { o = rig.tick(); }
    CHECK(o.state == FlightState::landing && ticks > 20 && ticks < 40);

    CHECK(remembers_after_turn(true, x4));
    CHECK(!remembers_after_turn(false, x4));
    check_pitch_catch(x4);

    // A bad start is refused with the cause (no sensor answers).
    SpatialRig dead;
    for (FakeBus& b : dead.bus) { b.open_ok = false; }
    CHECK(dead.app.start(x4, 4, false, batdeck_cf::paper_measurement()) == PortStatus::bus_error);
    dead.params.enable = true;
    CHECK(dead.tick().state == FlightState::locked_out);
}

}  // namespace

int main() {
    check_measurement_mapping();
    check_port();
    check_conversion();
    check_flight();
    check_sensor_loss();
    check_no_sensor();
    check_spatial();
    std::printf("host_check: %s (app object %zu bytes)\n", failures == 0 ? "ok" : "FAILED",
                sizeof(batdeck_cf::OaApp<batdeck_cf::IcuPort<FakeBus>>));
    return failures == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}

// SPDX-License-Identifier: Apache-2.0
// The sensor array: slots fired as scheduled, time stamps, faults, pitch-catch listening,
// cross-talk rejection, and publishing into the obstacle picture.

#include <batdeck/batdeck.hpp>
#include <batdeck/control/direction_controller.hpp>
#include <batdeck/control/obstacle_picture.hpp>
#include <batdeck/hal/crosstalk.hpp>
#include <batdeck/hal/sensor_array.hpp>
#include <batdeck/host/synthetic_echo.hpp>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

namespace {

using batdeck::Detection;
using batdeck::IqSample;
using batdeck::hal::ArraySettings;
using batdeck::hal::CrosstalkGate;
using batdeck::hal::CrosstalkSettings;
using batdeck::hal::CrosstalkVerdict;
using batdeck::hal::MeasurementConfig;
using batdeck::hal::PortStatus;
using batdeck::hal::ReadResult;
using batdeck::hal::ScheduleMode;
using batdeck::hal::SensorMount;

// Shared clock of the fake deck: one period per step.
struct Clock {
    std::uint64_t now_us = 2'000'000;
};

// A sensor that sees a wall at `wall_m`; `foreign_m` > 0 adds a second, closer "echo" that
// only appears while it shares the slot (its position depends on the trigger offset).
class FakeSensor {
public:
    Clock* clock = nullptr;
    float wall_m = 2.0F;
    bool fail_next = false;
    bool rewind_next = false;  // the next frame's timestamp lies before the previous frame's
    std::vector<std::uint32_t> offsets;  // trigger_after() delays seen
    std::vector<std::uint32_t> listens;
    bool listening = false;
    float foreign_m = 0.0F;
    float f_op_hz = 50000.0F;

    PortStatus configure(const MeasurementConfig&) { return PortStatus::ok; }
    PortStatus trigger() { return trigger_after(0); }
    PortStatus trigger_after(std::uint32_t delay_us) {
        offsets.push_back(delay_us);
        listening = false;
        stamp_ = clock->now_us + delay_us;
        triggered_ = true;
        return PortStatus::ok;
    }
    PortStatus listen_after(std::uint32_t delay_us) {
        listens.push_back(delay_us);
        listening = true;
        stamp_ = clock->now_us + delay_us;
        triggered_ = true;
        return PortStatus::ok;
    }
    PortStatus wait_ready(std::uint32_t) {
        if (fail_next) {
            fail_next = false;
            triggered_ = false;
            return PortStatus::timeout;
        }
        return triggered_ ? PortStatus::ok : PortStatus::timeout;
    }
    ReadResult read(std::span<IqSample> frame) {
        triggered_ = false;
        const float d = foreign_m > 0.0F ? foreign_m : wall_m;
        echo_(frame, d);
        if (rewind_next) {
            rewind_next = false;
            stamp_ = last_ - 1'000;
        }
        last_ = stamp_;
        return {PortStatus::ok, static_cast<std::uint16_t>(frame.size()), stamp_};
    }
    [[nodiscard]] float operating_frequency_hz() const { return f_op_hz; }
    [[nodiscard]] std::uint64_t now_us() const { return clock->now_us; }

private:
    batdeck::host::SyntheticEcho echo_{11};
    std::uint64_t stamp_ = 0;
    std::uint64_t last_ = 0;
    bool triggered_ = false;
};

static_assert(batdeck::hal::IqPort<FakeSensor>);

using Array = batdeck::hal::SensorArray<FakeSensor, batdeck::reference_pipeline, 4>;
static_assert(Array::can_delay && Array::can_listen);

constexpr SensorMount x4[4] = {{0.0F, 0.015F, 0.0F, 50000.0F},
                               {90.0F, 0.0F, 0.015F, 50000.0F},
                               {180.0F, -0.015F, 0.0F, 50000.0F},
                               {-90.0F, 0.0F, -0.015F, 50000.0F}};

struct Deck {
    Clock clock;
    std::array<FakeSensor, 4> s;
    std::array<batdeck::reference_pipeline, 4> p;
    std::array<batdeck::reference_pipeline, 4> l;
    std::array<IqSample, 340> buffer{};
    Array array;

    Deck()
        : array({&s[0], &s[1], &s[2], &s[3]}, {&p[0], &p[1], &p[2], &p[3]}, buffer,
                {&l[0], &l[1], &l[2], &l[3]}) {
        for (std::size_t i = 0; i < 4; ++i) {
            s[i].clock = &clock;
            s[i].wall_m = 1.0F + 0.5F * static_cast<float>(i);
        }
    }
    PortStatus start(ScheduleMode mode, std::size_t count = 4) {
        ArraySettings a;
        a.schedule.mode = mode;
        a.schedule.back_lobe_db = 40.0F;  // a horn whose back lobe isolates: opposite sensors share
        return array.start(x4, count, MeasurementConfig{}, a);
    }
    batdeck::hal::ArrayStep<4> step() {
        clock.now_us += 30'000;
        return array.step();
    }
};

TEST(SensorArray, GroupsFireAsScheduledWithSpacedTriggersAndTimeStamps) {
    Deck d;
    ASSERT_EQ(d.start(ScheduleMode::groups), PortStatus::ok);
    ASSERT_EQ(d.array.schedule().slot_count(), 2U);
    for (int k = 0; k < 8; ++k) {
        const auto st = d.step();
        ASSERT_EQ(st.count, 2U);
        EXPECT_EQ(st.slot_index, static_cast<std::size_t>(k % 2));
        EXPECT_FLOAT_EQ(st.dt_s, 0.030F);
        for (std::size_t j = 0; j < st.count; ++j) {
            const auto& r = st.readings[j];
            EXPECT_EQ(r.sensor % 2, static_cast<unsigned>(k % 2));
            EXPECT_TRUE(r.exposed);
            EXPECT_TRUE(r.fresh());
            EXPECT_EQ(r.timestamp_us, st.now_us + r.trigger_offset_us);
            ASSERT_TRUE(r.detection.has_target());
            EXPECT_NEAR(r.detection.distance_m, d.s[r.sensor].wall_m, 0.1F);
        }
        // the two transmitters 1 ms apart, their order reversed every cycle
        const bool reversed = (k / 2) % 2 == 1;
        EXPECT_EQ(st.readings[0].trigger_offset_us, 0U);
        EXPECT_EQ(st.readings[1].trigger_offset_us, 1000U);
        EXPECT_EQ(st.readings[0].sensor < st.readings[1].sensor, !reversed) << k;
    }
}

TEST(SensorArray, RoundRobinSlotsAreNotExposedAndPassTheGate) {
    Deck d;
    ASSERT_EQ(d.start(ScheduleMode::round_robin), PortStatus::ok);
    for (int k = 0; k < 8; ++k) {
        const auto st = d.step();
        ASSERT_EQ(st.count, 1U);
        EXPECT_EQ(st.readings[0].sensor, static_cast<unsigned>(k % 4));
        EXPECT_FALSE(st.readings[0].exposed);
        EXPECT_EQ(st.readings[0].verdict, CrosstalkVerdict::clean);
        EXPECT_EQ(st.readings[0].trust(), batdeck::control::Trust::trusted);
    }
}

TEST(SensorArray, PitchCatchListenersListenInSync) {
    Deck d;
    ASSERT_EQ(d.start(ScheduleMode::pitch_catch, 3), PortStatus::ok);
    // the front transmits; its partner (the left) listens, the back (the left's) does not
    auto st = d.step();
    ASSERT_EQ(st.count, 2U);
    int listeners = 0;
    for (std::size_t j = 0; j < st.count; ++j) {
        const auto& r = st.readings[j];
        EXPECT_EQ(r.transmitter, 0U);
        EXPECT_FALSE(r.exposed);
        if (r.listening) {
            ++listeners;
            EXPECT_EQ(r.sensor, 1U);
            EXPECT_EQ(r.trigger_offset_us, 0U);
            EXPECT_EQ(r.timestamp_us, st.readings[0].timestamp_us);
            EXPECT_TRUE(d.s[r.sensor].listening);
        }
    }
    EXPECT_EQ(listeners, 1);
    EXPECT_EQ(d.s[0].offsets.size(), 1U);
    EXPECT_EQ(d.s[1].listens.size(), 1U);
    EXPECT_TRUE(d.s[1].offsets.empty());
    EXPECT_TRUE(d.s[2].listens.empty());
    // the left transmits: the front and the back listen
    (void)d.step();
    st = d.step();
    ASSERT_EQ(st.count, 3U);
    for (std::size_t j = 0; j < st.count; ++j) {
        EXPECT_EQ(st.readings[j].transmitter, 1U);
        EXPECT_EQ(st.readings[j].listening, st.readings[j].sensor != 1U);
    }
}

// The listeners' echoes in the picture: each pair a source at its bisector; a failed listener
// or a transmitter that did not ping drops that source, not the others.
TEST(SensorArray, PublishesPitchCatchEchoesAsBistaticRanges) {
    Deck d;
    ASSERT_EQ(d.start(ScheduleMode::pitch_catch, 3), PortStatus::ok);
    batdeck::hal::BistaticGeometry<4> g;
    ASSERT_EQ(g.configure(x4, 3), batdeck::hal::BistaticStatus::ok);
    using batdeck::control::RangeMeasurement;
    using batdeck::control::RangeSensorKind;
    // sources: the three sensors, then the listening of the left (partner: front, 45°) and of
    // the front (partner: left, 45°); the back's listening (to the left, 135°) is not used
    const batdeck::control::RangeSource src[5] = {{0.0F},
                                                  {90.0F},
                                                  {180.0F},
                                                  {45.0F, RangeSensorKind::bistatic, 0.2F},
                                                  {45.0F, RangeSensorKind::bistatic, 0.2F}};
    batdeck::control::ObstaclePicture<5> picture;
    ASSERT_EQ(picture.configure(src, 5), batdeck::control::PictureStatus::ok);
    const std::uint8_t own[4] = {0, 1, 2, 0xFF};
    const std::uint8_t listen[4] = {4, 3, 0xFF, 0xFF};
    d.s[1].wall_m = 0.9F;  // what the left hears of the front's ping
    auto st = d.step();
    ASSERT_EQ(st.count, 2U);
    const auto& lr = st.readings[1];
    ASSERT_TRUE(lr.listening);
    const batdeck::hal::BistaticRange b = Array::bistatic(st, lr, g);
    ASSERT_TRUE(b.ok()) << batdeck::hal::to_string(b.status);
    EXPECT_NEAR(b.bearing_deg, 45.0F, 1e-3F);
    Array::publish(st, picture, own, listen, g);
    ASSERT_TRUE(picture.fresh(3, st.now_us));
    EXPECT_EQ(picture.reading(3).kind, RangeMeasurement::Kind::obstacle);
    EXPECT_NEAR(picture.reading(3).distance_m, b.range.distance_m, 1e-6F);
    EXPECT_NEAR(picture.reading(3).distance_m, lr.detection.distance_m, 0.02F);
    EXPECT_EQ(picture.reading(3).timestamp_us, lr.timestamp_us);
    // the 45° sector: the pair's obstacle (the front's own wall is 1.0 m)
    const auto s45 = picture.sector(45.0F, 10.0F, st.now_us);
    EXPECT_EQ(s45.source, 3U);
    // a transmitter's own reading is not a listener's
    EXPECT_EQ(Array::bistatic(st, st.readings[0], g).status,
              batdeck::hal::BistaticStatus::bad_pair);

    // the front's trigger fails: the left heard no known ping, its pair is dropped
    d.s[0].fail_next = true;
    st = d.step();
    EXPECT_EQ(Array::bistatic(st, st.readings[1], g).status, batdeck::hal::BistaticStatus::no_ping);
    Array::publish(st, picture, own, listen, g);
    EXPECT_FALSE(picture.fresh(3, st.now_us));
    EXPECT_EQ(picture.reading(3).kind, RangeMeasurement::Kind::no_data);
    // the left transmits and fails: its own source and the front's listening drop
    d.s[1].fail_next = true;
    st = d.step();
    ASSERT_EQ(st.readings[0].sensor, 0U);
    ASSERT_EQ(st.readings[1].sensor, 1U);
    EXPECT_FALSE(st.readings[1].fresh());
    Array::publish(st, picture, own, listen, g);
    EXPECT_FALSE(picture.fresh(1, st.now_us));
    EXPECT_FALSE(picture.fresh(4, st.now_us));  // the front heard no known ping
    EXPECT_EQ(picture.reading(4).kind, RangeMeasurement::Kind::no_data);
    EXPECT_EQ(picture.reading(4).timestamp_us, st.readings[0].timestamp_us);
}

// One round-robin sensor publishing into a one-source picture: the fault tests' deck.
struct OneSensorPicture {
    Deck d;
    batdeck::control::ObstaclePicture<1> picture;
    bool ready = false;

    OneSensorPicture() {
        const batdeck::control::RangeSource src[1] = {{0.0F}};
        ready = d.start(ScheduleMode::round_robin, 1) == PortStatus::ok &&
                picture.configure(src, 1) == batdeck::control::PictureStatus::ok;
    }
    // One step, published: sensor 0 to source 0.
    batdeck::hal::ArrayStep<4> step() {
        static constexpr std::uint8_t own[4] = {0, 0xFF, 0xFF, 0xFF};
        static constexpr std::uint8_t none[4] = {0xFF, 0xFF, 0xFF, 0xFF};
        const auto st = d.step();
        Array::publish(st, picture, own, none);
        return st;
    }
};

TEST(SensorArray, FaultsAreReadingsWithoutTrustThatDropTheRange) {
    OneSensorPicture o;
    ASSERT_TRUE(o.ready);
    auto st = o.step();
    EXPECT_TRUE(o.picture.fresh(0, st.now_us));
    o.d.s[0].fail_next = true;
    st = o.step();
    EXPECT_EQ(st.readings[0].port, PortStatus::timeout);
    EXPECT_EQ(st.readings[0].trust(), batdeck::control::Trust::none);
    EXPECT_FALSE(o.picture.fresh(0, st.now_us));
    EXPECT_EQ(o.picture.sector(0.0F, 10.0F, st.now_us).range.kind,
              batdeck::control::RangeMeasurement::Kind::no_data);
}

TEST(SensorArray, AnOlderTimestampIsStaleAndDropsTheRange) {
    OneSensorPicture o;
    ASSERT_TRUE(o.ready);
    auto st = o.step();
    ASSERT_TRUE(o.picture.fresh(0, st.now_us));
    o.d.s[0].rewind_next = true;
    st = o.step();
    EXPECT_EQ(st.readings[0].port, PortStatus::ok);
    EXPECT_TRUE(st.readings[0].stale);
    EXPECT_EQ(st.readings[0].trust(), batdeck::control::Trust::none);
    EXPECT_FALSE(o.picture.fresh(0, st.now_us));
    st = o.step();  // newer again
    EXPECT_FALSE(st.readings[0].stale);
    EXPECT_TRUE(o.picture.fresh(0, st.now_us));
}

TEST(SensorArray, RefusesBadStarts) {
    Deck d;
    ArraySettings a;
    EXPECT_EQ(d.array.start(x4, 0, MeasurementConfig{}, a), PortStatus::bad_config);
    EXPECT_EQ(d.array.start(x4, 5, MeasurementConfig{}, a), PortStatus::bad_config);
    MeasurementConfig short_frame;
    short_frame.samples = 100;
    EXPECT_EQ(d.array.start(x4, 4, short_frame, a), PortStatus::bad_config);
    a.crosstalk.tolerance_m = -1.0F;
    EXPECT_EQ(d.array.start(x4, 4, MeasurementConfig{}, a), PortStatus::bad_config);
    EXPECT_FALSE(d.array.configured());
    EXPECT_EQ(d.array.step().count, 0U);
    // pitch-catch needs listen pipelines
    Clock clock;
    std::array<FakeSensor, 4> s;
    for (auto& x : s) { x.clock = &clock; }
    std::array<batdeck::reference_pipeline, 4> p;
    std::array<IqSample, 340> buffer{};
    Array bare({&s[0], &s[1], &s[2], &s[3]}, {&p[0], &p[1], &p[2], &p[3]}, buffer);
    ArraySettings pc;
    pc.schedule.mode = ScheduleMode::pitch_catch;
    EXPECT_EQ(bare.start(x4, 2, MeasurementConfig{}, pc), PortStatus::bad_config);
    EXPECT_EQ(bare.start(x4, 2, MeasurementConfig{}, ArraySettings{}), PortStatus::ok);
}

TEST(CrosstalkGate, ExposedDetectionsNeedAConsistentPredecessor) {
    const CrosstalkSettings s;
    CrosstalkGate g;
    Detection near;
    near.target = true;
    near.distance_m = 0.8F;
    Detection jump = near;
    jump.distance_m = 1.3F;
    Detection free;
    EXPECT_EQ(g(near, 1'000'000, false, s), CrosstalkVerdict::clean);
    EXPECT_EQ(g(near, 1'060'000, true, s), CrosstalkVerdict::confirmed);
    EXPECT_EQ(g(jump, 1'120'000, true, s), CrosstalkVerdict::unconfirmed);
    EXPECT_EQ(g(jump, 1'180'000, true, s), CrosstalkVerdict::confirmed);  // it stayed
    EXPECT_EQ(g(free, 1'240'000, true, s), CrosstalkVerdict::confirmed);
    EXPECT_EQ(g(near, 1'300'000, true, s), CrosstalkVerdict::unconfirmed);  // after free
    // closing speed: 0.8 -> 0.72 in 60 ms is within 0.1 + 1.5 x 0.06
    Detection closer = near;
    closer.distance_m = 0.72F;
    EXPECT_EQ(g(closer, 1'360'000, true, s), CrosstalkVerdict::confirmed);
    // too old a predecessor confirms nothing
    EXPECT_EQ(g(closer, 2'000'000, true, s), CrosstalkVerdict::unconfirmed);
    EXPECT_EQ(g(Detection::rejected(batdeck::FrameStatus::missing), 2'100'000, true, s),
              CrosstalkVerdict::confirmed);  // no target: nothing to confirm
}

TEST(SensorArray, AlternatingForeignEchoIsRejectedOwnEchoKept) {
    Deck d;
    ASSERT_EQ(d.start(ScheduleMode::all_together, 2), PortStatus::ok);
    const batdeck::control::RangeSource src[2] = {{0.0F}, {90.0F}};
    batdeck::control::ObstaclePicture<2> picture;
    ASSERT_EQ(picture.configure(src, 2), batdeck::control::PictureStatus::ok);
    const std::uint8_t own[4] = {0, 1, 0xFF, 0xFF};
    const std::uint8_t none[4] = {0xFF, 0xFF, 0xFF, 0xFF};
    int unconfirmed = 0;
    for (int k = 0; k < 12; ++k) {
        // sensor 0 hears sensor 1's ping 17 cm closer or farther than 0.9 m, by the order
        d.s[0].foreign_m = k % 2 == 0 ? 0.73F : 1.07F;
        if (k < 4) { d.s[0].foreign_m = 0.0F; }  // the wall only, to start with
        const auto st = d.step();
        Array::publish(st, picture, own, none);
        for (std::size_t j = 0; j < st.count; ++j) {
            if (st.readings[j].sensor == 0 && k >= 5) {
                unconfirmed += st.readings[j].verdict == CrosstalkVerdict::unconfirmed ? 1 : 0;
            }
        }
        // the phantom at 0.73 m never becomes the trusted forward range; held readings expire
        const auto f = picture.sector(0.0F, 10.0F, st.now_us);
        if (f.range.kind == batdeck::control::RangeMeasurement::Kind::obstacle) {
            EXPECT_GT(f.range.distance_m, 0.78F) << k;
        }
        if (k >= 1 && k < 4) { EXPECT_TRUE(f.known()) << k; }
    }
    EXPECT_GE(unconfirmed, 4);  // most of the 7 exposed frames after the first
}

}  // namespace

// start() says which check refused, and the sensor it concerns.
TEST(SensorArray, StartSaysWhichCauseRefused) {
    using batdeck::hal::ArrayStartStatus;
    Deck d;
    ArraySettings a;
    EXPECT_EQ(d.array.start(x4, 0, MeasurementConfig{}, a).status, ArrayStartStatus::bad_count);
    MeasurementConfig bad_period;
    bad_period.period_ms = 1;
    const auto m = d.array.start(x4, 4, bad_period, a);
    EXPECT_EQ(m.status, ArrayStartStatus::bad_measurement);
    EXPECT_EQ(m.measurement, batdeck::hal::MeasurementConfigStatus::bad_period);
    EXPECT_EQ(m, PortStatus::bad_config);  // as before for callers of the port status
    MeasurementConfig amplitudes;
    amplitudes.format = batdeck::SampleFormat::amplitude;  // into an I/Q buffer: nonsense
    EXPECT_EQ(d.array.start(x4, 4, amplitudes, a).status, ArrayStartStatus::format_mismatch);
    MeasurementConfig short_frame;
    short_frame.samples = 100;
    EXPECT_EQ(d.array.start(x4, 4, short_frame, a).status, ArrayStartStatus::buffer_mismatch);
    ArraySettings spacing;
    spacing.trigger_spacing_us = 50000;
    EXPECT_EQ(d.array.start(x4, 4, MeasurementConfig{}, spacing).status,
              ArrayStartStatus::bad_array_settings);
    SensorMount bad_mounts[4] = {x4[0], x4[1], x4[2], x4[3]};
    bad_mounts[2].yaw_deg = 1000.0F;
    const auto s = d.array.start(bad_mounts, 4, MeasurementConfig{}, a);
    EXPECT_EQ(s.status, ArrayStartStatus::bad_schedule);
    EXPECT_EQ(s.schedule, batdeck::hal::ScheduleStatus::bad_mount);
    EXPECT_STREQ(to_string(s), to_string(batdeck::hal::ScheduleStatus::bad_mount));
    batdeck::PipelineSettings bad_threshold;
    bad_threshold.threshold = -1.0F;
    const auto p = d.array.start(x4, 4, MeasurementConfig{}, a, bad_threshold);
    EXPECT_EQ(p.status, ArrayStartStatus::settings_refused);
    EXPECT_EQ(p.sensor, 0U);
    EXPECT_NE(p.settings, batdeck::ConfigStatus::ok);
    EXPECT_FALSE(d.array.configured());
    const auto ok = d.array.start(x4, 4, MeasurementConfig{}, a);
    EXPECT_TRUE(ok.ok());
    EXPECT_EQ(ok, PortStatus::ok);
    EXPECT_STREQ(to_string(ok), "ok");
}

// start() without pipeline settings keeps each pipeline's own (it used to reset them to the
// defaults: a threshold set before start() was silently undone).
TEST(SensorArray, StartKeepsEachPipelinesThreshold) {
    Deck d;
    ASSERT_EQ(d.p[0].set_threshold(2500.0F), batdeck::ConfigStatus::ok);
    ASSERT_EQ(d.p[1].set_threshold(9000.0F), batdeck::ConfigStatus::ok);
    d.s[0].f_op_hz = 51000.0F;
    ASSERT_EQ(d.start(ScheduleMode::groups), PortStatus::ok);
    EXPECT_EQ(d.p[0].settings().threshold, 2500.0F);
    EXPECT_EQ(d.p[1].settings().threshold, 9000.0F);
    EXPECT_EQ(d.p[2].settings().threshold, batdeck::paper_threshold);
    EXPECT_EQ(d.p[0].settings().geometry.f_op_hz, 51000.0F);  // the port's calibrated f_op
    // explicit settings replace them all
    batdeck::PipelineSettings ps;
    ps.threshold = 7000.0F;
    ASSERT_TRUE(d.array.start(x4, 4, MeasurementConfig{}, ArraySettings{}, ps).ok());
    for (const auto& p : d.p) { EXPECT_EQ(p.settings().threshold, 7000.0F); }
    EXPECT_EQ(d.p[0].settings().geometry.f_op_hz, 51000.0F);
}

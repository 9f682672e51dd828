// SPDX-License-Identifier: Apache-2.0
// Firing schedules: groups from the mounting, round-robin, pitch-catch, all together.

#include <batdeck/hal/schedule.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

namespace {

using batdeck::hal::FiringSchedule;
using batdeck::hal::FiringSlot;
using batdeck::hal::ScheduleMode;
using batdeck::hal::ScheduleSettings;
using batdeck::hal::ScheduleStatus;
using batdeck::hal::SensorMount;

// four sensors on a 3 cm deck looking front, left, back, right
constexpr SensorMount x4[4] = {{0.0F, 0.015F, 0.0F, 50000.0F},
                               {90.0F, 0.0F, 0.015F, 50000.0F},
                               {180.0F, -0.015F, 0.0F, 50000.0F},
                               {-90.0F, 0.0F, -0.015F, 50000.0F}};

ScheduleSettings mode(ScheduleMode m) {
    ScheduleSettings s;
    s.mode = m;
    return s;
}

// no slot holds two transmitters that hear each other, and every sensor transmits
template <std::size_t N>
void expect_valid_groups(const FiringSchedule<N>& sch) {
    unsigned seen = 0;
    for (std::size_t k = 0; k < sch.slot_count(); ++k) {
        const FiringSlot s = sch.slot(k);
        seen |= s.transmit;
        for (std::size_t i = 0; i < sch.sensor_count(); ++i) {
            for (std::size_t j = i + 1; j < sch.sensor_count(); ++j) {
                if (s.transmits(i) && s.transmits(j)) { EXPECT_FALSE(sch.hear(i, j)) << i << j; }
            }
        }
    }
    EXPECT_EQ(seen, (1U << sch.sensor_count()) - 1U);
}

// a horn whose back lobe is 40 dB down: back-to-back sensors do not hear each other
ScheduleSettings isolating() {
    ScheduleSettings s;
    s.back_lobe_db = 40.0F;
    return s;
}

TEST(FiringSchedule, TheBackLobeDecidesWhetherOppositeSensorsShare) {
    // the ICU-30201's horn: 25 dB down behind, less than the 34 dB a close wall's echo needs,
    // so on one f_op every pair hears each other: one sensor per slot
    FiringSchedule<4> sch;
    ASSERT_EQ(sch.configure(x4, 4, ScheduleSettings{}), ScheduleStatus::ok);
    EXPECT_TRUE(sch.hear(0, 2));
    EXPECT_TRUE(sch.hear(1, 3));
    // the forward sensor twice before each other: front, front, left, front, front, back, ...
    ASSERT_EQ(sch.slot_count(), 9U);
    const unsigned order[9] = {0b0001U, 0b0001U, 0b0010U, 0b0001U, 0b0001U,
                               0b0100U, 0b0001U, 0b0001U, 0b1000U};
    for (std::size_t k = 0; k < 9; ++k) {
        EXPECT_EQ(sch.slot(k).transmit, order[k]) << k;
        EXPECT_FALSE(sch.slot(k).shared());
    }
    EXPECT_EQ(sch.revisit_slots(0), 2U);  // the worst gap: across the other sensor's slot
    EXPECT_EQ(sch.revisit_slots(2), 9U);
    expect_valid_groups(sch);
    // every other slot
    ScheduleSettings once;
    once.forward_repeat = 1;
    ASSERT_EQ(sch.configure(x4, 4, once), ScheduleStatus::ok);
    ASSERT_EQ(sch.slot_count(), 6U);
    EXPECT_EQ(sch.slot(2).transmit, 0b0001U);
    EXPECT_EQ(sch.slot(3).transmit, 0b0100U);
    EXPECT_EQ(sch.revisit_slots(0), 2U);
    EXPECT_EQ(sch.revisit_slots(3), 6U);
    // without the interleave: plain one sensor per slot
    ScheduleSettings plain;
    plain.forward_repeat = 0;
    ASSERT_EQ(sch.configure(x4, 4, plain), ScheduleStatus::ok);
    ASSERT_EQ(sch.slot_count(), 4U);
    EXPECT_EQ(sch.revisit_slots(0), 4U);
    ScheduleSettings too_many;
    too_many.forward_repeat = 4;
    EXPECT_EQ(sch.configure(x4, 4, too_many), ScheduleStatus::bad_settings);
    // the sensor closest to forward leads, whatever its index
    const SensorMount turned[3] = {{90.0F, 0.0F, 0.02F, 50000.0F},
                                   {-10.0F, 0.02F, 0.0F, 50000.0F},
                                   {-90.0F, 0.0F, -0.02F, 50000.0F}};
    FiringSchedule<3> three;
    ASSERT_EQ(three.configure(turned, 3, ScheduleSettings{}), ScheduleStatus::ok);
    ASSERT_EQ(three.slot_count(), 6U);
    EXPECT_EQ(three.slot(0).transmit, 0b010U);
    EXPECT_EQ(three.slot(1).transmit, 0b010U);
    EXPECT_EQ(three.slot(2).transmit, 0b001U);
    EXPECT_EQ(three.revisit_slots(1), 2U);
    EXPECT_EQ(three.revisit_slots(0), 6U);
    expect_valid_groups(three);
    ASSERT_EQ(sch.configure(x4, 4, ScheduleSettings{}), ScheduleStatus::ok);
    // exactly at the isolation it isolates
    ScheduleSettings edge;
    edge.back_lobe_db = edge.isolation_db;
    ASSERT_EQ(sch.configure(x4, 4, edge), ScheduleStatus::ok);
    EXPECT_FALSE(sch.hear(0, 2));
    EXPECT_EQ(sch.slot_count(), 2U);
    // sensors far apart in f_op still share, whatever the back lobe
    SensorMount split[4] = {x4[0], x4[1], x4[2], x4[3]};
    split[2].f_op_hz = 58000.0F;
    split[3].f_op_hz = 58000.0F;
    ASSERT_EQ(sch.configure(split, 4, ScheduleSettings{}), ScheduleStatus::ok);
    EXPECT_FALSE(sch.hear(0, 2));
    EXPECT_TRUE(sch.hear(2, 3));
    EXPECT_EQ(sch.slot_count(), 2U);
    expect_valid_groups(sch);
}

TEST(FiringSchedule, FourWayDeckFiresOppositeSensorsTogether) {
    FiringSchedule<4> sch;
    ASSERT_EQ(sch.configure(x4, 4, isolating()), ScheduleStatus::ok);
    // 90° apart: beams plus side lobes overlap; 180° apart: they do not
    EXPECT_TRUE(sch.hear(0, 1));
    EXPECT_TRUE(sch.hear(1, 2));
    EXPECT_FALSE(sch.hear(0, 2));
    EXPECT_FALSE(sch.hear(1, 3));
    ASSERT_EQ(sch.slot_count(), 2U);
    EXPECT_EQ(sch.slot(0).transmit, 0b0101U);
    EXPECT_EQ(sch.slot(1).transmit, 0b1010U);
    EXPECT_TRUE(sch.slot(0).shared());
    expect_valid_groups(sch);
}

TEST(FiringSchedule, OverlappingBeamsNeverShareASlot) {
    const SensorMount two[2] = {{30.0F, 0.0F, 0.01F, 50000.0F}, {-30.0F, 0.0F, -0.01F, 50000.0F}};
    FiringSchedule<2> sch;
    ASSERT_EQ(sch.configure(two, 2, ScheduleSettings{}), ScheduleStatus::ok);
    EXPECT_TRUE(sch.hear(0, 1));
    EXPECT_EQ(sch.slot_count(), 2U);
    EXPECT_FALSE(sch.slot(0).shared());
    expect_valid_groups(sch);
}

TEST(FiringSchedule, SensorsFarApartInFrequencyDoNotHearEachOther) {
    const SensorMount two[2] = {{0.0F, 0.0F, 0.0F, 45000.0F}, {10.0F, 0.0F, 0.0F, 55000.0F}};
    FiringSchedule<2> sch;
    ASSERT_EQ(sch.configure(two, 2, ScheduleSettings{}), ScheduleStatus::ok);
    EXPECT_FALSE(sch.hear(0, 1));
    EXPECT_EQ(sch.slot_count(), 1U);
    ScheduleSettings wide;
    wide.receive_band_hz = 20000.0F;
    ASSERT_EQ(sch.configure(two, 2, wide), ScheduleStatus::ok);
    EXPECT_EQ(sch.slot_count(), 2U);
}

TEST(FiringSchedule, ASensorInsideAnotherBeamHearsItDirectly) {
    // back to back axes (no beam overlap), but the second sits 20 cm in front of the first
    const SensorMount pair[2] = {{0.0F, 0.0F, 0.0F, 50000.0F}, {180.0F, 0.2F, 0.0F, 50000.0F}};
    FiringSchedule<2> sch;
    ASSERT_EQ(sch.configure(pair, 2, isolating()), ScheduleStatus::ok);
    EXPECT_TRUE(sch.hear(0, 1));
    EXPECT_EQ(sch.slot_count(), 2U);
    // the same axes on the same spot: nothing to hear
    const SensorMount apart[2] = {{0.0F, 0.0F, 0.0F, 50000.0F}, {180.0F, -0.2F, 0.0F, 50000.0F}};
    ASSERT_EQ(sch.configure(apart, 2, isolating()), ScheduleStatus::ok);
    EXPECT_FALSE(sch.hear(0, 1));
}

TEST(FiringSchedule, RoundRobinPitchCatchAndAllTogether) {
    FiringSchedule<4> sch;
    ASSERT_EQ(sch.configure(x4, 4, mode(ScheduleMode::round_robin)), ScheduleStatus::ok);
    ASSERT_EQ(sch.slot_count(), 4U);
    for (std::size_t k = 0; k < 4; ++k) {
        EXPECT_EQ(sch.slot(k).transmit, 1U << k);
        EXPECT_EQ(sch.slot(k).listen, 0U);
    }
    // front, left, back: the front listens to the left, the left to the front (of its two
    // neighbours the clockwise one), the back to the left; the front's slot repeated
    ASSERT_EQ(sch.configure(x4, 3, mode(ScheduleMode::pitch_catch)), ScheduleStatus::ok);
    EXPECT_EQ(sch.listens_to(0), 1U);
    EXPECT_EQ(sch.listens_to(1), 0U);
    EXPECT_EQ(sch.listens_to(2), 1U);
    ASSERT_EQ(sch.slot_count(), 6U);
    const FiringSlot pc[6] = {{0b001, 0b010}, {0b001, 0b010}, {0b010, 0b101},
                              {0b001, 0b010}, {0b001, 0b010}, {0b100, 0b000}};
    for (std::size_t k = 0; k < 6; ++k) {
        EXPECT_EQ(sch.slot(k).transmit, pc[k].transmit) << k;
        EXPECT_EQ(sch.slot(k).listen, pc[k].listen) << k;
        EXPECT_FALSE(sch.slot(k).shared());
    }
    EXPECT_EQ(sch.listen_revisit_slots(1), 2U);  // slots 0, 1, 3, 4
    EXPECT_EQ(sch.listen_revisit_slots(0), 6U);
    EXPECT_EQ(sch.revisit_slots(1), 2U);  // it listens or transmits in every slot but 5
    ASSERT_EQ(sch.configure(x4, 4, mode(ScheduleMode::all_together)), ScheduleStatus::ok);
    ASSERT_EQ(sch.slot_count(), 1U);
    EXPECT_EQ(sch.slot(0).transmit, 0b1111U);
    EXPECT_TRUE(sch.slot(0).shared());
}

TEST(FiringSchedule, PitchCatchPairsEveryAdjacentPairOfFourOnce) {
    // us-x4: each sensor listens to its clockwise neighbour, so each listener hears one
    // transmitter only and the four pairs at 45°, 135°, -135°, -45° are each measured
    FiringSchedule<4> sch;
    ASSERT_EQ(sch.configure(x4, 4, mode(ScheduleMode::pitch_catch)), ScheduleStatus::ok);
    EXPECT_EQ(sch.listens_to(0), 3U);
    EXPECT_EQ(sch.listens_to(1), 0U);
    EXPECT_EQ(sch.listens_to(2), 1U);
    EXPECT_EQ(sch.listens_to(3), 2U);
    // the groups' order (front twice before each other sensor), each with its listener
    ASSERT_EQ(sch.slot_count(), 9U);
    const std::uint8_t tx[9] = {1, 1, 2, 1, 1, 4, 1, 1, 8};
    for (std::size_t k = 0; k < 9; ++k) {
        EXPECT_EQ(sch.slot(k).transmit, tx[k]) << k;
        for (std::size_t i = 0; i < 4; ++i) {
            EXPECT_EQ(sch.slot(k).listens(i), sch.slot(k).transmits(sch.listens_to(i))) << k;
        }
    }
    EXPECT_EQ(sch.revisit_slots(0), 2U);
    EXPECT_EQ(sch.listen_revisit_slots(1), 2U);
    EXPECT_EQ(sch.listen_revisit_slots(0), 9U);
    // other modes pair nobody
    ASSERT_EQ(sch.configure(x4, 4, mode(ScheduleMode::groups)), ScheduleStatus::ok);
    for (std::size_t i = 0; i < 4; ++i) { EXPECT_EQ(sch.listens_to(i), 0xFFU); }
}

TEST(FiringSchedule, PitchCatchNeedsAPartnerInReachAndInBand) {
    FiringSchedule<4> sch;
    // back to back: 180° apart, no overlap to listen into
    const SensorMount pair[4] = {{0.0F, 0.02F, 0.0F, 50000.0F}, {180.0F, -0.02F, 0.0F, 50000.0F}};
    ASSERT_EQ(sch.configure(pair, 2, mode(ScheduleMode::pitch_catch)), ScheduleStatus::ok);
    EXPECT_EQ(sch.listens_to(0), 0xFFU);
    EXPECT_EQ(sch.slot(0).listen, 0U);
    EXPECT_EQ(sch.slot(1).listen, 0U);
    EXPECT_EQ(sch.listen_revisit_slots(0), 0U);
    // ±30°: each listens to the other
    const SensorMount x2[4] = {{30.0F, 0.02F, 0.01F, 50000.0F}, {-30.0F, 0.02F, -0.01F, 50000.0F}};
    ASSERT_EQ(sch.configure(x2, 2, mode(ScheduleMode::pitch_catch)), ScheduleStatus::ok);
    EXPECT_EQ(sch.listens_to(0), 1U);
    EXPECT_EQ(sch.listens_to(1), 0U);
    EXPECT_EQ(sch.slot(0).listen, 0b10U);
    // the same with f_op 8 kHz apart: neither demodulates the other's ping
    SensorMount apart[4] = {x2[0], x2[1]};
    apart[1].f_op_hz = 58000.0F;
    ASSERT_EQ(sch.configure(apart, 2, mode(ScheduleMode::pitch_catch)), ScheduleStatus::ok);
    EXPECT_EQ(sch.listens_to(0), 0xFFU);
    EXPECT_EQ(sch.slot(0).listen, 0U);
}

TEST(FiringSchedule, AdvanceCyclesThroughTheSlots) {
    FiringSchedule<4> sch;
    ASSERT_EQ(sch.configure(x4, 4, mode(ScheduleMode::round_robin)), ScheduleStatus::ok);
    for (unsigned k = 0; k < 9; ++k) {
        EXPECT_EQ(sch.next_slot(), k % 4);
        EXPECT_EQ(sch.advance().transmit, 1U << (k % 4));
    }
}

TEST(FiringSchedule, BadInputIsRefusedWithTheCause) {
    FiringSchedule<4> sch;
    EXPECT_EQ(sch.configure(x4, 0, ScheduleSettings{}), ScheduleStatus::bad_count);
    EXPECT_EQ(sch.configure(x4, 5, ScheduleSettings{}), ScheduleStatus::bad_count);
    SensorMount bad[4] = {x4[0], x4[1], x4[2], x4[3]};
    bad[2].yaw_deg = std::numeric_limits<float>::quiet_NaN();
    EXPECT_EQ(sch.configure(bad, 4, ScheduleSettings{}), ScheduleStatus::bad_mount);
    // A finite but absurd yaw used to hang configure (1e30 - 360 == 1e30 in the heading loop).
    bad[2].yaw_deg = 1.0e30F;
    EXPECT_EQ(sch.configure(bad, 4, ScheduleSettings{}), ScheduleStatus::bad_mount);
    bad[2].yaw_deg = 720.0F;
    EXPECT_EQ(sch.configure(bad, 4, ScheduleSettings{}), ScheduleStatus::bad_mount);
    bad[2].yaw_deg = 719.0F;  // a heading of -1 degree: accepted
    FiringSchedule<4> other;
    EXPECT_EQ(other.configure(bad, 4, ScheduleSettings{}), ScheduleStatus::ok);
    bad[2] = x4[2];
    bad[1].f_op_hz = 0.0F;
    EXPECT_EQ(sch.configure(bad, 4, ScheduleSettings{}), ScheduleStatus::bad_mount);
    ScheduleSettings s;
    s.beam_width_deg = 0.0F;
    EXPECT_EQ(sch.configure(x4, 4, s), ScheduleStatus::bad_settings);
    s = ScheduleSettings{};
    s.side_lobe_guard_deg = std::numeric_limits<float>::infinity();
    EXPECT_EQ(sch.configure(x4, 4, s), ScheduleStatus::bad_settings);
    s = ScheduleSettings{};
    s.back_lobe_db = -1.0F;
    EXPECT_EQ(sch.configure(x4, 4, s), ScheduleStatus::bad_settings);
    s = ScheduleSettings{};
    s.isolation_db = std::numeric_limits<float>::quiet_NaN();
    EXPECT_EQ(sch.configure(x4, 4, s), ScheduleStatus::bad_settings);
    EXPECT_EQ(sch.slot_count(), 0U);  // nothing configured yet
    EXPECT_EQ(sch.advance().transmit, 0U);
    EXPECT_STRNE(to_string(ScheduleStatus::bad_mount), "unknown");
}

TEST(FiringSchedule, IsConstinit) {
    static constinit FiringSchedule<4> s{};
    EXPECT_EQ(s.slot_count(), 0U);
    EXPECT_FLOAT_EQ(batdeck::heading_difference_deg(170.0F, -170.0F), 20.0F);
}

}  // namespace

// SPDX-License-Identifier: Apache-2.0
// The direction-aware controller: the paper's rules on the fused forward range, turns toward
// the freer side, bit-identical to OaController with one sensor, the same fail-safe.

#include <batdeck/control/direction_controller.hpp>
#include <batdeck/control/oa_controller.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>

namespace {

using batdeck::control::DirectionController;
using batdeck::control::DirectionSettings;
using batdeck::control::OaController;
using batdeck::control::OaMode;
using batdeck::control::ObstaclePicture;
using batdeck::control::PictureStatus;
using batdeck::control::RangeMeasurement;
using batdeck::control::RangeSensorKind;
using batdeck::control::RangeSource;
using batdeck::control::Setpoint;

constexpr float period_s = 0.030F;
constexpr std::uint64_t period_us = 30'000;

bool same_bits(const Setpoint& a, const Setpoint& b) {
    return std::memcmp(&a.forward_mps, &b.forward_mps, sizeof(float)) == 0 &&
           std::memcmp(&a.lateral_mps, &b.lateral_mps, sizeof(float)) == 0 &&
           std::memcmp(&a.yaw_rate_dps, &b.yaw_rate_dps, sizeof(float)) == 0 &&
           a.hold_height == b.hold_height;
}

TEST(DirectionController, OneSensorIsThePapersControllerBitForBit) {
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
        std::mt19937 gen(static_cast<std::uint32_t>(seed));
        std::uniform_real_distribution<float> dist(0.05F, 5.0F);
        std::uniform_int_distribution<int> kind(0, 19);
        OaController paper(seed);
        DirectionController mine(seed);
        const RangeSource front[1] = {{0.0F, RangeSensorKind::ultrasound, 0.1F}};
        ObstaclePicture<1> picture;
        ASSERT_EQ(picture.configure(front, 1), PictureStatus::ok);
        std::uint64_t t = 1'000'000;
        float d = 2.0F;
        for (int k = 0; k < 3000; ++k) {  // 90 s: several exploration ticks
            d += std::uniform_real_distribution<float>(-0.08F, 0.06F)(gen);
            if (d < 0.05F || d > 5.0F) { d = dist(gen); }
            RangeMeasurement m = RangeMeasurement::obstacle_at(d);
            const int kk = kind(gen);
            if (kk == 0) { m = RangeMeasurement::missing(); }
            if (kk == 1) { m = RangeMeasurement::free_range(); }
            if (kk == 2) {
                m = RangeMeasurement::obstacle_at(std::numeric_limits<float>::quiet_NaN());
            }
            if (kk == 3) { m = RangeMeasurement::obstacle_at(-0.5F); }
            if (kk == 4 && k % 7 == 0) {  // an outage of several periods: dropout, then failsafe
                for (int j = 0; j < 5; ++j) {
                    t += period_us;
                    picture.update(0, RangeMeasurement::missing(), t);
                    const Setpoint a = paper(RangeMeasurement::missing(), period_s);
                    const Setpoint b = mine(picture, t, period_s);
                    ASSERT_TRUE(same_bits(a, b)) << "seed " << seed << " step " << k;
                    ASSERT_EQ(paper.mode(), mine.mode());
                }
            }
            float dt = period_s;
            if (kk == 5) { dt = std::numeric_limits<float>::quiet_NaN(); }
            if (kk == 6) { dt = 0.0F; }
            t += period_us;
            picture.update(0, m, t);
            const Setpoint a = paper(m, dt);
            const Setpoint b = mine(picture, t, dt);
            ASSERT_TRUE(same_bits(a, b)) << "seed " << seed << " step " << k << " d " << d;
            ASSERT_EQ(paper.mode(), mine.mode());
            ASSERT_EQ(mine.view().preferred, 0);
        }
    }
}

// front ultrasound plus left and right sensors
struct ThreeWay {
    ObstaclePicture<3> picture;
    DirectionController c;
    std::uint64_t t = 1'000'000;

    explicit ThreeWay(std::uint64_t seed) : c(seed) {
        const RangeSource s[3] = {{0.0F, RangeSensorKind::ultrasound, 0.1F},
                                  {90.0F, RangeSensorKind::tof, 0.1F},
                                  {-90.0F, RangeSensorKind::tof, 0.1F}};
        EXPECT_EQ(picture.configure(s, 3), PictureStatus::ok);
    }
    Setpoint step(RangeMeasurement front, RangeMeasurement left, RangeMeasurement right) {
        t += period_us;
        picture.update(0, front, t);
        picture.update(1, left, t);
        picture.update(2, right, t);
        return c(picture, t, period_s);
    }
};

TEST(DirectionController, TurnsTowardTheFreerSideWhateverTheSeed) {
    for (std::uint64_t seed = 1; seed <= 40; ++seed) {
        for (const bool left_free : {true, false}) {
            ThreeWay w(seed);
            const RangeMeasurement open = RangeMeasurement::free_range();
            const RangeMeasurement wall = RangeMeasurement::obstacle_at(0.5F);
            for (int k = 0; k < 30; ++k) { (void)w.step(open, open, open); }  // cruise
            const Setpoint sp = w.step(RangeMeasurement::obstacle_at(0.6F), left_free ? open : wall,
                                       left_free ? wall : open);
            EXPECT_EQ(w.c.mode(), OaMode::turning);
            EXPECT_EQ(sp.yaw_rate_dps > 0.0F, left_free) << "seed " << seed;  // + = left
            EXPECT_EQ(w.c.view().preferred, left_free ? 1 : -1);
            // the side holds through the turn even when the sides swap
            const Setpoint sp2 = w.step(RangeMeasurement::obstacle_at(0.3F),
                                        left_free ? wall : open, left_free ? open : wall);
            EXPECT_EQ(w.c.mode(), OaMode::blocked);
            EXPECT_EQ(sp2.yaw_rate_dps > 0.0F, left_free);
            EXPECT_FLOAT_EQ(sp2.forward_mps, 0.0F);
        }
    }
}

TEST(DirectionController, EqualOrUnknownSidesKeepTheExplorationSign) {
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
        ThreeWay w(seed);
        OaController paper(seed);
        const RangeMeasurement open = RangeMeasurement::free_range();
        const RangeMeasurement near = RangeMeasurement::obstacle_at(0.6F);
        (void)w.step(open, open, open);
        (void)paper(open, period_s);
        // sides within the margin: the paper's random sign
        const Setpoint a =
            w.step(near, RangeMeasurement::obstacle_at(1.0F), RangeMeasurement::obstacle_at(1.1F));
        EXPECT_EQ(w.c.view().preferred, 0);
        EXPECT_TRUE(same_bits(a, paper(near, period_s)));
    }
    ThreeWay w(3);
    (void)w.step(RangeMeasurement::free_range(), RangeMeasurement::free_range(),
                 RangeMeasurement::free_range());
    (void)w.step(RangeMeasurement::obstacle_at(0.6F), RangeMeasurement::missing(),
                 RangeMeasurement::obstacle_at(0.3F));
    EXPECT_EQ(w.c.view().preferred, 0);  // one side unknown
}

TEST(DirectionController, NoForwardMotionOnUntrustedForwardData) {
    ThreeWay w(1);
    const RangeMeasurement open = RangeMeasurement::free_range();
    Setpoint sp;
    for (int k = 0; k < 40; ++k) { sp = w.step(open, open, open); }
    EXPECT_GT(sp.forward_mps, 1.0F);
    // the front fails while the sides are free: stop at once
    sp = w.step(RangeMeasurement::missing(), open, open);
    EXPECT_FLOAT_EQ(sp.forward_mps, 0.0F);
    EXPECT_EQ(w.c.mode(), OaMode::dropout);
    // the front's reading expires without new data: failsafe
    for (int k = 0; k < 40; ++k) { (void)w.step(open, open, open); }
    w.t += 200'000;
    sp = w.c(w.picture, w.t, 0.2F);
    EXPECT_FLOAT_EQ(sp.forward_mps, 0.0F);
    EXPECT_FLOAT_EQ(sp.yaw_rate_dps, 0.0F);
    EXPECT_EQ(w.c.mode(), OaMode::failsafe);
}

TEST(DirectionController, ASideObstacleThatCloseCountsAsAheadAndTurnsAway) {
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
        for (const bool left_near : {true, false}) {
            ThreeWay w(seed);
            const RangeMeasurement open = RangeMeasurement::free_range();
            Setpoint sp;
            for (int k = 0; k < 40; ++k) { sp = w.step(open, open, open); }
            EXPECT_GT(sp.forward_mps, 1.0F);
            // a chair's edge 0.3 m off the flank, nothing ahead: as if an obstacle were 0.6 m
            // ahead (slow, turning at half the rate), away from it
            const RangeMeasurement edge = RangeMeasurement::obstacle_at(0.3F);
            sp = w.step(open, left_near ? edge : open, left_near ? open : edge);
            EXPECT_EQ(w.c.mode(), OaMode::turning) << "seed " << seed;
            EXPECT_FLOAT_EQ(sp.forward_mps, 0.25F * 0.6F);
            EXPECT_NEAR(std::abs(sp.yaw_rate_dps), 0.5F * 83.25F, 1e-3F);
            EXPECT_EQ(sp.yaw_rate_dps < 0.0F, left_near) << "seed " << seed;  // + = left
            EXPECT_EQ(w.c.view().forward.range.kind, RangeMeasurement::Kind::free);
            // a side obstacle farther than side_stop_m changes nothing
            ThreeWay far(seed);
            OaController paper(seed);
            for (int k = 0; k < 40; ++k) {
                const Setpoint a = far.step(open, RangeMeasurement::obstacle_at(0.46F), open);
                EXPECT_TRUE(same_bits(a, paper(open, period_s)));
            }
        }
    }
}

TEST(DirectionController, ATurnTowardASideThatComesThatCloseTurnsTheOtherWay) {
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
        ThreeWay w(seed);
        const RangeMeasurement open = RangeMeasurement::free_range();
        for (int k = 0; k < 30; ++k) { (void)w.step(open, open, open); }
        // turning left (the left is freer) ...
        Setpoint sp =
            w.step(RangeMeasurement::obstacle_at(0.6F), open, RangeMeasurement::obstacle_at(1.0F));
        ASSERT_GT(sp.yaw_rate_dps, 0.0F);
        // ... until a chair's edge appears 0.25 m on the left: right
        sp = w.step(RangeMeasurement::obstacle_at(0.6F), RangeMeasurement::obstacle_at(0.25F),
                    RangeMeasurement::obstacle_at(1.0F));
        EXPECT_LT(sp.yaw_rate_dps, 0.0F) << "seed " << seed;
        EXPECT_EQ(w.c.view().preferred, -1);
    }
}

TEST(DirectionController, ACloseSideNeverMovesTheDroneOnUntrustedForwardData) {
    ThreeWay w(1);
    const RangeMeasurement open = RangeMeasurement::free_range();
    for (int k = 0; k < 40; ++k) { (void)w.step(open, open, open); }
    const Setpoint sp =
        w.step(RangeMeasurement::missing(), RangeMeasurement::obstacle_at(0.2F), open);
    EXPECT_FLOAT_EQ(sp.forward_mps, 0.0F);
    EXPECT_EQ(w.c.mode(), OaMode::dropout);
    // side_stop_m 0: off
    ThreeWay off(1);
    DirectionSettings s;
    s.side_stop_m = 0.0F;
    ASSERT_EQ(off.c.configure(s), batdeck::ConfigStatus::ok);
    Setpoint a;
    for (int k = 0; k < 40; ++k) { a = off.step(open, RangeMeasurement::obstacle_at(0.2F), open); }
    EXPECT_GT(a.forward_mps, 1.0F);
    s.side_stop_m = std::numeric_limits<float>::quiet_NaN();
    EXPECT_EQ(off.c.configure(s), batdeck::ConfigStatus::bad_distance_band);
    s.side_stop_m = 0.35F;
    for (const float bad : {0.4F, 0.81F, std::numeric_limits<float>::quiet_NaN()}) {
        s.side_turn_range_m = bad;  // must lie in the turning band: never a stop
        EXPECT_EQ(off.c.configure(s), batdeck::ConfigStatus::bad_distance_band) << bad;
    }
}

TEST(DirectionController, ForwardRangeIsTheFusedOne) {
    // ToF free ahead, ultrasound sees glass at 0.3 m: blocked
    const RangeSource s[2] = {{0.0F, RangeSensorKind::ultrasound, 0.1F},
                              {0.0F, RangeSensorKind::tof, 0.1F}};
    ObstaclePicture<2> p;
    ASSERT_EQ(p.configure(s, 2), PictureStatus::ok);
    DirectionController c(2);
    p.update(0, RangeMeasurement::obstacle_at(0.3F), 1000);
    p.update(1, RangeMeasurement::obstacle_at(3.5F), 1000);
    const Setpoint sp = c(p, 1000, period_s);
    EXPECT_EQ(c.mode(), OaMode::blocked);
    EXPECT_FLOAT_EQ(sp.forward_mps, 0.0F);
    EXPECT_FLOAT_EQ(c.view().forward.range.distance_m, 0.3F);
}

TEST(DirectionController, SettingsAreValidated) {
    DirectionController c;
    DirectionSettings s;
    s.side_from_deg = 150.0F;
    EXPECT_EQ(c.configure(s), batdeck::ConfigStatus::bad_distance_band);
    s = DirectionSettings{};
    s.oa.max_yaw_rate_dps = -1.0F;
    EXPECT_EQ(c.configure(s), batdeck::ConfigStatus::bad_speed_limit);
    EXPECT_FLOAT_EQ(c.settings().oa.max_yaw_rate_dps, 83.25F);
    static constinit DirectionController global{};
    EXPECT_EQ(global.mode(), OaMode::failsafe);
}

}  // namespace

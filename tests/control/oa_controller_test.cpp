// SPDX-License-Identifier: Apache-2.0
// The paper's obstacle-avoidance rules, the acceleration limit, exploration and the fail-safe.

#include <batdeck/control/oa_controller.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

namespace {

using batdeck::ConfigStatus;
using batdeck::Detection;
using batdeck::FrameStatus;
using batdeck::control::OaController;
using batdeck::control::OaControllerSettings;
using batdeck::control::OaMode;
using batdeck::control::RangeMeasurement;
using batdeck::control::Setpoint;

constexpr float period_s = 0.030F;

// Runs a controller to its steady state at distance d (enough steps for the speed-up limit).
Setpoint steady(float d, std::uint64_t seed = 7) {
    OaController c(seed);
    Setpoint sp;
    for (int k = 0; k < 60; ++k) { sp = c(RangeMeasurement::obstacle_at(d), period_s); }
    return sp;
}

struct CurvePoint {
    float d_m;
    float v_mps;
    float yaw_abs_dps;
};

TEST(OaController, ScalingCurveMatchesThePaper) {
    // d < 0.4: stop, full turn; 0.4..0.8: linear fall of the yaw rate; v = d / 4, cap 1.15.
    const CurvePoint curve[] = {
        {0.2F, 0.0F, 83.25F}, {0.4F, 0.0F, 83.25F}, {0.6F, 0.15F, 41.625F}, {0.8F, 0.2F, 0.0F},
        {1.0F, 0.25F, 0.0F},  {2.0F, 0.5F, 0.0F},   {4.6F, 1.15F, 0.0F},
    };
    for (const auto& p : curve) {
        const Setpoint sp = steady(p.d_m);
        EXPECT_NEAR(sp.forward_mps, p.v_mps, 1e-5F) << "d = " << p.d_m;
        EXPECT_NEAR(std::fabs(sp.yaw_rate_dps), p.yaw_abs_dps, 1e-3F) << "d = " << p.d_m;
        EXPECT_EQ(sp.lateral_mps, 0.0F);
        EXPECT_TRUE(sp.hold_height);
    }
}

TEST(OaController, VelocityIsCappedBeyondTheSensorRange) {
    EXPECT_FLOAT_EQ(steady(10.0F).forward_mps, 1.15F);
}

TEST(OaController, NoTargetIsFreeRange) {
    OaController c;
    Setpoint sp;
    for (int k = 0; k < 40; ++k) { sp = c(RangeMeasurement::free_range(), period_s); }
    EXPECT_FLOAT_EQ(sp.forward_mps, 1.15F);
    EXPECT_EQ(sp.yaw_rate_dps, 0.0F);
    EXPECT_EQ(c.mode(), OaMode::cruising);
}

TEST(OaController, ZeroToFullSpeedTakes23Measurements) {
    OaController c;
    int steps = 0;
    float previous = 0.0F;
    while (steps < 100) {
        const Setpoint sp = c(RangeMeasurement::free_range(), period_s);
        ++steps;
        EXPECT_LE(sp.forward_mps - previous, 0.05F + 1e-6F);
        previous = sp.forward_mps;
        if (sp.forward_mps >= 1.15F) { break; }
    }
    EXPECT_EQ(steps, 23);
}

TEST(OaController, ObstacleAt30cmStopsForwardMotionInOneStep) {
    OaController c;
    for (int k = 0; k < 40; ++k) { (void)c(RangeMeasurement::free_range(), period_s); }
    ASSERT_FLOAT_EQ(c.last().forward_mps, 1.15F);
    const Setpoint sp = c(RangeMeasurement::obstacle_at(0.30F), period_s);
    EXPECT_EQ(sp.forward_mps, 0.0F);
    EXPECT_FLOAT_EQ(std::fabs(sp.yaw_rate_dps), 83.25F);
    EXPECT_EQ(c.mode(), OaMode::blocked);
}

TEST(OaController, SlowingDownIsNotRateLimited) {
    OaController c;
    for (int k = 0; k < 40; ++k) { (void)c(RangeMeasurement::obstacle_at(4.0F), period_s); }
    ASSERT_FLOAT_EQ(c.last().forward_mps, 1.0F);
    EXPECT_FLOAT_EQ(c(RangeMeasurement::obstacle_at(1.0F), period_s).forward_mps, 0.25F);
}

TEST(OaController, DetectionsFeedTheController) {
    OaController c;
    Detection d;
    d.target = true;
    d.distance_m = 0.3F;
    EXPECT_EQ(c(d, period_s).forward_mps, 0.0F);
    EXPECT_EQ(c.mode(), OaMode::blocked);
    const Detection rejected = Detection::rejected(FrameStatus::all_zero);
    (void)c(rejected, period_s);
    EXPECT_EQ(c.mode(), OaMode::dropout);
}

TEST(OaController, SignChangesOnlyAtTenSecondTicks) {
    // Over a long run, record every sign change: each lies on a tick (a multiple of 10 s).
    OaController c(12345);
    int previous = c.yaw_sign();
    int changes = 0;
    for (int k = 1; k <= 20000; ++k) {  // 600 s
        (void)c(RangeMeasurement::obstacle_at(0.6F), period_s);
        if (c.yaw_sign() != previous) {
            ++changes;
            const double t = k * static_cast<double>(period_s);  // exact clock of the test
            const double phase = std::fmod(t, 10.0);
            EXPECT_TRUE(phase < 0.0301 || phase > 10.0 - 0.001) << "sign changed at t = " << t;
            previous = c.yaw_sign();
        }
    }
    // 60 ticks with fair coin flips: about 30 changes; fewer than 10 would mean no drawing.
    EXPECT_GT(changes, 10);
    EXPECT_LT(changes, 50);
}

TEST(OaController, NoRedrawWhileBlockedAtTheTick) {
    // Blocked (d < 0.4) across every tick for 10 minutes: the direction never changes.
    for (std::uint64_t seed = 1; seed < 20; ++seed) {
        OaController c(seed);
        const int sign = c.yaw_sign();
        for (int k = 0; k < 20000; ++k) {
            const Setpoint sp = c(RangeMeasurement::obstacle_at(0.35F), period_s);
            ASSERT_EQ(c.yaw_sign(), sign);
            ASSERT_FLOAT_EQ(sp.yaw_rate_dps, static_cast<float>(sign) * 83.25F);
        }
    }
}

TEST(OaController, BlockedOnlyAtTheTickSkipsThatDraw) {
    // The same seed with and without an obstacle exactly at the first tick: the draw at the
    // tick is skipped, so the signs differ from the second tick on in a predictable way:
    // the blocked run keeps the initial sign at tick 1.
    constexpr int per_tick = 334;  // 334 * 0.03 s > 10 s
    for (std::uint64_t seed = 1; seed < 64; ++seed) {
        OaController free_run(seed);
        OaController blocked_run(seed);
        const int initial = free_run.yaw_sign();
        for (int k = 0; k < per_tick; ++k) {
            (void)free_run(RangeMeasurement::obstacle_at(2.0F), period_s);
            (void)blocked_run(RangeMeasurement::obstacle_at(k == per_tick - 1 ? 0.3F : 2.0F),
                              period_s);
        }
        EXPECT_EQ(blocked_run.yaw_sign(), initial) << "seed " << seed;
    }
}

TEST(OaController, SeedRepeatsExactly) {
    OaController a(99);
    OaController b(99);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> dist(0.0F, 5.0F);
    for (int k = 0; k < 5000; ++k) {
        const auto m = RangeMeasurement::obstacle_at(dist(rng));
        EXPECT_EQ(a(m, period_s), b(m, period_s));
    }
}

TEST(OaController, DifferentSeedsExploreDifferently) {
    int differing = 0;
    for (std::uint64_t seed = 1; seed < 33; ++seed) {
        OaController a(seed);
        OaController b(seed + 1000);
        for (int k = 0; k < 3400; ++k) {
            (void)a(RangeMeasurement::obstacle_at(0.7F), period_s);
            (void)b(RangeMeasurement::obstacle_at(0.7F), period_s);
            if (a.yaw_sign() != b.yaw_sign()) {
                ++differing;
                break;
            }
        }
    }
    EXPECT_GT(differing, 10);
}

TEST(OaController, DropoutStopsForwardAtOnceAndHoversAfterTheTimeout) {
    OaController c;
    for (int k = 0; k < 40; ++k) { (void)c(RangeMeasurement::obstacle_at(0.6F), period_s); }
    const float yaw = c.last().yaw_rate_dps;
    ASSERT_NE(yaw, 0.0F);
    // First missing measurement: no forward motion, the turn continues.
    Setpoint sp = c(RangeMeasurement::missing(), period_s);
    EXPECT_EQ(sp.forward_mps, 0.0F);
    EXPECT_EQ(sp.yaw_rate_dps, yaw);
    EXPECT_EQ(c.mode(), OaMode::dropout);
    sp = c(RangeMeasurement::missing(), period_s);  // 60 ms
    sp = c(RangeMeasurement::missing(), period_s);  // 90 ms
    EXPECT_EQ(c.mode(), OaMode::dropout);
    sp = c(RangeMeasurement::missing(), period_s);  // 120 ms > 100 ms
    EXPECT_EQ(c.mode(), OaMode::failsafe);
    EXPECT_EQ(sp, (Setpoint{0.0F, 0.0F, 0.0F, true}));
    // Data returns: speeds up again from zero under the acceleration limit.
    sp = c(RangeMeasurement::free_range(), period_s);
    EXPECT_NEAR(sp.forward_mps, 0.05F, 1e-6F);
    EXPECT_EQ(c.mode(), OaMode::cruising);
}

TEST(OaController, NoDataBeforeTheFirstMeasurementIsFailsafe) {
    OaController c;
    EXPECT_EQ(c(RangeMeasurement::missing(), period_s), (Setpoint{0.0F, 0.0F, 0.0F, true}));
    EXPECT_EQ(c.mode(), OaMode::failsafe);
}

TEST(OaController, UntrustworthyDistancesAreNoFreshData) {
    const float bad[] = {std::numeric_limits<float>::quiet_NaN(),
                         std::numeric_limits<float>::infinity(),
                         -std::numeric_limits<float>::infinity(), -0.1F};
    for (const float d : bad) {
        OaController c;
        for (int k = 0; k < 40; ++k) { (void)c(RangeMeasurement::free_range(), period_s); }
        const Setpoint sp = c(RangeMeasurement::obstacle_at(d), period_s);
        EXPECT_EQ(sp.forward_mps, 0.0F) << d;
        EXPECT_EQ(c.mode(), OaMode::dropout) << d;
    }
}

TEST(OaController, BadTimeStepsStopTheDrone) {
    const float bad[] = {std::numeric_limits<float>::quiet_NaN(),
                         std::numeric_limits<float>::infinity(), -0.03F};
    for (const float dt : bad) {
        OaController c;
        for (int k = 0; k < 40; ++k) { (void)c(RangeMeasurement::free_range(), period_s); }
        const float t = c.elapsed_s();
        EXPECT_EQ(c(RangeMeasurement::free_range(), dt), (Setpoint{0.0F, 0.0F, 0.0F, true}));
        EXPECT_EQ(c.mode(), OaMode::bad_time_step);
        EXPECT_EQ(c.elapsed_s(), t);
    }
}

TEST(OaController, HugeTimeStepDoesNotHang) {
    OaController c;
    (void)c(RangeMeasurement::free_range(), 1.0e29F);
    EXPECT_LE(c.last().forward_mps, 1.15F);
}

TEST(OaController, ConfigurationIsValidated) {
    OaController c;
    OaControllerSettings s;
    s.stop_distance_m = 0.9F;  // above the turn distance
    EXPECT_EQ(c.configure(s), ConfigStatus::bad_distance_band);
    s = {};
    s.max_speedup_mps = std::numeric_limits<float>::quiet_NaN();
    EXPECT_EQ(c.configure(s), ConfigStatus::bad_speed_limit);
    s = {};
    s.data_timeout_s = 0.0F;
    EXPECT_EQ(c.configure(s), ConfigStatus::bad_timing);
    EXPECT_EQ(c.settings().stop_distance_m, 0.40F);  // unchanged after the failures
    s = {};
    s.max_yaw_rate_dps = 90.0F;
    s.stop_distance_m = 0.5F;
    ASSERT_EQ(c.configure(s), ConfigStatus::ok);
    const Setpoint sp = c(RangeMeasurement::obstacle_at(0.45F), period_s);
    EXPECT_FLOAT_EQ(std::fabs(sp.yaw_rate_dps), 90.0F);
    EXPECT_EQ(sp.forward_mps, 0.0F);
}

// Long random sequences of detections, dropouts, bad values and time steps: every bound and
// "never forward under 0.40 m / on untrusted data" must hold at every step.
TEST(OaController, PropertyBoundsHoldOnRandomSequences) {
    std::mt19937 rng(2024);
    std::uniform_real_distribution<float> distance(-0.5F, 6.0F);
    std::uniform_real_distribution<float> jitter(0.0F, 0.2F);
    std::uniform_int_distribution<int> kind(0, 19);
    for (std::uint64_t seed = 0; seed < 20; ++seed) {
        OaController c(seed);
        float previous_v = 0.0F;
        float no_data_s = 0.0F;
        for (int k = 0; k < 20000; ++k) {
            const int what = kind(rng);
            RangeMeasurement m = RangeMeasurement::obstacle_at(distance(rng));
            if (what == 0) { m = RangeMeasurement::missing(); }
            if (what == 1) { m = RangeMeasurement::free_range(); }
            if (what == 2) {
                m = RangeMeasurement::obstacle_at(std::numeric_limits<float>::quiet_NaN());
            }
            float dt = what == 3 ? jitter(rng) : period_s;
            if (what == 4 && k % 97 == 0) { dt = -1.0F; }
            const Setpoint sp = c(m, dt);

            ASSERT_GE(sp.forward_mps, 0.0F);
            ASSERT_LE(sp.forward_mps, 1.15F);
            ASSERT_LE(std::fabs(sp.yaw_rate_dps), 83.25F);
            ASSERT_EQ(sp.lateral_mps, 0.0F);
            ASSERT_LE(sp.forward_mps - previous_v, 0.05F + 1e-5F);
            const bool trusted =
                dt >= 0.0F &&
                (m.kind == RangeMeasurement::Kind::free ||
                 (m.kind == RangeMeasurement::Kind::obstacle && m.distance_m >= 0.0F));
            if (!trusted) {
                ASSERT_EQ(sp.forward_mps, 0.0F) << "forward motion on untrusted data, step " << k;
            } else if (m.kind == RangeMeasurement::Kind::obstacle && m.distance_m <= 0.40F) {
                ASSERT_EQ(sp.forward_mps, 0.0F) << "forward under 0.40 m, step " << k;
            }
            no_data_s = trusted ? 0.0F : no_data_s + (dt >= 0.0F ? dt : 0.0F);
            if (no_data_s > 0.1F + 1e-6F) { ASSERT_EQ(sp.yaw_rate_dps, 0.0F); }
            previous_v = sp.forward_mps;
        }
    }
}

}  // namespace

namespace {

TEST(OaController, ResetStartsAFreshRunKeepingTheSettings) {
    batdeck::control::OaController c(3);
    batdeck::control::OaControllerSettings s;
    s.max_forward_mps = 0.8F;
    ASSERT_EQ(c.configure(s), batdeck::ConfigStatus::ok);
    for (int k = 0; k < 40; ++k) {
        (void)c(batdeck::control::RangeMeasurement::free_range(), 0.03F);
    }
    ASSERT_FLOAT_EQ(c.last().forward_mps, 0.8F);
    c.reset(3);
    EXPECT_EQ(c.elapsed_s(), 0.0F);
    EXPECT_EQ(c.last(), batdeck::control::Setpoint{});
    EXPECT_EQ(c.settings().max_forward_mps, 0.8F);
    batdeck::control::OaController fresh(3);
    EXPECT_EQ(c.yaw_sign(), fresh.yaw_sign());
    EXPECT_NEAR(c(batdeck::control::RangeMeasurement::free_range(), 0.03F).forward_mps, 0.05F,
                1e-6F);
}

}  // namespace

// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// The paper's obstacle-avoidance controller (section "OA Algorithm Implementation", Fig.
/// vel_scaling), with a fail-safe the paper leaves implicit.
///
///   d < 0.40 m          forward 0, yaw rate 83.25 °/s (2.5° per 30 ms measurement)
///   0.40 <= d < 0.80 m  |yaw rate| falls linearly from 83.25 °/s to 0
///   d >= 0.80 m         no turning
///   d > 0.40 m          forward velocity d / 4 per second, at most 1.15 m/s (4.6 m)
///   velocity rises by at most 0.05 m/s per measurement and falls without limit
///   every 10 s the turn direction is drawn at random, unless d < 0.40 m at that tick
///   no obstacle detected = free range (4.6 m)
///
/// Fail-safe: a measurement it cannot trust (no fresh data, a rejected frame, a NaN,
/// infinite or negative distance) never produces forward motion: forward velocity drops to
/// 0 at once and the turn in progress continues; after `data_timeout_s` (100 ms, about three
/// periods) without fresh data the yaw rate is 0 too, until data returns. A bad time step
/// (NaN, infinite or negative) stops the drone as well. Time is an input, never read from a
/// clock.

#include <cstdint>

#include "batdeck/control/exploration.hpp"
#include "batdeck/control/setpoint.hpp"
#include "batdeck/core/status.hpp"

namespace batdeck::control {

/// The controller's distance bands, speed limits and timing (defaults: the paper's values).
/// configure() validates them.
struct OaControllerSettings {
    float stop_distance_m = 0.40F;        ///< below: no forward motion, full-rate turn
    float turn_distance_m = 0.80F;        ///< below: turning, faster the closer
    float free_range_m = 4.6F;            ///< distance assumed when nothing is detected
    float max_yaw_rate_dps = 83.25F;      ///< 2.5° per 30 ms measurement
    float velocity_per_metre_hz = 0.25F;  ///< forward velocity = d / 4 per second
    float max_forward_mps = 1.15F;        ///< the cap (d / 4 at 4.6 m)
    float max_speedup_mps = 0.05F;        ///< per measurement; slowing down is not limited
    float exploration_period_s = 10.0F;   ///< turn direction redrawn at these ticks
    float data_timeout_s = 0.100F;        ///< no fresh data for longer: hover (v = 0, yaw = 0)

    /// ok, or the first group that is not finite and positive or out of order:
    /// bad_distance_band (stop < turn <= free range), bad_speed_limit, bad_timing.
    [[nodiscard]] constexpr ConfigStatus validate() const noexcept {
        const auto positive = [](float x) { return x > 0.0F && x < 1.0e30F; };  // NaN fails
        if (!(positive(stop_distance_m) && positive(turn_distance_m) && positive(free_range_m)) ||
            !(stop_distance_m < turn_distance_m && turn_distance_m <= free_range_m)) {
            return ConfigStatus::bad_distance_band;
        }
        if (!(positive(max_yaw_rate_dps) && positive(velocity_per_metre_hz) &&
              positive(max_forward_mps) && positive(max_speedup_mps))) {
            return ConfigStatus::bad_speed_limit;
        }
        if (!(positive(exploration_period_s) && positive(data_timeout_s))) {
            return ConfigStatus::bad_timing;
        }
        return ConfigStatus::ok;
    }
};

/// What the controller did in its latest step (for logs and tests).
enum class OaMode : std::uint8_t {
    cruising,       ///< d >= turn distance: straight ahead
    turning,        ///< stop <= d < turn: forward and turning
    blocked,        ///< d < stop: rotating in place
    dropout,        ///< no fresh data, within the timeout: no forward motion, turn continues
    failsafe,       ///< no fresh data for longer than the timeout: hovering
    bad_time_step,  ///< dt was NaN, infinite or negative: hovering, clock not advanced
};

/// The mode's name (a static string), for logs.
[[nodiscard]] constexpr const char* to_string(OaMode m) noexcept {
    switch (m) {
        case OaMode::cruising: return "cruising";
        case OaMode::turning: return "turning";
        case OaMode::blocked: return "blocked";
        case OaMode::dropout: return "dropout";
        case OaMode::failsafe: return "failsafe";
        case OaMode::bad_time_step: return "bad time step";
    }
    return "unknown";
}

/// The obstacle-avoidance controller: one call per measurement period turns a
/// RangeMeasurement and the time step into a velocity Setpoint (see the file's rules).
/// constexpr-constructible, so a controller at namespace scope can be `constinit`.
class OaController {
public:
    /// Default settings; `seed` seeds the exploration sign's random draws.
    constexpr explicit OaController(std::uint64_t seed = 1) noexcept
        : explore_(seed, OaControllerSettings{}.exploration_period_s) {
        apply(OaControllerSettings{});
    }

    /// Back to the state after construction (velocity 0, clock 0, no data yet) with a new
    /// exploration seed; the settings are kept. E.g. at take-off, after sensing on the ground.
    constexpr void reset(std::uint64_t seed) noexcept {
        explore_ = ExplorationSign(seed, s_.exploration_period_s);
        velocity_mps_ = 0.0F;
        yaw_rate_dps_ = 0.0F;
        elapsed_s_ = 0.0F;
        data_age_s_ = 0.0F;
        distance_m_ = 0.0F;
        has_distance_ = false;
        mode_ = OaMode::failsafe;
        preferred_sign_ = 0;
    }

    /// The turn direction to use instead of the exploration draw: +1 left, -1 right, 0 the
    /// paper's random exploration sign (the default). The draws go on either way, so a
    /// controller that never prefers a side behaves exactly as the paper's.
    constexpr void prefer_turn(int sign) noexcept {
        preferred_sign_ = static_cast<std::int8_t>(sign > 0 ? 1 : (sign < 0 ? -1 : 0));
    }
    /// The preferred turn direction: +1, -1, or 0 (none, the exploration sign decides).
    [[nodiscard]] constexpr int preferred_turn() const noexcept { return preferred_sign_; }

    /// Applies new settings; on error keeps the previous ones and says why.
    [[nodiscard]] constexpr ConfigStatus configure(const OaControllerSettings& s) noexcept {
        const ConfigStatus status = s.validate();
        if (status == ConfigStatus::ok) { apply(s); }
        return status;
    }
    /// The settings in use.
    [[nodiscard]] constexpr const OaControllerSettings& settings() const noexcept { return s_; }

    /// One control step: `m` is this period's measurement, `dt_s` the time since the
    /// previous step.
    Setpoint operator()(RangeMeasurement m, float dt_s) noexcept {
        if (!(dt_s >= 0.0F && dt_s < 1.0e30F)) {  // NaN, infinite or negative
            mode_ = OaMode::bad_time_step;
            velocity_mps_ = 0.0F;
            yaw_rate_dps_ = 0.0F;
            return output();
        }
        elapsed_s_ += dt_s;

        bool fresh = m.kind != RangeMeasurement::Kind::no_data;
        float d = s_.free_range_m;
        if (m.kind == RangeMeasurement::Kind::obstacle) {
            d = m.distance_m;
            if (!(d >= 0.0F && d < 1.0e30F)) { fresh = false; }  // NaN, inf, negative
        }
        if (fresh) {
            data_age_s_ = 0.0F;
            distance_m_ = d < s_.free_range_m ? d : s_.free_range_m;
            has_distance_ = true;
        } else {
            data_age_s_ += dt_s;
        }

        // The tick sees the latest trusted distance: a turn away from a close obstacle is not
        // reversed just because one measurement went missing at the tick.
        const bool blocked = has_distance_ && distance_m_ < s_.stop_distance_m;
        (void)explore_.advance(dt_s, blocked);

        if (!fresh) {
            velocity_mps_ = 0.0F;  // never forward on data we cannot trust
            if (data_age_s_ > s_.data_timeout_s || !has_distance_) {
                mode_ = OaMode::failsafe;
                yaw_rate_dps_ = 0.0F;
            } else {
                mode_ = OaMode::dropout;
            }
            return output();
        }

        const float sign =
            static_cast<float>(preferred_sign_ != 0 ? preferred_sign_ : explore_.sign());
        float yaw_magnitude = 0.0F;
        float target_mps = 0.0F;
        if (distance_m_ < s_.stop_distance_m) {
            mode_ = OaMode::blocked;
            yaw_magnitude = s_.max_yaw_rate_dps;
        } else {
            if (distance_m_ < s_.turn_distance_m) {
                mode_ = OaMode::turning;
                yaw_magnitude =
                    s_.max_yaw_rate_dps * ((s_.turn_distance_m - distance_m_) * inverse_band_);
            } else {
                mode_ = OaMode::cruising;
            }
            // d = stop distance exactly: still no forward motion ("d > 0.40 m" moves).
            if (distance_m_ > s_.stop_distance_m) {
                target_mps = s_.velocity_per_metre_hz * distance_m_;
            }
        }
        if (target_mps > s_.max_forward_mps) { target_mps = s_.max_forward_mps; }
        if (yaw_magnitude > s_.max_yaw_rate_dps) { yaw_magnitude = s_.max_yaw_rate_dps; }

        float v = velocity_mps_ + s_.max_speedup_mps;
        // Snap when within rounding of the target, so 23 steps of 0.05 reach 1.15 exactly.
        if (v >= target_mps - 1.0e-5F) { v = target_mps; }
        velocity_mps_ = v;
        yaw_rate_dps_ = yaw_magnitude > 0.0F ? sign * yaw_magnitude : 0.0F;  // never -0
        return output();
    }

    /// Convenience: a pipeline's Detection straight in.
    Setpoint operator()(const Detection& d, float dt_s) noexcept {
        return (*this)(RangeMeasurement::from(d), dt_s);
    }

    /// What the latest step did (failsafe before the first step).
    [[nodiscard]] constexpr OaMode mode() const noexcept { return mode_; }
    /// The exploration sign drawn at the latest tick: +1 or -1.
    [[nodiscard]] constexpr int yaw_sign() const noexcept { return explore_.sign(); }
    /// Seconds of valid time steps since construction or reset().
    [[nodiscard]] constexpr float elapsed_s() const noexcept { return elapsed_s_; }
    /// Seconds since the latest fresh measurement (0 while data is fresh).
    [[nodiscard]] constexpr float data_age_s() const noexcept { return data_age_s_; }
    /// Latest trusted distance (free range when nothing was detected).
    [[nodiscard]] constexpr float distance_m() const noexcept { return distance_m_; }
    /// The setpoint of the latest step, without stepping.
    [[nodiscard]] constexpr Setpoint last() const noexcept { return output(); }

    /// One sensing loop steps this controller: stepped by two, it would advance twice per
    /// period (twice the speed-up, twice the clock). A loop claims it when it starts (false:
    /// another loop holds it) and releases it when it stops. Kept across reset().
    [[nodiscard]] constexpr bool claim(const void* loop) noexcept {
        if (owner_ != nullptr && owner_ != loop) { return false; }
        owner_ = loop;
        return true;
    }
    /// Lets another loop claim it; a no-op unless `loop` holds the claim.
    constexpr void release(const void* loop) noexcept {
        if (owner_ == loop) { owner_ = nullptr; }
    }
    /// A loop holds the claim.
    [[nodiscard]] constexpr bool claimed() const noexcept { return owner_ != nullptr; }

private:
    constexpr void apply(const OaControllerSettings& s) noexcept {
        s_ = s;
        inverse_band_ = 1.0F / (s.turn_distance_m - s.stop_distance_m);
        explore_.set_period(s.exploration_period_s);
    }
    [[nodiscard]] constexpr Setpoint output() const noexcept {
        return Setpoint{velocity_mps_, 0.0F, yaw_rate_dps_, true};
    }

    OaControllerSettings s_{};
    float inverse_band_ = 2.5F;
    ExplorationSign explore_;
    float velocity_mps_ = 0.0F;
    float yaw_rate_dps_ = 0.0F;
    float elapsed_s_ = 0.0F;
    float data_age_s_ = 0.0F;
    float distance_m_ = 0.0F;
    bool has_distance_ = false;
    OaMode mode_ = OaMode::failsafe;
    std::int8_t preferred_sign_ = 0;  // fits the padding
    const void* owner_ = nullptr;
};

}  // namespace batdeck::control

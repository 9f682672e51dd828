// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Random exploration (paper: "OA Algorithm Implementation"): every 10 s the direction of
/// turning is drawn at random, except while an obstacle is closer than the stop distance:
/// then that draw is skipped and the direction kept, so the drone does not oscillate in
/// front of an obstacle.

#include "batdeck/control/random.hpp"

namespace batdeck::control {

/// The turn direction of the random exploration (paper: "OA Algorithm Implementation"): +1 or -1,
/// redrawn at every tick of `period_s` unless an obstacle blocks the drone at that tick.
class ExplorationSign {
public:
    /// A sign drawn from `seed`, ticking every `period_s` seconds (the paper: 10 s).
    constexpr explicit ExplorationSign(std::uint64_t seed = 1, float period_s = 10.0F) noexcept
        : rng_(seed), period_s_(period_s) {
        sign_ = rng_.sign();
    }

    /// Advances the clock by dt_s (finite, >= 0); at a tick draws a new sign unless `blocked`.
    /// Returns true when a tick happened during this step. At most one draw per step, and a
    /// huge dt cannot make it loop.
    constexpr bool advance(float dt_s, bool blocked) noexcept {
        since_tick_s_ += dt_s;
        if (!(since_tick_s_ >= period_s_)) { return false; }
        since_tick_s_ -= period_s_;
        if (since_tick_s_ >= period_s_) { since_tick_s_ = 0.0F; }  // several periods in one step
        if (!blocked) { sign_ = rng_.sign(); }
        return true;
    }

    /// The current direction: +1 (counter-clockwise) or -1.
    [[nodiscard]] constexpr int sign() const noexcept { return sign_; }
    /// Seconds between ticks.
    [[nodiscard]] constexpr float period_s() const noexcept { return period_s_; }
    /// Changes the tick period (seconds); the time since the last tick is kept.
    constexpr void set_period(float period_s) noexcept { period_s_ = period_s; }

private:
    Pcg32 rng_;
    float period_s_;
    float since_tick_s_ = 0.0F;
    int sign_ = 1;
};

}  // namespace batdeck::control

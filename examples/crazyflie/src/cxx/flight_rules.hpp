// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// The app's flight rules for take-off and landing, shared by the one-sensor app (OaApp) and
/// the several-sensor app (SpatialApp): given whether this period's data is fresh and the
/// controller's setpoint, the command for the commander.
///
///   idle        nothing is sent; `enable` = 1 starts a take-off if this period's
///               measurement is fresh, else locks out (no take-off without the sensor)
///   takeoff     hover setpoints, height ramped from 0 to `height` at `climb_mps`
///   flying      the controller's setpoint at `height` (changes ramped at `climb_mps`)
///   landing     hover setpoints, height ramped down at `descent_mps` to `landed_height_m`
///   motors_off  "motors off" setpoints for `motors_off_periods`, then the commander priority
///               is relaxed and the app goes idle
///   locked_out  after `enable` = 1 without a working sensor, or after a landing forced by
///               the sensor (no fresh data for `sensor_loss_s`): waits for `enable` = 0
///               before another take-off is possible
/// `enable` = 0 in take-off or flight lands. `flight_started` tells the app to reset its
/// controller, so its acceleration limit applies from standstill.

#include <cstdint>

#include "batdeck/control/setpoint.hpp"
#include "batdeck/core/units.hpp"
#include "batdeck_cf_shared.h"
#include "velocity_command.hpp"

namespace batdeck_cf {

enum class FlightState : std::uint8_t { idle, takeoff, flying, landing, motors_off, locked_out };

/// The PARAM values, copied once per period.
struct AppParams {
    bool enable = false;
    float threshold_lsb = batdeck::paper_threshold;
    float height_m = 0.30F;
};

/// Fixed settings of the flight rules.
struct AppSettings {
    float climb_mps = 0.30F;        ///< take-off and height changes
    float descent_mps = 0.20F;      ///< landing
    float landed_height_m = 0.05F;  ///< landing ends here: motors off
    float min_height_m = 0.20F;     ///< the height parameter is clamped to this range
    float max_height_m = 1.00F;
    float sensor_loss_s = 1.0F;       ///< no fresh measurement this long in the air: land
    float restart_interval_s = 1.0F;  ///< retry a sensor that failed to start
    std::uint16_t motors_off_periods = 10;
    CommandLimits limits{};
};

/// What the rules ask of the firmware this period.
struct RulesOutput {
    VelocityCommand command{};
    bool send = false;            ///< commanderSetSetpoint(command, priority 3)
    bool relax_priority = false;  ///< commanderRelaxPriority() after the motors are off
    bool flight_started = false;  ///< take-off done: reset the controller
    FlightState state = FlightState::idle;
};

/// A period's time step for the rules: (0, 0.1] s; NaN and negative give 0.
[[nodiscard]] constexpr float clamp_dt(float dt) noexcept {
    return dt > 0.0F && dt < 0.1F ? dt : (dt >= 0.1F ? 0.1F : 0.0F);
}

/// Copies the rules' verdict into an app's output (its command, send, relax_priority, state).
template <class Output>
constexpr void take(Output& out, const RulesOutput& r) noexcept {
    out.command = r.command;
    out.send = r.send;
    out.relax_priority = r.relax_priority;
    out.state = r.state;
}

/// The commanded motion of an app's latest output for the LOG group (zero when nothing was
/// sent).
template <class Output>
void log_command(batdeck_cf_log_t& log, const Output& last, FlightState state) noexcept {
    log.state = static_cast<std::uint8_t>(state);
    log.v_mps = last.send ? last.command.vx_mps : 0.0F;
    log.yaw_dps = last.send ? last.command.yaw_rate_dps : 0.0F;
    log.z_m = last.send ? last.command.z_m : 0.0F;
}

class FlightRules {
public:
    explicit constexpr FlightRules(const AppSettings& settings = {}) noexcept
        : settings_(settings) {}

    /// One period: `fresh` data this period, the controller's setpoint, `dt` (clamp_dt'ed).
    RulesOutput operator()(bool fresh, const batdeck::control::Setpoint& sp, float dt,
                           const AppParams& p) noexcept {
        RulesOutput out;
        since_fresh_s_ = fresh ? 0.0F : since_fresh_s_ + dt;
        const bool sensor_lost = since_fresh_s_ > settings_.sensor_loss_s;
        const float target_z = clamp_height(p.height_m);

        switch (state_) {
            case FlightState::idle:
                if (p.enable && fresh) {
                    state_ = FlightState::takeoff;
                    z_m_ = 0.0F;
                    takeoff(out, target_z, dt);
                } else if (p.enable) {
                    state_ = FlightState::locked_out;  // no sensor: never take off blind
                }
                break;
            case FlightState::takeoff:
            case FlightState::flying:
                if (!p.enable || sensor_lost) {
                    locked_ = sensor_lost;
                    state_ = FlightState::landing;
                    landing(out, dt);
                } else if (state_ == FlightState::takeoff) {
                    takeoff(out, target_z, dt);
                } else {
                    z_m_ = ramp(z_m_, target_z, settings_.climb_mps * dt);
                    out.command = to_velocity_command(sp, z_m_, settings_.limits);
                    out.send = true;
                }
                break;
            case FlightState::landing:
                if (p.enable && fresh && !locked_) {
                    state_ = FlightState::takeoff;
                    takeoff(out, target_z, dt);
                } else {
                    landing(out, dt);
                }
                break;
            case FlightState::motors_off:
                out.command = motors_off();
                out.send = true;
                if (++motors_off_count_ >= settings_.motors_off_periods) {
                    out.relax_priority = true;
                    state_ = locked_ ? FlightState::locked_out : FlightState::idle;
                }
                break;
            case FlightState::locked_out:
                if (!p.enable) {
                    locked_ = false;
                    state_ = FlightState::idle;
                }
                break;
        }
        out.state = state_;
        return out;
    }

    [[nodiscard]] constexpr FlightState state() const noexcept { return state_; }
    [[nodiscard]] constexpr const AppSettings& settings() const noexcept { return settings_; }

private:
    [[nodiscard]] constexpr float clamp_height(float h) const noexcept {
        if (!(h >= settings_.min_height_m)) { return settings_.min_height_m; }  // NaN -> min
        return h > settings_.max_height_m ? settings_.max_height_m : h;
    }
    [[nodiscard]] static constexpr float ramp(float from, float to, float step) noexcept {
        if (from < to) { return from + step < to ? from + step : to; }
        return from - step > to ? from - step : to;
    }
    void takeoff(RulesOutput& out, float target_z, float dt) noexcept {
        z_m_ = ramp(z_m_, target_z, settings_.climb_mps * dt);
        out.command = hover_at(z_m_, settings_.limits);
        out.send = true;
        if (z_m_ >= target_z) {
            state_ = FlightState::flying;
            out.flight_started = true;
        }
    }
    void landing(RulesOutput& out, float dt) noexcept {
        z_m_ = ramp(z_m_, 0.0F, settings_.descent_mps * dt);
        out.command = hover_at(z_m_, settings_.limits);
        out.send = true;
        if (z_m_ <= settings_.landed_height_m) {
            state_ = FlightState::motors_off;
            motors_off_count_ = 0;
        }
    }

    AppSettings settings_;
    float z_m_ = 0.0F;
    float since_fresh_s_ = 0.0F;
    std::uint16_t motors_off_count_ = 0;
    FlightState state_ = FlightState::idle;
    bool locked_ = false;
};

}  // namespace batdeck_cf

// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// The BatDeck app without the firmware: the sensing loop (port -> reference pipeline ->
/// OA controller), a small flight state machine for take-off and landing, parameters in,
/// commands and telemetry out. `app_main.cpp` feeds it the PARAM values once per period,
/// sends the command it returns with commanderSetSetpoint and publishes the telemetry.
///
/// Flight rules (kept simple on purpose):
///   idle        nothing is sent; `enable` = 1 starts a take-off if this period's
///               measurement is fresh, else locks out (no take-off without the sensor)
///   takeoff     hover setpoints, height ramped from 0 to `height` at `climb_mps`
///   flying      the OA controller's setpoint at `height` (changes ramped at `climb_mps`)
///   landing     hover setpoints, height ramped down at `descent_mps` to `landed_height_m`
///   motors_off  "motors off" setpoints for `motors_off_periods`, then the commander priority
///               is relaxed and the app goes idle
///   locked_out  after `enable` = 1 without a working sensor, or after a landing forced by
///               the sensor (no fresh data for `sensor_loss_s`): waits for `enable` = 0
///               before another take-off is possible
/// `enable` = 0 in take-off or flight lands. The controller is reset when a flight starts,
/// so its acceleration limit applies from standstill.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "batdeck/control/oa_controller.hpp"
#include "batdeck/control/setpoint.hpp"
#include "batdeck/core/detection.hpp"
#include "batdeck/core/iq_sample.hpp"
#include "batdeck/core/units.hpp"
#include "batdeck/dsp/pipeline.hpp"
#include "batdeck/hal/measurement.hpp"
#include "batdeck/hal/port.hpp"
#include "batdeck/hal/sensing_loop.hpp"
#include "batdeck_cf_shared.h"
#include "velocity_command.hpp"

namespace batdeck_cf {

enum class FlightState : std::uint8_t { idle, takeoff, flying, landing, motors_off, locked_out };

/// The paper's measurement (N = 4, 340 samples, 512-cycle burst, 33 Hz).
[[nodiscard]] constexpr batdeck::hal::MeasurementConfig paper_measurement() noexcept {
    return batdeck::hal::MeasurementConfig{};
}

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

/// What one period asks of the firmware.
struct AppOutput {
    VelocityCommand command{};
    bool send = false;            ///< commanderSetSetpoint(command, priority 3)
    bool relax_priority = false;  ///< commanderRelaxPriority() after the motors are off
    FlightState state = FlightState::idle;
    batdeck::hal::LoopStep step{};
};

template <class Port>
class OaApp {
public:
    using Pipeline = batdeck::reference_pipeline;
    using Controller = batdeck::control::OaController;
    using Loop = batdeck::hal::SensingLoop<Port, Pipeline, Controller>;
    static constexpr std::size_t samples = Pipeline::samples;

    /// `frame` is the DMA target of the SPI read: it must not be in CCM RAM.
    OaApp(Port& port, std::span<batdeck::IqSample, samples> frame, std::uint64_t seed,
          const AppSettings& settings = {}) noexcept
        : controller_(seed), loop_(port, pipeline_, controller_, frame), settings_(settings),
          seed_(seed) {}

    OaApp(const OaApp&) = delete;
    OaApp& operator=(const OaApp&) = delete;

    /// Configures the sensor and the pipeline; on failure `tick` retries every
    /// `restart_interval_s` while on the ground.
    [[nodiscard]] batdeck::hal::StartResult
    start(const batdeck::hal::MeasurementConfig& config,
          float threshold_lsb = batdeck::paper_threshold) noexcept {
        config_ = config;
        batdeck::PipelineSettings s = pipeline_.settings();
        s.threshold = threshold_lsb;
        if (s.validate(Pipeline::full_scale) != batdeck::ConfigStatus::ok) {
            s.threshold = batdeck::paper_threshold;
        }
        requested_threshold_ = threshold_lsb;
        start_status_ = loop_.start(config_, s);
        since_start_s_ = 0.0F;
        return start_status_;
    }

    /// One period: measure, decide, command.
    AppOutput tick(const AppParams& p) noexcept {
        AppOutput out;
        if (!loop_.configured() && state_ == FlightState::idle &&
            since_start_s_ >= settings_.restart_interval_s) {
            (void)start(config_, p.threshold_lsb);
        }
        apply_threshold(p.threshold_lsb);

        out.step = loop_.step();
        const float dt = clamp_dt(out.step.dt_s);
        since_start_s_ += dt;
        const bool fresh = out.step.fresh();
        since_fresh_s_ = fresh ? 0.0F : since_fresh_s_ + dt;
        const bool sensor_lost = since_fresh_s_ > settings_.sensor_loss_s;
        const float target_z = clamp_height(p.height_m);

        switch (state_) {
            case FlightState::idle:
                if (p.enable && fresh) {
                    state_ = FlightState::takeoff;
                    z_m_ = 0.0F;
                    out = command_takeoff(out, target_z, dt);
                } else if (p.enable) {
                    state_ = FlightState::locked_out;  // no sensor: never take off blind
                }
                break;
            case FlightState::takeoff:
                if (!p.enable || sensor_lost) {
                    locked_ = sensor_lost;
                    state_ = FlightState::landing;
                    out = command_landing(out, dt);
                } else {
                    out = command_takeoff(out, target_z, dt);
                }
                break;
            case FlightState::flying:
                if (!p.enable || sensor_lost) {
                    locked_ = sensor_lost;
                    state_ = FlightState::landing;
                    out = command_landing(out, dt);
                } else {
                    z_m_ = ramp(z_m_, target_z, settings_.climb_mps * dt);
                    out.command = to_velocity_command(out.step.setpoint, z_m_, settings_.limits);
                    out.send = true;
                }
                break;
            case FlightState::landing:
                if (p.enable && fresh && !locked_) {
                    state_ = FlightState::takeoff;
                    out = command_takeoff(out, target_z, dt);
                } else {
                    out = command_landing(out, dt);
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
        last_ = out;
        return out;
    }

    /// The latest period for the LOG group (stack and overrun fields are the caller's).
    void publish(batdeck_cf_log_t& log) const noexcept {
        const batdeck::Detection& d = last_.step.detection;
        log.distance_m = d.has_target() ? d.distance_m : 0.0F;
        log.amplitude = d.has_target() ? d.amplitude : 0.0F;
        log.index = d.has_target() ? d.index : 0;
        log.target = d.has_target() ? 1 : 0;
        log.frame = static_cast<std::uint8_t>(d.status);
        log.port = static_cast<std::uint8_t>(last_.step.port);
        log.mode = static_cast<std::uint8_t>(last_.step.mode);
        log.state = static_cast<std::uint8_t>(state_);
        log.v_mps = last_.send ? last_.command.vx_mps : 0.0F;
        log.yaw_dps = last_.send ? last_.command.yaw_rate_dps : 0.0F;
        log.z_m = last_.send ? last_.command.z_m : 0.0F;
    }

    [[nodiscard]] FlightState state() const noexcept { return state_; }
    [[nodiscard]] batdeck::hal::StartResult start_status() const noexcept { return start_status_; }
    [[nodiscard]] float threshold_lsb() const noexcept { return pipeline_.settings().threshold; }
    [[nodiscard]] const Controller& controller() const noexcept { return controller_; }

private:
    [[nodiscard]] static constexpr float clamp_dt(float dt) noexcept {
        return dt > 0.0F && dt < 0.1F ? dt : (dt >= 0.1F ? 0.1F : 0.0F);  // NaN -> 0
    }
    [[nodiscard]] constexpr float clamp_height(float h) const noexcept {
        if (!(h >= settings_.min_height_m)) { return settings_.min_height_m; }  // NaN -> min
        return h > settings_.max_height_m ? settings_.max_height_m : h;
    }
    [[nodiscard]] static constexpr float ramp(float from, float to, float step) noexcept {
        if (from < to) { return from + step < to ? from + step : to; }
        return from - step > to ? from - step : to;
    }

    AppOutput command_takeoff(AppOutput out, float target_z, float dt) noexcept {
        z_m_ = ramp(z_m_, target_z, settings_.climb_mps * dt);
        out.command = hover_at(z_m_, settings_.limits);
        out.send = true;
        if (z_m_ >= target_z) {
            state_ = FlightState::flying;
            reset_controller();
        }
        return out;
    }

    AppOutput command_landing(AppOutput out, float dt) noexcept {
        z_m_ = ramp(z_m_, 0.0F, settings_.descent_mps * dt);
        out.command = hover_at(z_m_, settings_.limits);
        out.send = true;
        if (z_m_ <= settings_.landed_height_m) {
            state_ = FlightState::motors_off;
            motors_off_count_ = 0;
        }
        return out;
    }

    void reset_controller() noexcept {
        // A new exploration seed per flight; reset() keeps the settings and the loop's claim.
        ++flights_;
        controller_.reset(seed_ + flights_);
    }

    void apply_threshold(float t) noexcept {
        if (t == requested_threshold_) { return; }  // NaN never equals: rejected below
        requested_threshold_ = t;
        batdeck::PipelineSettings s = pipeline_.settings();
        s.threshold = t;
        (void)pipeline_.configure(s);  // keeps the previous threshold when t is invalid
    }

    Pipeline pipeline_{};
    Controller controller_;
    Loop loop_;
    AppSettings settings_;
    batdeck::hal::MeasurementConfig config_{};
    AppOutput last_{};
    std::uint64_t seed_;
    std::uint64_t flights_ = 0;
    float z_m_ = 0.0F;
    float since_fresh_s_ = 0.0F;
    float since_start_s_ = 0.0F;
    float requested_threshold_ = batdeck::paper_threshold;
    batdeck::hal::StartResult start_status_{batdeck::hal::StartStatus::port_refused,
                                            batdeck::hal::MeasurementConfigStatus::ok,
                                            batdeck::hal::PortStatus::not_configured};
    std::uint16_t motors_off_count_ = 0;
    FlightState state_ = FlightState::idle;
    bool locked_ = false;
};

}  // namespace batdeck_cf

// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// The BatDeck app without the firmware: the sensing loop (port -> reference pipeline ->
/// OA controller), a small flight state machine for take-off and landing, parameters in,
/// commands and telemetry out. `app_main.cpp` feeds it the PARAM values once per period,
/// sends the command it returns with commanderSetSetpoint and publishes the telemetry.
///
/// The flight rules (take-off, flight, landing, lock-out) are flight_rules.hpp's.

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
#include "flight_rules.hpp"
#include "velocity_command.hpp"

namespace batdeck_cf {

/// The paper's measurement (N = 4, 340 samples, 512-cycle burst, 33 Hz).
[[nodiscard]] constexpr batdeck::hal::MeasurementConfig paper_measurement() noexcept {
    return batdeck::hal::MeasurementConfig{};
}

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
        : controller_(seed), loop_(port, pipeline_, controller_, frame), rules_(settings),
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
        if (!loop_.configured() && rules_.state() == FlightState::idle &&
            since_start_s_ >= rules_.settings().restart_interval_s) {
            (void)start(config_, p.threshold_lsb);
        }
        apply_threshold(p.threshold_lsb);

        out.step = loop_.step();
        const float dt = clamp_dt(out.step.dt_s);
        since_start_s_ += dt;
        const RulesOutput r = rules_(out.step.fresh(), out.step.setpoint, dt, p);
        if (r.flight_started) { reset_controller(); }
        take(out, r);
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
        log_command(log, last_, rules_.state());
    }

    [[nodiscard]] FlightState state() const noexcept { return rules_.state(); }
    [[nodiscard]] batdeck::hal::StartResult start_status() const noexcept { return start_status_; }
    [[nodiscard]] float threshold_lsb() const noexcept { return pipeline_.settings().threshold; }
    [[nodiscard]] const Controller& controller() const noexcept { return controller_; }

private:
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
    FlightRules rules_;
    batdeck::hal::MeasurementConfig config_{};
    AppOutput last_{};
    std::uint64_t seed_;
    std::uint64_t flights_ = 0;
    float since_start_s_ = 0.0F;
    float requested_threshold_ = batdeck::paper_threshold;
    batdeck::hal::StartResult start_status_{batdeck::hal::StartStatus::port_refused,
                                            batdeck::hal::MeasurementConfigStatus::ok,
                                            batdeck::hal::PortStatus::not_configured};
};

}  // namespace batdeck_cf

// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// One sensing loop for firmware and host: port -> pipeline -> controller -> setpoint.
///
/// The Crazyflie task calls `step()` once per period (33 Hz); the replay tool and the
/// simulator call the same function with their own ports. Every failure on the way
/// (timeout, bus error, short read, a repeated timestamp, a frame the pipeline rejects)
/// reaches the controller as "no fresh data", so it stops forward motion at once and
/// hovers after its data timeout.

#include <cstddef>
#include <cstdint>
#include <span>

#include "batdeck/control/oa_controller.hpp"
#include "batdeck/control/setpoint.hpp"
#include "batdeck/core/detection.hpp"
#include "batdeck/dsp/pipeline.hpp"
#include "batdeck/hal/measurement.hpp"
#include "batdeck/hal/port.hpp"

namespace batdeck::hal {

/// Everything one step saw and decided, for logs and tests.
struct LoopStep {
    PortStatus port = PortStatus::ok;  ///< the first port call that failed, or ok
    bool stale = false;                ///< the frame repeated the previous timestamp
    Detection detection{};             ///< the pipeline's verdict (rejected when no frame)
    control::Setpoint setpoint{};
    control::OaMode mode = control::OaMode::failsafe;
    std::uint64_t timestamp_us = 0;  ///< the frame's timestamp (0 without a frame)
    float dt_s = 0.0F;               ///< time since the previous step, as given to the controller

    /// The controller got a trusted measurement this step.
    [[nodiscard]] constexpr bool fresh() const noexcept {
        return port == PortStatus::ok && !stale && detection.valid();
    }
};

template <class Port, class Pipeline, class Controller = control::OaController,
          class Sample = IqSample>
    requires SensorPort<Port, Sample>
class SensingLoop {
public:
    using sample_type = Sample;

    /// The loop keeps references: the caller owns the port, the pipeline, the controller and
    /// the frame buffer (on the Crazyflie the buffer must not be in CCM RAM: SPI uses DMA).
    /// The buffer holds exactly one frame: `pipeline.sample_count()` samples.
    SensingLoop(Port& port, Pipeline& pipeline, Controller& controller,
                std::span<Sample> buffer) noexcept
        : port_(port), pipeline_(pipeline), controller_(controller), buffer_(buffer) {}

    /// Configures the sensor and the pipeline. The pipeline's geometry takes the sensor's
    /// calibrated f_op and the configured ODR divider; `settings` gives the rest.
    PortStatus start(const MeasurementConfig& config,
                     PipelineSettings settings = PipelineSettings{}) noexcept {
        configured_ = false;
        if (validate(config) != MeasurementConfigStatus::ok || config.samples != buffer_.size() ||
            config.samples != pipeline_.sample_count()) {
            return PortStatus::bad_config;
        }
        if (const PortStatus s = port_.configure(config); s != PortStatus::ok) { return s; }
        settings.geometry.f_op_hz = static_cast<float>(port_.operating_frequency_hz());
        settings.geometry.odr = config.odr;
        if (pipeline_.configure(settings) != ConfigStatus::ok) { return PortStatus::bad_settings; }
        config_ = config;
        configured_ = true;
        have_step_ = false;
        have_frame_ = false;
        return PortStatus::ok;
    }

    /// One measurement: trigger, wait, read, process, control.
    LoopStep step() noexcept {
        LoopStep out = sense();
        const control::RangeMeasurement m = out.fresh()
                                                ? control::RangeMeasurement::from(out.detection)
                                                : control::RangeMeasurement::missing();
        out.setpoint = controller_(m, out.dt_s);
        out.mode = controller_.mode();
        return out;
    }

    /// One measurement without the controller (e.g. on the ground before take-off): the
    /// setpoint stays zero and the controller's clock does not run.
    LoopStep sense() noexcept {
        LoopStep out;
        const std::uint64_t now = port_.now_us();
        // The difference fits 32 bits for any sane period (71 min); converting it avoids a
        // 64-bit-to-float helper on the M4.
        const std::uint64_t elapsed = now >= last_step_us_ ? now - last_step_us_ : 0U;
        const auto elapsed32 =
            static_cast<std::uint32_t>(elapsed < 0xFFFFFFFFU ? elapsed : 0xFFFFFFFFU);
        out.dt_s = !have_step_ ? static_cast<float>(config_.period_ms) * 1.0e-3F
                               : static_cast<float>(elapsed32) * 1.0e-6F;
        have_step_ = true;
        last_step_us_ = now;
        out.detection = Detection::rejected(FrameStatus::missing);

        out.port = configured_ ? port_.trigger() : PortStatus::not_configured;
        if (out.port == PortStatus::ok) { out.port = port_.wait_ready(config_.ready_timeout_ms); }
        if (out.port == PortStatus::ok) {
            const ReadResult r = port_.read(buffer_);
            out.port = r.status;
            if (out.port == PortStatus::ok && r.samples != buffer_.size()) {
                out.port = PortStatus::wrong_length;
            }
            if (out.port == PortStatus::ok) {
                out.timestamp_us = r.timestamp_us;
                out.stale = have_frame_ && r.timestamp_us == last_frame_us_;
                have_frame_ = true;
                last_frame_us_ = r.timestamp_us;
                if (!out.stale) {
                    out.detection =
                        pipeline_.process(std::span<const Sample>(buffer_.data(), buffer_.size()));
                }
            }
        }
        out.mode = controller_.mode();
        return out;
    }

    /// `step()`, then hands the setpoint to `sink` (e.g. a commanderSetSetpoint wrapper).
    template <class Sink>
    LoopStep step(Sink&& sink) noexcept {
        const LoopStep s = step();
        sink(s.setpoint);
        return s;
    }

    [[nodiscard]] const MeasurementConfig& config() const noexcept { return config_; }
    [[nodiscard]] bool configured() const noexcept { return configured_; }

private:
    Port& port_;
    Pipeline& pipeline_;
    Controller& controller_;
    std::span<Sample> buffer_;
    MeasurementConfig config_{};
    std::uint64_t last_step_us_ = 0;
    std::uint64_t last_frame_us_ = 0;
    bool have_step_ = false;
    bool have_frame_ = false;
    bool configured_ = false;
};

}  // namespace batdeck::hal

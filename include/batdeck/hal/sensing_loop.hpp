// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// One sensing loop for firmware and host: port -> pipeline -> controller -> setpoint.
///
/// The Crazyflie task calls `step()` once per period; the replay tool and the simulator call
/// the same function with their own ports. Every failure on the way (timeout, bus error,
/// short read, a repeated timestamp, a frame the pipeline rejects) reaches the controller as
/// "no fresh data", so it never moves forward on a measurement it cannot trust.
///
/// Several sensors, one controller: `MultiSensorLoop` senses with every `SensorChannel` and
/// steps the controller once per period with their fused measurement. A controller that
/// offers `claim()` (OaController does) is stepped by one loop only: two loops stepping it
/// would advance it twice per period, so the second `start()` is refused.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>

#include "batdeck/control/oa_controller.hpp"
#include "batdeck/control/setpoint.hpp"
#include "batdeck/core/detection.hpp"
#include "batdeck/core/iq_sample.hpp"
#include "batdeck/core/status.hpp"
#include "batdeck/dsp/echo_detector.hpp"
#include "batdeck/dsp/pipeline.hpp"
#include "batdeck/dsp/pipeline_settings.hpp"
#include "batdeck/hal/measurement.hpp"
#include "batdeck/hal/port.hpp"
#include "batdeck/profile/assert.hpp"

namespace batdeck::hal {

/// Everything one step saw and decided, for logs and tests.
struct LoopStep {
    PortStatus port = PortStatus::ok;  ///< the first port call that failed, or ok
    bool stale =
        false;  ///< the frame's timestamp is not after the previous one's (repeated or older)
    Detection detection{};         ///< the pipeline's verdict (rejected when no frame)
    control::Setpoint setpoint{};  ///< the controller's command (zero when it was not stepped)
    control::OaMode mode = control::OaMode::failsafe;  ///< the controller's mode after the step
    std::uint64_t timestamp_us = 0;  ///< the frame's timestamp (0 without a frame)
    float dt_s = 0.0F;               ///< time since the previous step, as given to the controller

    /// The controller got a trusted measurement this step.
    [[nodiscard]] constexpr bool fresh() const noexcept {
        return port == PortStatus::ok && !stale && detection.valid();
    }
};

/// Why `start()` refused; each cause has its own value.
enum class StartStatus : std::uint8_t {
    ok,
    bad_measurement,    ///< the MeasurementConfig is invalid (see `measurement`)
    buffer_mismatch,    ///< the frame buffer does not hold `config.samples` samples
    pipeline_mismatch,  ///< the pipeline's sample count differs from `config.samples`
    port_refused,       ///< the port's configure() failed (see `port`)
    settings_refused,   ///< the pipeline refused its settings (see `settings`)
    controller_in_use,  ///< another loop steps this controller
    format_mismatch,    ///< `config.format` is not the loop's sample type (I/Q or amplitudes)
};

/// What `start()` did, with the cause from the layer that refused.
struct [[nodiscard]] StartResult {
    StartStatus status = StartStatus::ok;  ///< which layer refused, or ok
    /// validate(config)'s verdict (the cause when `status == bad_measurement`)
    MeasurementConfigStatus measurement = MeasurementConfigStatus::ok;
    PortStatus port = PortStatus::ok;  ///< the port's configure() (cause of `port_refused`)
    /// the pipeline's configure() (cause of `settings_refused`)
    ConfigStatus settings = ConfigStatus::ok;

    /// The loop is started: every layer accepted.
    [[nodiscard]] constexpr bool ok() const noexcept { return status == StartStatus::ok; }
    /// `r == StartStatus::x` compares the status alone.
    friend constexpr bool operator==(const StartResult& r, StartStatus s) noexcept {
        return r.status == s;
    }
    /// For callers written against a port status: `== PortStatus::ok` is ok(); another port
    /// status matches a port that refused with it.
    friend constexpr bool operator==(const StartResult& r, PortStatus p) noexcept {
        return p == PortStatus::ok ? r.ok() : r.status == StartStatus::port_refused && r.port == p;
    }
};

/// The cause in words, from the layer that refused ("ok" when started); a static string.
[[nodiscard]] constexpr const char* to_string(StartResult r) noexcept {
    switch (r.status) {
        case StartStatus::ok: return "ok";
        case StartStatus::bad_measurement: return to_string(r.measurement);
        case StartStatus::buffer_mismatch: return "frame buffer size differs from the sample count";
        case StartStatus::pipeline_mismatch:
            return "pipeline sample count differs from the measurement's";
        case StartStatus::port_refused: return to_string(r.port);
        case StartStatus::settings_refused: return to_string(r.settings);
        case StartStatus::controller_in_use: return "controller already stepped by another loop";
        case StartStatus::format_mismatch:
            return "measurement's sample format differs from the loop's sample type";
    }
    return "unknown";
}

/// One sensor: a port, its pipeline and its frame buffer. It senses (trigger, wait, read,
/// process) but steps no controller; SensingLoop and MultiSensorLoop do.
template <class Port, class Pipeline, class Sample = IqSample>
    requires SensorPort<Port, Sample> && EchoDetector<Pipeline>
class SensorChannel {
public:
    using sample_type = Sample;      ///< IqSample or std::uint16_t (amplitudes)
    using port_type = Port;          ///< the SensorPort type
    using pipeline_type = Pipeline;  ///< the EchoDetector type
    /// The `MeasurementConfig::format` start() accepts: I/Q for IqSample, amplitudes for
    /// std::uint16_t (SonicLib's CH_OUTPUT_AMP).
    [[nodiscard]] static constexpr bool accepts(SampleFormat f) noexcept {
        if constexpr (std::is_same_v<Sample, IqSample>) { return f == SampleFormat::iq; }
        if constexpr (std::is_same_v<Sample, std::uint16_t>) {
            return f == SampleFormat::amplitude;
        }
        return true;  // another sample type: the port decides
    }

    /// Keeps references: the caller owns the port, the pipeline and the frame buffer (on the
    /// Crazyflie the buffer must not be in CCM RAM: SPI uses DMA). The buffer holds exactly
    /// one frame: `pipeline.sample_count()` samples.
    constexpr SensorChannel(Port& port, Pipeline& pipeline, std::span<Sample> buffer) noexcept
        : port_(&port), pipeline_(&pipeline), buffer_(buffer) {}

    /// Configures the sensor and the pipeline. The pipeline keeps its settings (threshold,
    /// refine, speed of sound) and takes the sensor's calibrated f_op and the configured ODR.
    [[nodiscard]] StartResult start(const MeasurementConfig& config) noexcept {
        return start(config, pipeline_->settings());
    }
    /// The checks of `start(config)` made before the port is touched: the measurement, its
    /// sample format, the buffer's and the pipeline's sample counts. A start() they refuse
    /// changes nothing: a running channel keeps running with its previous measurement.
    [[nodiscard]] constexpr StartResult check(const MeasurementConfig& config) const noexcept {
        StartResult r;
        r.measurement = validate(config);
        if (r.measurement != MeasurementConfigStatus::ok) {
            r.status = StartStatus::bad_measurement;
        } else if (!accepts(config.format)) {
            // An I/Q sensor read into amplitudes (or the reverse) would be nonsense, not an error.
            r.status = StartStatus::format_mismatch;
        } else if (config.samples != buffer_.size()) {
            r.status = StartStatus::buffer_mismatch;
        } else if (config.samples != pipeline_->sample_count()) {
            r.status = StartStatus::pipeline_mismatch;
        }
        return r;
    }

    /// The same with new pipeline settings; their f_op and ODR are replaced as above. Refused
    /// by `check()`: nothing changes. Refused by the port or the pipeline: the channel is stopped
    /// (the sensor may be half set up).
    [[nodiscard]] StartResult start(const MeasurementConfig& config,
                                    PipelineSettings settings) noexcept {
        StartResult r = check(config);
        if (!r.ok()) { return r; }
        configured_ = false;
        if (r.port = port_->configure(config); r.port != PortStatus::ok) {
            r.status = StartStatus::port_refused;
        } else {
            settings.geometry.f_op_hz = static_cast<float>(port_->operating_frequency_hz());
            settings.geometry.odr = config.odr;
            r.settings = pipeline_->configure(settings);
            if (r.settings != ConfigStatus::ok) { r.status = StartStatus::settings_refused; }
        }
        if (r.ok()) {
            config_ = config;
            configured_ = true;
            have_step_ = false;
            have_frame_ = false;
        }
        return r;
    }

    /// One measurement without a controller: trigger, wait, read, process. The setpoint stays
    /// zero; `mode` is left for the caller.
    LoopStep sense() noexcept {
        LoopStep out;
        const std::uint64_t now = port_->now_us();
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

        out.port = configured_ ? port_->trigger() : PortStatus::not_configured;
        if (out.port == PortStatus::ok) { out.port = port_->wait_ready(config_.ready_timeout_ms); }
        if (out.port == PortStatus::ok) {
            const ReadResult r = port_->read(buffer_);
            out.port = r.status;
            if (out.port == PortStatus::ok && r.samples != buffer_.size()) {
                out.port = PortStatus::wrong_length;
            }
            if (out.port == PortStatus::ok) {
                out.timestamp_us = r.timestamp_us;
                // An older timestamp is an old frame (a buffer delivered again) or a clock that
                // jumped back: untrusted, like a repeated one. The next frame after it is
                // judged against it, so a clock that restarted costs one frame.
                out.stale = have_frame_ && r.timestamp_us <= last_frame_us_;
                have_frame_ = true;
                last_frame_us_ = r.timestamp_us;
                if (!out.stale) {
                    out.detection =
                        pipeline_->process(std::span<const Sample>(buffer_.data(), buffer_.size()));
                }
            }
        }
        return out;
    }

    /// No more measurements until the next successful start().
    constexpr void stop() noexcept { configured_ = false; }

    /// The measurement of the last successful start() (default-constructed before).
    [[nodiscard]] constexpr const MeasurementConfig& config() const noexcept { return config_; }
    /// A start() succeeded and no stop() followed: sense() measures.
    [[nodiscard]] constexpr bool configured() const noexcept { return configured_; }
    /// The pipeline given to the constructor.
    [[nodiscard]] constexpr Pipeline& pipeline() const noexcept { return *pipeline_; }
    /// The port given to the constructor.
    [[nodiscard]] constexpr Port& port() const noexcept { return *port_; }

private:
    Port* port_;
    Pipeline* pipeline_;
    std::span<Sample> buffer_;
    MeasurementConfig config_{};
    std::uint64_t last_step_us_ = 0;
    std::uint64_t last_frame_us_ = 0;
    bool have_step_ = false;
    bool have_frame_ = false;
    bool configured_ = false;
};

namespace detail {

// A controller that offers claim()/release() is stepped by one loop only.
template <class Controller>
[[nodiscard]] constexpr bool claim(Controller& c, const void* loop) noexcept {
    if constexpr (requires { c.claim(loop); }) {
        return c.claim(loop);
    } else {
        return true;
    }
}
template <class Controller>
constexpr void release(Controller& c, const void* loop) noexcept {
    if constexpr (requires { c.release(loop); }) { c.release(loop); }
}

}  // namespace detail

/// One sensor, one controller: each step() senses with one SensorChannel and steps the
/// controller with the result (missing data when anything failed). The Crazyflie task and
/// batdeck-replay run this loop.
template <class Port, class Pipeline, class Controller = control::OaController,
          class Sample = IqSample>
    requires SensorPort<Port, Sample> && EchoDetector<Pipeline>
class SensingLoop {
public:
    using sample_type = Sample;                                  ///< as SensorChannel
    using channel_type = SensorChannel<Port, Pipeline, Sample>;  ///< the loop's one sensor

    /// The loop keeps references: the caller owns the port, the pipeline, the controller and
    /// the frame buffer (see SensorChannel). constexpr, so a loop at namespace scope can be
    /// `constinit`.
    constexpr SensingLoop(Port& port, Pipeline& pipeline, Controller& controller,
                          std::span<Sample> buffer) noexcept
        : channel_(port, pipeline, buffer), controller_(&controller) {}

    /// Configures the sensor and the pipeline (see SensorChannel::start) and claims the
    /// controller; refused with `controller_in_use` while another started loop steps it.
    [[nodiscard]] StartResult start(const MeasurementConfig& config) noexcept {
        return start(config, channel_.pipeline().settings());
    }
    /// The same with new pipeline settings (their f_op and ODR are replaced, see
    /// SensorChannel::start).
    [[nodiscard]] StartResult start(const MeasurementConfig& config,
                                    const PipelineSettings& settings) noexcept {
        if (!detail::claim(*controller_, this)) {
            channel_.stop();
            StartResult r;
            r.status = StartStatus::controller_in_use;
            return r;
        }
        const StartResult r = channel_.start(config, settings);
        // a start() refused before the port was touched leaves a running loop running
        if (!r.ok() && !channel_.configured()) { detail::release(*controller_, this); }
        return r;
    }
    /// Stops measuring and lets another loop step the controller.
    constexpr void stop() noexcept {
        channel_.stop();
        detail::release(*controller_, this);
    }

    /// One measurement: trigger, wait, read, process, control. Before a successful start()
    /// the controller is not stepped (it may belong to another loop): the setpoint is hover.
    LoopStep step() noexcept {
        LoopStep out = sense();
        if (!configured()) {
            out.mode = control::OaMode::failsafe;
            return out;
        }
        const control::RangeMeasurement m = out.fresh()
                                                ? control::RangeMeasurement::from(out.detection)
                                                : control::RangeMeasurement::missing();
        out.setpoint = (*controller_)(m, out.dt_s);
        out.mode = controller_->mode();
        return out;
    }

    /// One measurement without the controller (e.g. on the ground before take-off): the
    /// setpoint stays zero and the controller's clock does not run.
    LoopStep sense() noexcept {
        LoopStep out = channel_.sense();
        out.mode = controller_->mode();
        return out;
    }

    /// `step()`, then hands the setpoint to `sink` (e.g. a commanderSetSetpoint wrapper).
    template <class Sink>
    LoopStep step(Sink&& sink) noexcept {
        const LoopStep s = step();
        sink(s.setpoint);
        return s;
    }

    /// The measurement of the last successful start().
    [[nodiscard]] constexpr const MeasurementConfig& config() const noexcept {
        return channel_.config();
    }
    /// Started and not stopped: step() measures and steps the controller.
    [[nodiscard]] constexpr bool configured() const noexcept { return channel_.configured(); }

private:
    channel_type channel_;
    Controller* controller_;
};

/// What one period of a MultiSensorLoop saw and decided.
template <std::size_t Sensors>
struct MultiLoopStep {
    std::array<LoopStep, Sensors> sensors{};  ///< each sensor's step (setpoint left zero)
    control::RangeMeasurement measurement{};  ///< what the controller got
    control::Setpoint setpoint{};  ///< the controller's command (zero when it was not stepped)
    control::OaMode mode = control::OaMode::failsafe;  ///< the controller's mode after the step
    float dt_s = 0.0F;  ///< the first sensor's time since its previous step

    /// Every sensor delivered a trusted measurement.
    [[nodiscard]] constexpr bool fresh() const noexcept {
        return measurement.kind != control::RangeMeasurement::Kind::no_data;
    }
};

/// Fuses one period's sensor steps: the nearest obstacle any of them sees, free when none
/// sees one. A sensor without fresh data makes the whole measurement missing: the obstacle
/// it would have seen may be the nearest, so the controller must not move forward.
template <std::size_t Sensors>
[[nodiscard]] constexpr control::RangeMeasurement
nearest_of(const std::array<LoopStep, Sensors>& steps) noexcept {
    control::RangeMeasurement out = control::RangeMeasurement::free_range();
    for (const LoopStep& s : steps) {
        if (!s.fresh()) { return control::RangeMeasurement::missing(); }
        const control::RangeMeasurement m = control::RangeMeasurement::from(s.detection);
        if (m.kind == control::RangeMeasurement::Kind::obstacle &&
            (out.kind != control::RangeMeasurement::Kind::obstacle ||
             m.distance_m < out.distance_m)) {
            out = m;
        }
    }
    return out;
}

/// Several sensors, one controller: every period each channel senses in turn (the ICUs
/// transmit one after the other, so they do not hear each other's bursts), then the
/// controller steps once with the nearest obstacle. Sizes are template parameters; nothing
/// is allocated.
template <class Channel, std::size_t Sensors, class Controller = control::OaController>
class MultiSensorLoop {
    static_assert(Sensors >= 1, "MultiSensorLoop: at least one sensor");

public:
    using channel_type = Channel;                    ///< a SensorChannel type
    static constexpr std::size_t sensors = Sensors;  ///< the number of channels

    /// Copies the channels (each keeps references to its port, pipeline and buffer) and keeps
    /// a reference to the controller. constexpr, so the loop can be `constinit`.
    constexpr MultiSensorLoop(const std::array<Channel, Sensors>& channels,
                              Controller& controller) noexcept
        : channels_(channels), controller_(&controller) {}

    /// Starts every channel with the same measurement (each pipeline keeps its settings) and
    /// claims the controller. On the first refusal, says which sensor and why.
    [[nodiscard]] StartResult start(const MeasurementConfig& config,
                                    std::size_t* failed_sensor = nullptr) noexcept {
        if (!detail::claim(*controller_, this)) {
            stop();
            StartResult r;
            r.status = StartStatus::controller_in_use;
            return r;
        }
        // Every channel's checks first: refused there, nothing changes (a running loop keeps
        // running); refused by a port or a pipeline, every channel stops.
        for (std::size_t k = 0; k < Sensors; ++k) {
            if (const StartResult r = channels_[k].check(config); !r.ok()) {
                if (!configured()) { detail::release(*controller_, this); }
                if (failed_sensor != nullptr) { *failed_sensor = k; }
                return r;
            }
        }
        for (std::size_t k = 0; k < Sensors; ++k) {
            const StartResult r = channels_[k].start(config);
            if (!r.ok()) {
                stop();
                if (failed_sensor != nullptr) { *failed_sensor = k; }
                return r;
            }
        }
        return StartResult{};
    }
    /// Stops every channel and lets another loop step the controller.
    constexpr void stop() noexcept {
        for (Channel& c : channels_) { c.stop(); }
        detail::release(*controller_, this);
    }

    /// One period: every sensor senses, then the controller steps once (not before a
    /// successful start(): the setpoint is hover).
    MultiLoopStep<Sensors> step() noexcept {
        MultiLoopStep<Sensors> out;
        for (std::size_t k = 0; k < Sensors; ++k) { out.sensors[k] = channels_[k].sense(); }
        out.dt_s = out.sensors[0].dt_s;
        out.measurement = nearest_of(out.sensors);
        if (!configured()) { return out; }
        out.setpoint = (*controller_)(out.measurement, out.dt_s);
        out.mode = controller_->mode();
        return out;
    }

    /// Channel `k` (0 <= k < Sensors; BATDECK_ASSERT checks it).
    [[nodiscard]] constexpr Channel& channel(std::size_t k) noexcept {
        BATDECK_ASSERT(k < Sensors);
        return channels_[k];
    }
    /// Every channel is started: step() steps the controller.
    [[nodiscard]] constexpr bool configured() const noexcept {
        for (const Channel& c : channels_) {
            if (!c.configured()) { return false; }
        }
        return true;
    }

private:
    std::array<Channel, Sensors> channels_;
    Controller* controller_;
};

}  // namespace batdeck::hal

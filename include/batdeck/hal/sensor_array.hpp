// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Up to N ICU-30201s on one deck (one chip select and one INT line each), fired by a
/// FiringSchedule: one slot per `step()`, every measurement time-stamped by its port.
///
/// A step triggers the slot's transmitters `trigger_spacing_us` apart (in reversed order on
/// every other cycle, for the cross-talk gate) and, in pitch-catch slots, puts the listeners
/// into receive-only mode in sync with the transmitter; then waits for, reads and processes
/// every sensor of the slot with its own pipeline (listeners with their own listen
/// pipeline: their frames hold the other sensor's echoes, which must not mix into their own
/// EMA). A sensor that shared its slot with another transmitter goes through its
/// CrosstalkGate. Every failure (trigger, timeout, bus, short read, repeated timestamp,
/// rejected frame) is a reading without trust, so the obstacle picture drops that sensor's
/// range at once.
///
/// Ports: the SensorPort concept, plus optionally
///   trigger_after(delay_us)  transmit `delay_us` after now (a timer, or a busy wait)
///   listen_after(delay_us)   receive only, in sync with a transmitter (SonicLib's triggered
///                            receive-only mode); required for pitch-catch
/// Without trigger_after the array calls trigger() in order (the SPI latency spaces them).

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>

#include "batdeck/control/obstacle_picture.hpp"
#include "batdeck/control/setpoint.hpp"
#include "batdeck/core/detection.hpp"
#include "batdeck/core/iq_sample.hpp"
#include "batdeck/core/sample_format.hpp"
#include "batdeck/core/status.hpp"
#include "batdeck/dsp/pipeline_settings.hpp"
#include "batdeck/hal/bistatic.hpp"
#include "batdeck/hal/crosstalk.hpp"
#include "batdeck/hal/measurement.hpp"
#include "batdeck/hal/port.hpp"
#include "batdeck/hal/schedule.hpp"

namespace batdeck::hal {

/// How a SensorArray fires and gates its sensors.
struct ArraySettings {
    /// How the firing schedule is computed.
    ScheduleSettings schedule{};
    std::uint32_t trigger_spacing_us = 1000;  ///< between the transmitters of a shared slot
    /// The cross-talk gate's limits.
    CrosstalkSettings crosstalk{};
};

/// One sensor's measurement in a step.
struct ArrayReading {
    /// The sensor's index in the array.
    std::uint8_t sensor = 0;
    std::uint8_t transmitter = 0;  ///< whose ping it heard (== sensor unless listening)
    bool listening = false;        ///< a pitch-catch listener
    bool exposed = false;          ///< another transmitter shared the slot
    bool stale = false;            ///< the timestamp is not after the previous one's
    /// ok, or the first port call that failed.
    PortStatus port = PortStatus::ok;
    /// The pipeline's verdict (rejected when there was no frame).
    Detection detection = Detection::rejected(FrameStatus::missing);
    /// The cross-talk gate's verdict.
    CrosstalkVerdict verdict = CrosstalkVerdict::clean;
    std::uint64_t timestamp_us = 0;       ///< when the port took the measurement
    std::uint32_t trigger_offset_us = 0;  ///< its transmit (or listen) delay in the slot

    /// The port delivered a new frame and the pipeline accepted it.
    [[nodiscard]] constexpr bool fresh() const noexcept {
        return port == PortStatus::ok && !stale && detection.valid();
    }
    /// How far the reading may be trusted: none, unconfirmed (possible cross-talk) or trusted.
    [[nodiscard]] constexpr control::Trust trust() const noexcept {
        if (!fresh()) { return control::Trust::none; }
        return verdict == CrosstalkVerdict::unconfirmed ? control::Trust::unconfirmed
                                                        : control::Trust::trusted;
    }
    /// The reading as the controller sees it (no data unless fresh).
    [[nodiscard]] constexpr control::RangeMeasurement measurement() const noexcept {
        return fresh() ? control::RangeMeasurement::from(detection)
                       : control::RangeMeasurement::missing();
    }
};

/// What one slot of a SensorArray measured.
template <std::size_t N>
struct ArrayStep {
    /// One reading per sensor that measured in the slot.
    ArrayReading readings[N]{};
    std::size_t count = 0;  ///< readings[0..count)
    /// The slot that fired.
    FiringSlot slot{};
    /// Its index in the schedule's cycle.
    std::size_t slot_index = 0;
    std::uint64_t now_us = 0;  ///< the array's clock when the slot fired
    float dt_s = 0.0F;         ///< since the previous step (the period on the first)
};

/// Which check or layer refused a SensorArray::start().
enum class ArrayStartStatus : std::uint8_t {
    ok,
    bad_count,           ///< no sensor, or more than the array holds
    bad_measurement,     ///< the MeasurementConfig is invalid (see `measurement`)
    format_mismatch,     ///< `config.format` is not the array's sample type (I/Q or amplitudes)
    buffer_mismatch,     ///< the frame buffer does not hold `config.samples` samples
    bad_array_settings,  ///< cross-talk limits invalid or trigger spacing above 20 ms
    cannot_listen,       ///< pitch-catch, but the port has no listen_after()
    missing_sensor,      ///< a port, pipeline or (pitch-catch) listen pipeline is nullptr
    pipeline_mismatch,   ///< a pipeline's sample count differs from `config.samples`
    port_refused,        ///< a port's configure() failed (see `port`, `sensor`)
    settings_refused,    ///< a pipeline refused its settings (see `settings`, `sensor`)
    bad_schedule,        ///< the schedule refused the mounts or its settings (see `schedule`)
};

/// What SensorArray::start() did: ok, or the cause (and the sensor it concerns).
struct [[nodiscard]] ArrayStartResult {
    ArrayStartStatus status = ArrayStartStatus::ok;  ///< which check refused, or ok
    std::uint8_t sensor = 0;  ///< the sensor refused (port, pipeline and settings causes)
    /// validate(config)'s verdict (the cause of `bad_measurement`)
    MeasurementConfigStatus measurement = MeasurementConfigStatus::ok;
    PortStatus port = PortStatus::ok;              ///< the port's configure() (`port_refused`)
    ConfigStatus settings = ConfigStatus::ok;      ///< the pipeline's (`settings_refused`)
    ScheduleStatus schedule = ScheduleStatus::ok;  ///< the schedule's (`bad_schedule`)

    /// The array is started.
    [[nodiscard]] constexpr bool ok() const noexcept { return status == ArrayStartStatus::ok; }
    /// The result as the port status start() returned before it said why: ok, the refusing
    /// port's status, or bad_config for every other cause.
    [[nodiscard]] constexpr PortStatus port_status() const noexcept {
        if (ok()) { return PortStatus::ok; }
        return status == ArrayStartStatus::port_refused ? port : PortStatus::bad_config;
    }
    /// Code written when start() returned a PortStatus still compiles: the same conversion.
    constexpr operator PortStatus() const noexcept { return port_status(); }  // NOLINT
    /// `r == ArrayStartStatus::x` compares the status alone.
    friend constexpr bool operator==(const ArrayStartResult& r, ArrayStartStatus s) noexcept {
        return r.status == s;
    }
    /// For callers written against a port status: compares port_status().
    friend constexpr bool operator==(const ArrayStartResult& r, PortStatus p) noexcept {
        return r.port_status() == p;
    }
};

/// The cause in words ("ok" when started); a static string.
[[nodiscard]] constexpr const char* to_string(const ArrayStartResult& r) noexcept {
    switch (r.status) {
        case ArrayStartStatus::ok: return "ok";
        case ArrayStartStatus::bad_count: return "sensor count must be 1..N";
        case ArrayStartStatus::bad_measurement: return to_string(r.measurement);
        case ArrayStartStatus::format_mismatch:
            return "measurement's sample format differs from the array's sample type";
        case ArrayStartStatus::buffer_mismatch:
            return "frame buffer size differs from the sample count";
        case ArrayStartStatus::bad_array_settings:
            return "cross-talk limits invalid or trigger spacing above 20 ms";
        case ArrayStartStatus::cannot_listen: return "pitch-catch needs ports with listen_after()";
        case ArrayStartStatus::missing_sensor:
            return "a port, pipeline or listen pipeline is missing";
        case ArrayStartStatus::pipeline_mismatch:
            return "pipeline sample count differs from the measurement's";
        case ArrayStartStatus::port_refused: return to_string(r.port);
        case ArrayStartStatus::settings_refused: return to_string(r.settings);
        case ArrayStartStatus::bad_schedule: return to_string(r.schedule);
    }
    return "unknown";
}

/// Up to N ICU-30201s (ports and pipelines) fired by a FiringSchedule, every measurement
/// time-stamped and gated against cross-talk where the slot lets another sensor's ping arrive.
template <class Port, class Pipeline, std::size_t N, class Sample = IqSample>
    requires SensorPort<Port, Sample>
class SensorArray {
    static_assert(N >= 1 && N <= 8, "an array holds 1..8 sensors");

public:
    /// The array keeps the pointers: the caller owns ports, pipelines and the frame buffer
    /// (one frame, `pipeline.sample_count()` samples; not in CCM RAM on the Crazyflie: DMA).
    /// `listen` pipelines are needed for pitch-catch only (nullptr elsewhere).
    constexpr SensorArray(Port* const (&ports)[N], Pipeline* const (&pipelines)[N],
                          std::span<Sample> buffer,
                          Pipeline* const (&listen)[N] = no_listen_) noexcept
        : buffer_(buffer) {
        for (std::size_t i = 0; i < N; ++i) {
            ports_[i] = ports[i];
            pipelines_[i] = pipelines[i];
            listen_[i] = listen[i];
        }
    }

    /// Configures `count` sensors mounted as `mounts` (f_op replaced by each port's
    /// calibrated value) and computes the schedule. Each pipeline keeps the settings it has
    /// (its threshold, e.g. from `set_threshold()`); only their f_op and ODR are replaced, as
    /// SensingLoop::start(config) does. The result says which check or layer refused.
    ArrayStartResult start(const SensorMount (&mounts)[N], std::size_t count,
                           const MeasurementConfig& config,
                           const ArraySettings& settings) noexcept {
        return start_(mounts, count, config, settings, nullptr);
    }
    /// The same with `pipeline` as every sensor's (and listen pipeline's) settings, f_op and
    /// ODR replaced.
    ArrayStartResult start(const SensorMount (&mounts)[N], std::size_t count,
                           const MeasurementConfig& config, const ArraySettings& settings,
                           const PipelineSettings& pipeline) noexcept {
        return start_(mounts, count, config, settings, &pipeline);
    }

    /// Fires the next slot and returns what each of its sensors measured.
    ArrayStep<N> step() noexcept {
        ArrayStep<N> out;
        if (!configured_) {
            out.count = 0;
            return out;
        }
        const std::uint64_t now = ports_[0]->now_us();
        const std::uint64_t elapsed = now >= last_step_us_ ? now - last_step_us_ : 0U;
        out.dt_s = !have_step_ ? static_cast<float>(config_.period_ms) * 1.0e-3F
                               : static_cast<float>(static_cast<std::uint32_t>(
                                     elapsed < 0xFFFFFFFFU ? elapsed : 0xFFFFFFFFU)) *
                                     1.0e-6F;
        have_step_ = true;
        last_step_us_ = now;
        out.now_us = now;
        out.slot_index = schedule_.next_slot();
        out.slot = schedule_.advance();
        const bool reversed = (cycle_ & 1U) != 0U;
        if (schedule_.next_slot() == 0) { ++cycle_; }
        const bool exposed = out.slot.shared();

        // trigger: transmitters spaced, in reversed order on odd cycles; listeners in sync
        std::size_t order = 0;
        for (std::size_t k = 0; k < count_; ++k) {
            const std::size_t i = reversed ? count_ - 1 - k : k;
            if (!out.slot.measures(i)) { continue; }
            ArrayReading& r = out.readings[out.count++];
            r.sensor = static_cast<std::uint8_t>(i);
            r.transmitter = static_cast<std::uint8_t>(i);
            r.exposed = exposed;
            if (out.slot.transmits(i)) {
                r.trigger_offset_us =
                    static_cast<std::uint32_t>(order++) * settings_.trigger_spacing_us;
                r.port = transmit(*ports_[i], r.trigger_offset_us);
            } else {
                r.listening = true;
                r.port = listen(*ports_[i]);
            }
        }
        if (out.slot.listen != 0U) {
            for (std::size_t k = 0; k < out.count; ++k) {
                ArrayReading& r = out.readings[k];
                if (!r.listening) { continue; }
                for (std::size_t j = 0; j < count_; ++j) {
                    if (out.slot.transmits(j)) { r.transmitter = static_cast<std::uint8_t>(j); }
                }
            }
        }
        // read and process in sensor order
        for (std::size_t k = 0; k < out.count; ++k) {
            ArrayReading& r = out.readings[k];
            const std::size_t i = r.sensor;
            if (r.port == PortStatus::ok) {
                r.port = ports_[i]->wait_ready(config_.ready_timeout_ms);
            }
            if (r.port == PortStatus::ok) {
                const ReadResult rr = ports_[i]->read(buffer_);
                r.port = rr.status;
                if (r.port == PortStatus::ok && rr.samples != buffer_.size()) {
                    r.port = PortStatus::wrong_length;
                }
                if (r.port == PortStatus::ok) {
                    r.timestamp_us = rr.timestamp_us;
                    // older or repeated: an old frame or a clock that jumped back (SensingLoop)
                    r.stale = have_frame_[i] && rr.timestamp_us <= last_frame_us_[i];
                    have_frame_[i] = true;
                    last_frame_us_[i] = rr.timestamp_us;
                    if (!r.stale) {
                        Pipeline& p = r.listening ? *listen_[i] : *pipelines_[i];
                        r.detection =
                            p.process(std::span<const Sample>(buffer_.data(), buffer_.size()));
                    }
                }
            }
            if (!r.listening) {
                r.verdict =
                    gates_[i](r.fresh() ? r.detection : Detection::rejected(FrameStatus::missing),
                              r.timestamp_us, r.exposed, settings_.crosstalk);
            }
        }
        return out;
    }

    /// Hands a step's readings to a picture: sensor i's own measurements to source
    /// `own_source[i]`, its pitch-catch listening (from any transmitter) to
    /// `listen_source[i]` (0xFF: not used).
    template <std::size_t M>
    static constexpr void publish(const ArrayStep<N>& step, control::ObstaclePicture<M>& picture,
                                  const std::uint8_t (&own_source)[N],
                                  const std::uint8_t (&listen_source)[N]) noexcept {
        for (std::size_t k = 0; k < step.count; ++k) {
            const ArrayReading& r = step.readings[k];
            const std::uint8_t src = r.listening ? listen_source[r.sensor] : own_source[r.sensor];
            if (src == 0xFF) { continue; }
            const std::uint64_t t = r.fresh() ? r.timestamp_us : step.now_us;
            picture.update(src, r.measurement(), t, r.trust());
        }
    }

    /// A pitch-catch listener's reading `r` of `step` as a bistatic range (hal/bistatic.hpp):
    /// checked against its transmitter's reading in the same step (it must have pinged, in
    /// sync) and converted by `geometry`. bad_pair for a reading that is not a listener's.
    [[nodiscard]] static BistaticRange bistatic(const ArrayStep<N>& step, const ArrayReading& r,
                                                const BistaticGeometry<N>& geometry) noexcept {
        BistaticRange refused;
        refused.status = BistaticStatus::bad_pair;
        if (!r.listening) { return refused; }
        PitchCatchEcho e;
        e.transmitter = r.transmitter;
        e.listener = r.sensor;
        e.heard = r.measurement();
        e.listen_us = r.timestamp_us;
        e.stale = r.stale;
        e.pinged = false;
        for (std::size_t k = 0; k < step.count; ++k) {
            const ArrayReading& t = step.readings[k];
            if (t.listening || t.sensor != r.transmitter) { continue; }
            e.pinged = t.port == PortStatus::ok && !t.stale;
            e.transmit_us = t.timestamp_us;
        }
        return geometry(e);
    }

    /// As publish() above, and every pitch-catch listener's reading converted by `geometry`
    /// (bistatic()) to source `listen_source[i]` (0xFF: not used): a converted range with the
    /// listener's timestamp (trusted: one transmitter per pitch-catch slot, nothing foreign can
    /// arrive), a refused one as a failed measurement of that source.
    template <std::size_t M>
    static void publish(const ArrayStep<N>& step, control::ObstaclePicture<M>& picture,
                        const std::uint8_t (&own_source)[N], const std::uint8_t (&listen_source)[N],
                        const BistaticGeometry<N>& geometry) noexcept {
        for (std::size_t k = 0; k < step.count; ++k) {
            const ArrayReading& r = step.readings[k];
            const std::uint8_t src = r.listening ? listen_source[r.sensor] : own_source[r.sensor];
            if (src == 0xFF) { continue; }
            if (!r.listening) {
                const std::uint64_t t = r.fresh() ? r.timestamp_us : step.now_us;
                picture.update(src, r.measurement(), t, r.trust());
                continue;
            }
            // a refused echo is no data: the picture drops the pair's reading (as a failure)
            const BistaticRange b = bistatic(step, r, geometry);
            picture.update(src, b.range, r.fresh() ? r.timestamp_us : step.now_us,
                           b.ok() ? control::Trust::trusted : control::Trust::none);
        }
    }

    /// The schedule in use.
    [[nodiscard]] constexpr const FiringSchedule<N>& schedule() const noexcept { return schedule_; }
    /// configure() succeeded.
    [[nodiscard]] constexpr bool configured() const noexcept { return configured_; }
    /// Sensors in the array.
    [[nodiscard]] constexpr std::size_t sensor_count() const noexcept { return count_; }
    /// The measurement of every sensor.
    [[nodiscard]] constexpr const MeasurementConfig& config() const noexcept { return config_; }

    /// The port can delay its trigger (needed for shared slots).
    static constexpr bool can_delay = requires(Port & p, std::uint32_t us) {
        { p.trigger_after(us) } -> std::same_as<PortStatus>;
    };
    /// The port can listen without transmitting (needed for pitch-catch).
    static constexpr bool can_listen = requires(Port & p, std::uint32_t us) {
        { p.listen_after(us) } -> std::same_as<PortStatus>;
    };

private:
    static constexpr Pipeline* no_listen_[N]{};
    static constexpr bool accepts(SampleFormat f) noexcept {
        if constexpr (std::is_same_v<Sample, IqSample>) { return f == SampleFormat::iq; }
        if constexpr (std::is_same_v<Sample, std::uint16_t>) {
            return f == SampleFormat::amplitude;
        }
        return false;
    }
    ArrayStartResult start_(const SensorMount (&mounts)[N], std::size_t count,
                            const MeasurementConfig& config, const ArraySettings& settings,
                            const PipelineSettings* pipeline) noexcept {
        configured_ = false;
        ArrayStartResult r;
        const auto refuse = [&r](ArrayStartStatus s) noexcept {
            r.status = s;
            return r;
        };
        if (count == 0 || count > N) { return refuse(ArrayStartStatus::bad_count); }
        r.measurement = validate(config);
        if (r.measurement != MeasurementConfigStatus::ok) {
            return refuse(ArrayStartStatus::bad_measurement);
        }
        if (!accepts(config.format)) { return refuse(ArrayStartStatus::format_mismatch); }
        if (config.samples != buffer_.size()) { return refuse(ArrayStartStatus::buffer_mismatch); }
        if (!settings.crosstalk.valid() || settings.trigger_spacing_us > 20000U) {
            return refuse(ArrayStartStatus::bad_array_settings);
        }
        const bool pitch_catch = settings.schedule.mode == ScheduleMode::pitch_catch;
        if (pitch_catch && !can_listen) { return refuse(ArrayStartStatus::cannot_listen); }
        SensorMount calibrated[N]{};
        for (std::size_t i = 0; i < count; ++i) {
            r.sensor = static_cast<std::uint8_t>(i);
            if (ports_[i] == nullptr || pipelines_[i] == nullptr ||
                (pitch_catch && count > 1 && listen_[i] == nullptr)) {
                return refuse(ArrayStartStatus::missing_sensor);
            }
            if (pipelines_[i]->sample_count() != config.samples ||
                (pitch_catch && count > 1 && listen_[i]->sample_count() != config.samples)) {
                return refuse(ArrayStartStatus::pipeline_mismatch);
            }
            r.port = ports_[i]->configure(config);
            if (r.port != PortStatus::ok) { return refuse(ArrayStartStatus::port_refused); }
            calibrated[i] = mounts[i];
            calibrated[i].f_op_hz = static_cast<float>(ports_[i]->operating_frequency_hz());
            PipelineSettings ps = pipeline != nullptr ? *pipeline : pipelines_[i]->settings();
            ps.geometry.f_op_hz = calibrated[i].f_op_hz;
            ps.geometry.odr = config.odr;
            r.settings = pipelines_[i]->configure(ps);
            if (r.settings != ConfigStatus::ok) {
                return refuse(ArrayStartStatus::settings_refused);
            }
            if (pitch_catch && listen_[i] != nullptr) {
                PipelineSettings ls = pipeline != nullptr ? *pipeline : listen_[i]->settings();
                ls.geometry = ps.geometry;
                r.settings = listen_[i]->configure(ls);
                if (r.settings != ConfigStatus::ok) {
                    return refuse(ArrayStartStatus::settings_refused);
                }
            }
            gates_[i].reset();
            have_frame_[i] = false;
        }
        r.sensor = 0;
        r.schedule = schedule_.configure(calibrated, count, settings.schedule);
        if (r.schedule != ScheduleStatus::ok) { return refuse(ArrayStartStatus::bad_schedule); }
        settings_ = settings;
        config_ = config;
        count_ = count;
        cycle_ = 0;
        have_step_ = false;
        configured_ = true;
        return r;
    }
    static PortStatus transmit(Port& p, std::uint32_t delay_us) noexcept {
        if constexpr (can_delay) {
            return p.trigger_after(delay_us);
        } else {
            (void)delay_us;
            return p.trigger();
        }
    }
    static PortStatus listen(Port& p) noexcept {
        if constexpr (can_listen) {
            return p.listen_after(0U);
        } else {
            return PortStatus::not_configured;
        }
    }

    Port* ports_[N]{};
    Pipeline* pipelines_[N]{};
    Pipeline* listen_[N]{};
    std::span<Sample> buffer_;
    FiringSchedule<N> schedule_{};
    CrosstalkGate gates_[N]{};
    ArraySettings settings_{};
    MeasurementConfig config_{};
    std::uint64_t last_frame_us_[N]{};
    std::uint64_t last_step_us_ = 0;
    std::size_t count_ = 0;
    std::uint32_t cycle_ = 0;
    bool have_frame_[N]{};
    bool have_step_ = false;
    bool configured_ = false;
};

}  // namespace batdeck::hal

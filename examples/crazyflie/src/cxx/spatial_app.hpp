// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// The several-sensor BatDeck app without the firmware (issue 13): up to N ICU-30201s on their
/// own chip selects in a `hal::SensorArray` (the firing schedule computed from their mounts,
/// the cross-talk gates), optionally the Multi-ranger deck's four horizontal VL53L1x ranges
/// (read by `app_main.cpp` through the firmware's range API, rangeGet), fused in a
/// `control::ObstaclePicture` and flown by `control::DirectionController` under the same
/// flight rules as the one-sensor app (flight_rules.hpp). "Fresh" for those rules: the
/// forward sector has a fresh trusted range, so no take-off and no forward motion without it.
/// With `PitchCatch` (and a port that can listen: IcuPort over a bus with `listen()`), a
/// pitch-catch schedule's listeners get their own pipelines and what they hear is fused as
/// bistatic ranges at the pairs' bisectors (hal/bistatic.hpp), one picture source per
/// listener after the Multi-ranger's.

#include <cstddef>
#include <cstdint>
#include <span>

#include "batdeck/control/direction_controller.hpp"
#include "batdeck/control/obstacle_picture.hpp"
#include "batdeck/core/iq_sample.hpp"
#include "batdeck/dsp/pipeline.hpp"
#include "batdeck/hal/measurement.hpp"
#include "batdeck/hal/sensor_array.hpp"
#include "batdeck_cf_shared.h"
#include "flight_rules.hpp"
#include "velocity_command.hpp"

namespace batdeck_cf {

/// The Multi-ranger's horizontal ranges of one period, metres (rangeGet(rangeFront) ...).
/// The deck's driver reports "no return" as a range beyond the sensor's reach (its
/// out-of-range code, 32.767 m: NOT YET VERIFIED ON HARDWARE); 0, negative or NaN is no data.
struct TofRanges {
    float front_m = 0.0F;
    float back_m = 0.0F;
    float left_m = 0.0F;
    float right_m = 0.0F;
};

/// The state estimate's pose of one period (stateEstimate.x, .y in metres, .yaw in degrees
/// counter-clockwise): the odometry frame the picture's memory keeps obstacles in.
struct EstimatedPose {
    float x_m = 0.0F;
    float y_m = 0.0F;
    float yaw_deg = 0.0F;
};

/// How the several-sensor app reads its sensors.
struct SpatialSettings {
    float tof_max_range_m = 4.0F;    ///< VL53L1x long mode: farther is "no return" (free)
    float tof_max_age_s = 0.10F;     ///< the Multi-ranger updates at ~ 10-20 Hz
    float us_age_margin_s = 0.040F;  ///< added to an ultrasound sensor's revisit period
    /// How long the picture remembers a trusted obstacle as a point in the odometry frame, when
    /// `tick` gets a pose (docs/spatial.md: the simulator flies several sensors with 1.5 s);
    /// 0 turns the memory off.
    float memory_hold_s = 1.5F;
    /// How the sensors fire (array.schedule.mode = pitch_catch needs `PitchCatch`).
    batdeck::hal::ArraySettings array{};
    /// Which pitch-catch pairs are fused and how strictly (pitch-catch only).
    batdeck::hal::BistaticSettings bistatic{};
};

/// What one period asks of the firmware.
template <std::size_t N>
struct SpatialOutput {
    VelocityCommand command{};
    bool send = false;            ///< commanderSetSetpoint(command, priority 3)
    bool relax_priority = false;  ///< commanderRelaxPriority() after the motors are off
    FlightState state = FlightState::idle;
    batdeck::hal::ArrayStep<N> step{};
    batdeck::control::DirectionView view{};
};

template <class Port, std::size_t N, bool PitchCatch = false>
class SpatialApp {
public:
    using Pipeline = batdeck::reference_pipeline;
    using Array = batdeck::hal::SensorArray<Port, Pipeline, N>;
    static constexpr std::size_t samples = Pipeline::samples;
    static constexpr std::size_t tof_sources = 4;
    /// The ultrasound sensors, the Multi-ranger's four, and (PitchCatch) one per listener.
    static constexpr std::size_t max_sources = N + tof_sources + (PitchCatch ? N : 0);

    /// `frame` is the DMA target of the SPI reads (shared by the sensors, read one after the
    /// other): it must not be in CCM RAM.
    constexpr SpatialApp(Port* const (&ports)[N], std::span<batdeck::IqSample, samples> frame,
                         std::uint64_t seed, const AppSettings& settings = {}) noexcept
        : array_(ports, pointers(pipelines_).p, std::span<batdeck::IqSample>(frame),
                 listen_pointers(listen_pipelines_).p),
          controller_(seed), rules_(settings), seed_(seed) {
        for (std::size_t i = 0; i < N; ++i) {
            own_[i] = static_cast<std::uint8_t>(i);  // sensor i's own pings: source i
            listen_[i] = 0xFF;                       // set by start() for pitch-catch
        }
    }

    SpatialApp(const SpatialApp&) = delete;
    SpatialApp& operator=(const SpatialApp&) = delete;

    /// Configures `count` sensors mounted as `mounts`, the schedule and the picture (with the
    /// Multi-ranger's four sources when `multiranger`); on failure `tick` retries every
    /// `restart_interval_s` while on the ground.
    [[nodiscard]] batdeck::hal::PortStatus start(const batdeck::hal::SensorMount (&mounts)[N],
                                                 std::size_t count, bool multiranger,
                                                 const batdeck::hal::MeasurementConfig& config,
                                                 float threshold_lsb = batdeck::paper_threshold,
                                                 const SpatialSettings& settings = {}) noexcept {
        for (std::size_t i = 0; i < N; ++i) { mounts_[i] = mounts[i]; }
        count_ = count;
        multiranger_ = multiranger;
        config_ = config;
        settings_ = settings;
        requested_threshold_ = threshold_lsb;
        since_start_s_ = 0.0F;
        batdeck::PipelineSettings ps;
        ps.threshold = threshold_lsb;
        if (ps.validate(Pipeline::full_scale) != batdeck::ConfigStatus::ok) {
            ps.threshold = batdeck::paper_threshold;
        }
        pitch_catch_ = false;
        for (std::uint8_t& l : listen_) { l = 0xFF; }
        const bool pc = settings.array.schedule.mode == batdeck::hal::ScheduleMode::pitch_catch;
        if (pc && (!PitchCatch || count < 2 ||
                   geometry_.configure(mounts, count, settings.bistatic) !=
                       batdeck::hal::BistaticStatus::ok)) {
            status_ = batdeck::hal::PortStatus::bad_config;
            return status_;
        }
        status_ = array_.start(mounts, count, config, settings.array, ps).port_status();
        if (status_ != batdeck::hal::PortStatus::ok) { return status_; }
        // sources: the ultrasound sensors, then the Multi-ranger's front, back, left, right
        batdeck::control::RangeSource src[max_sources]{};
        for (std::size_t i = 0; i < count; ++i) {
            const float revisit_s = static_cast<float>(array_.schedule().revisit_slots(i)) *
                                    static_cast<float>(config.period_ms) * 1.0e-3F;
            src[i] = {mounts[i].yaw_deg, batdeck::control::RangeSensorKind::ultrasound,
                      revisit_s + settings.us_age_margin_s};
        }
        std::size_t n = count;
        if (multiranger) {
            for (const float b : {0.0F, 180.0F, 90.0F, -90.0F}) {
                src[n++] = {b, batdeck::control::RangeSensorKind::tof, settings.tof_max_age_s};
            }
        }
        // pitch-catch: each listener whose partner's beam overlaps its own, at the bisector
        for (std::size_t i = 0; pc && i < count; ++i) {
            const std::uint8_t tx = array_.schedule().listens_to(i);
            if (!geometry_.fusable(tx, i)) { continue; }  // no partner (0xFF) or no overlap
            const float revisit_s = static_cast<float>(array_.schedule().listen_revisit_slots(i)) *
                                    static_cast<float>(config.period_ms) * 1.0e-3F;
            listen_[i] = static_cast<std::uint8_t>(n);
            src[n++] = {geometry_.bearing_deg(tx, i), batdeck::control::RangeSensorKind::bistatic,
                        revisit_s + settings.us_age_margin_s};
        }
        pitch_catch_ = pc;
        if (picture_.configure(src, n) != batdeck::control::PictureStatus::ok ||
            picture_.set_memory_hold(settings.memory_hold_s) !=
                batdeck::control::PictureStatus::ok) {
            status_ = batdeck::hal::PortStatus::bad_config;
        }
        return status_;
    }

    /// One period: fire the schedule's slot, fuse it with the ToF ranges (`tof`: nullptr when
    /// the Multi-ranger is absent or not read), decide, command. `pose` (nullptr: no estimate)
    /// feeds the picture's memory; without one it holds nothing and the side rule flies alone.
    SpatialOutput<N> tick(const AppParams& p, const TofRanges* tof,
                          const EstimatedPose* pose = nullptr) noexcept {
        SpatialOutput<N> out;
        if (!array_.configured() && rules_.state() == FlightState::idle &&
            since_start_s_ >= rules_.settings().restart_interval_s) {
            (void)start(mounts_, count_, multiranger_, config_, p.threshold_lsb, settings_);
        }
        apply_threshold(p.threshold_lsb);

        out.step = array_.step();
        const std::uint64_t now = out.step.now_us;
        // the pose first: the readings of this period are remembered where the drone is now
        if (pose != nullptr) { picture_.set_pose(pose->x_m, pose->y_m, pose->yaw_deg); }
        if (pitch_catch_) {
            Array::publish(out.step, picture_, own_, listen_, geometry_);
        } else {
            Array::publish(out.step, picture_, own_, listen_);
        }
        if (multiranger_ && tof != nullptr) {
            const float r[tof_sources] = {tof->front_m, tof->back_m, tof->left_m, tof->right_m};
            for (std::size_t k = 0; k < tof_sources; ++k) {
                picture_.update(count_ + k, tof_measurement(r[k]), now);
            }
        }
        const float dt = clamp_dt(out.step.dt_s);
        since_start_s_ += dt;
        const batdeck::control::Setpoint sp = controller_(picture_, now, dt);
        out.view = controller_.view();
        const RulesOutput r = rules_(out.view.forward.known(), sp, dt, p);
        if (r.flight_started) {
            ++flights_;
            controller_.reset(seed_ + flights_);
        }
        take(out, r);
        last_ = out;
        return out;
    }

    /// The latest period for the LOG group: the fused forward range, the first sensor's port
    /// and frame status (stack and overrun fields are the caller's).
    void publish(batdeck_cf_log_t& log) const noexcept {
        const batdeck::control::RangeMeasurement& f = last_.view.forward.range;
        const bool target = f.kind == batdeck::control::RangeMeasurement::Kind::obstacle;
        log.distance_m = target ? f.distance_m : 0.0F;
        log.target = target ? 1 : 0;
        const batdeck::hal::ArrayReading* first =
            last_.step.count > 0 ? &last_.step.readings[0] : nullptr;
        log.amplitude =
            first != nullptr && first->detection.has_target() ? first->detection.amplitude : 0.0F;
        log.index = first != nullptr && first->detection.has_target() ? first->detection.index : 0;
        log.frame = first != nullptr ? static_cast<std::uint8_t>(first->detection.status) : 0;
        log.port = first != nullptr ? static_cast<std::uint8_t>(first->port)
                                    : static_cast<std::uint8_t>(status_);
        log.mode = static_cast<std::uint8_t>(controller_.mode());
        log_command(log, last_, rules_.state());
    }

    [[nodiscard]] FlightState state() const noexcept { return rules_.state(); }
    [[nodiscard]] batdeck::hal::PortStatus start_status() const noexcept { return status_; }
    [[nodiscard]] const Array& array() const noexcept { return array_; }
    /// The picture source of sensor i's pitch-catch listening (0xFF: none).
    [[nodiscard]] std::uint8_t listen_source(std::size_t i) const noexcept {
        return i < N ? listen_[i] : 0xFF;
    }
    [[nodiscard]] const batdeck::control::ObstaclePicture<max_sources>& picture() const noexcept {
        return picture_;
    }
    [[nodiscard]] float threshold_lsb() const noexcept {
        return pipelines_[0].settings().threshold;
    }

private:
    struct Pointers {
        Pipeline* p[N];
    };
    static constexpr Pointers pointers(Pipeline (&pipes)[N]) noexcept {
        Pointers out{};
        for (std::size_t i = 0; i < N; ++i) { out.p[i] = &pipes[i]; }
        return out;
    }
    static constexpr std::size_t listeners = PitchCatch ? N : 1;
    // the listen pipelines (none without PitchCatch: the array refuses pitch-catch then)
    static constexpr Pointers listen_pointers(Pipeline (&pipes)[listeners]) noexcept {
        Pointers out{};
        for (std::size_t i = 0; PitchCatch && i < N; ++i) { out.p[i] = &pipes[i]; }
        return out;
    }
    [[nodiscard]] batdeck::control::RangeMeasurement tof_measurement(float r_m) const noexcept {
        if (!(r_m > 0.0F)) { return batdeck::control::RangeMeasurement::missing(); }  // NaN too
        if (r_m >= settings_.tof_max_range_m) {
            return batdeck::control::RangeMeasurement::free_range();
        }
        return batdeck::control::RangeMeasurement::obstacle_at(r_m);
    }

    void apply_threshold(float t) noexcept {
        if (t == requested_threshold_) { return; }  // NaN never equals: rejected below
        requested_threshold_ = t;
        for (Pipeline& pl : pipelines_) {
            batdeck::PipelineSettings s = pl.settings();
            s.threshold = t;
            (void)pl.configure(s);  // keeps the previous threshold when t is invalid
        }
        for (Pipeline& pl : listen_pipelines_) {
            if (!PitchCatch) { break; }
            batdeck::PipelineSettings s = pl.settings();
            s.threshold = t;
            (void)pl.configure(s);
        }
    }

    Pipeline pipelines_[N]{};
    Pipeline listen_pipelines_[listeners]{};
    Array array_;
    batdeck::hal::BistaticGeometry<N> geometry_{};
    batdeck::control::ObstaclePicture<max_sources> picture_{};
    batdeck::control::DirectionController controller_;
    FlightRules rules_;
    SpatialSettings settings_{};
    batdeck::hal::MeasurementConfig config_{};
    batdeck::hal::SensorMount mounts_[N]{};
    SpatialOutput<N> last_{};
    std::uint64_t seed_;
    std::uint64_t flights_ = 0;
    std::uint8_t own_[N]{};
    std::uint8_t listen_[N]{};
    std::size_t count_ = 0;
    float since_start_s_ = 0.0F;
    float requested_threshold_ = batdeck::paper_threshold;
    batdeck::hal::PortStatus status_ = batdeck::hal::PortStatus::not_configured;
    bool multiranger_ = false;
    bool pitch_catch_ = false;
};

}  // namespace batdeck_cf

// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Host only: a sensor port over the simulated world, so the firmware's very
/// `hal::SensingLoop` (with `batdeck::reference_pipeline` and `control::OaController`) flies
/// the simulated drone.
///
/// The simulation owns a `SimWorld` (the scene, the sensor's pose, the clock) and moves it
/// between loop steps; the port measures at the pose and time of each trigger(), like the
/// real sensor does when the firmware triggers it. It reports the simulated sensor's own f_op
/// (a per-sensor value, as SonicLib's ch_get_frequency does), which the loop hands to the
/// pipeline.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "batdeck/core/iq_sample.hpp"
#include "batdeck/hal/measurement.hpp"
#include "batdeck/hal/port.hpp"
#include "batdeck/sim/echo_model.hpp"
#include "batdeck/sim/rng.hpp"
#include "batdeck/sim/scene.hpp"

namespace batdeck::sim {

/// What the port looks at: moved by the simulation between measurements.
struct SimWorld {
    /// The room (must outlive the port).
    const Scene* scene = nullptr;
    /// Where the sensor is and where it looks.
    SensorPose pose{};
    /// Simulation time, seconds: the port's clock.
    double time_s = 0.0;
};

/// What every simulated ICU-30201 port shares (SimPort, and the several-sensor deck's
/// DeckPort): configuration, the rendered frame, its copy-out, f_op and the clock.
class RenderedPort {
public:
    /// The model and the noise must outlive the port.
    RenderedPort(EchoModel& model, MotorNoise& noise, std::uint64_t seed)
        : model_(&model), noise_(&noise), rng_(seed) {}

    /// ok after a trigger, else timeout.
    [[nodiscard]] hal::PortStatus wait_ready(std::uint32_t /*timeout_ms*/) const {
        return triggered_ ? hal::PortStatus::ok : hal::PortStatus::timeout;
    }
    /// The simulated sensor's calibrated operating frequency.
    [[nodiscard]] float operating_frequency_hz() const {
        return static_cast<float>(model_->sensor().f_op_hz);
    }
    /// The latest measured frame (for recordings and plots).
    [[nodiscard]] std::span<const IqSample> frame() const { return frame_; }
    /// The sensor's own echoes of the latest measurement (the truth behind frame(), for
    /// scoring).
    [[nodiscard]] const std::vector<Echo>& echoes() const { return echoes_; }
    /// The echo model it renders with.
    [[nodiscard]] const EchoModel& model() const { return *model_; }

protected:
    /// Accepts I/Q measurements of 1..340 samples of a world with a scene (else bad_config) and
    /// sets the echo model's measurement.
    hal::PortStatus configure_for(const Scene* scene, const hal::MeasurementConfig& c) {
        configured_ = false;
        if (c.format != hal::SampleFormat::iq || c.samples == 0 ||
            c.samples > hal::icu30201_max_samples || scene == nullptr) {
            return hal::PortStatus::bad_config;
        }
        model_->set_measurement(c.samples, c.odr, c.tx_cycles);
        frame_.assign(c.samples, IqSample{0, 0});
        configured_ = true;
        triggered_ = false;
        return hal::PortStatus::ok;
    }
    /// Copies the rendered frame out; wrong_length when the buffer's size differs.
    hal::ReadResult copy_out(std::span<IqSample> out, std::uint64_t stamp_us) const {
        if (out.size() != frame_.size()) {
            return {hal::PortStatus::wrong_length, static_cast<std::uint16_t>(frame_.size()),
                    stamp_us};
        }
        std::copy(frame_.begin(), frame_.end(), out.begin());
        return {hal::PortStatus::ok, static_cast<std::uint16_t>(frame_.size()), stamp_us};
    }
    /// Renders `e` into the frame; `transmit` false: receive only (no transmit ringdown).
    void render(const std::vector<Echo>& e, bool transmit = true) {
        if (transmit) {
            model_->render(e, frame_, *noise_, rng_);
        } else {
            model_->sensor_mut().transmit = false;
            model_->render(e, frame_, *noise_, rng_);
            model_->sensor_mut().transmit = true;
        }
    }
    /// Seconds of simulation time as the sensor's microsecond clock.
    [[nodiscard]] static std::uint64_t us_of(double t_s) {
        const double us = std::round(t_s * 1e6);
        return us > 0.0 ? static_cast<std::uint64_t>(us) : 0U;
    }

    EchoModel* model_;             ///< renders the frames
    MotorNoise* noise_;            ///< the motors' noise in them
    Rng rng_;                      ///< the port's own random stream
    std::vector<IqSample> frame_;  ///< the latest frame
    std::vector<Echo> echoes_;     ///< the own echoes in it
    bool configured_ = false;      ///< configure() succeeded
    bool triggered_ = false;       ///< a frame waits to be read
};

/// The simulator's sensor port (hal::IqPort): each trigger() renders an I/Q frame of the world at
/// its current pose through the echo model, so the firmware's SensingLoop flies the simulated
/// drone.
class SimPort : public RenderedPort {
public:
    /// The world, the model and the noise must outlive the port.
    SimPort(SimWorld& world, EchoModel& model, MotorNoise& noise, std::uint64_t seed)
        : RenderedPort(model, noise, seed), world_(&world) {}

    /// Accepts I/Q measurements of 1..340 samples once the world has a scene (else bad_config) and
    /// sets the echo model's measurement.
    hal::PortStatus configure(const hal::MeasurementConfig& c) {
        return configure_for(world_->scene, c);
    }

    /// Measures now, at the world's pose.
    hal::PortStatus trigger() {
        if (!configured_) { return hal::PortStatus::not_configured; }
        model_->echoes(*world_->scene, world_->pose, echoes_);  // = EchoModel::measure()
        render(echoes_);
        stamp_us_ = now_us();
        triggered_ = true;
        ++measurements_;
        return hal::PortStatus::ok;
    }

    /// Copies the frame of the latest trigger(); wrong_length when the buffer's size differs.
    hal::ReadResult read(std::span<IqSample> out) {
        if (!triggered_) { return {hal::PortStatus::timeout, 0, 0}; }
        triggered_ = false;
        return copy_out(out, stamp_us_);
    }

    /// The world's time in microseconds.
    [[nodiscard]] std::uint64_t now_us() const { return us_of(world_->time_s); }
    /// Measurements taken so far.
    [[nodiscard]] std::uint64_t measurements() const { return measurements_; }

private:
    SimWorld* world_;
    std::uint64_t stamp_us_ = 0;
    std::uint64_t measurements_ = 0;
};

static_assert(hal::IqPort<SimPort>);

}  // namespace batdeck::sim

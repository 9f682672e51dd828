// SPDX-License-Identifier: Apache-2.0
// Test helper: the simulator's ICU-30201 (sim/echo_model.hpp) on a drone far beyond the paper's:
// a chosen noise floor, ringdown length and motor-noise burst rate. Frames come from the
// simulator's own ringdown, pulse shape and correlated motor noise, not from a stand-in.
#pragma once

#include <batdeck/core/iq_sample.hpp>
#include <batdeck/core/units.hpp>
#include <batdeck/sim/echo_model.hpp>
#include <batdeck/sim/rng.hpp>

#include <cmath>
#include <complex>
#include <cstdint>
#include <numbers>
#include <span>
#include <vector>

namespace batdeck_test {

struct Conditions {
    float floor_mean;    // mean magnitude of the motor noise, LSB
    float ringdown_len;  // samples until the ringdown sinks to the floor's mean
    float burst_prob;    // probability of a motor-noise burst per measurement
    std::uint32_t seed;
};

/// The simulated sensor under `c`: motor noise of mean `floor_mean` whose level varies by
/// +-25 % along the frame, bursts (x1.3-1.7 over 30-90 samples) with probability `burst_prob`,
/// a ringdown that meets the floor's mean at `ringdown_len` and jitters by 2 % in amplitude and
/// 0.02 rad in phase from measurement to measurement.
inline batdeck::sim::UltrasoundSensor noisy_sensor(const Conditions& c) {
    batdeck::sim::UltrasoundSensor s;
    s.noise.mean_lsb = c.floor_mean;
    s.noise.range_variation = 0.25;
    s.noise.burst_probability = c.burst_prob;
    s.ringdown_gain_jitter = 0.02;
    s.ringdown_phase_jitter_rad = 0.02;
    // the ringdown decays from the end of the burst (burst + CIC delay) and reaches the floor's
    // mean `ringdown_len` samples after the start of the frame
    const batdeck::sim::EchoModel m(s);
    const double end =
        m.burst_s() / m.sample_period_s() + static_cast<double>(batdeck::cic_delay_samples(s.odr));
    s.ringdown_decay_samples = (static_cast<double>(c.ringdown_len) - end) /
                               std::log(s.ringdown_lsb / static_cast<double>(c.floor_mean));
    return s;
}

/// Frames of the simulated sensor hovering in free space (receive chain, ringdown, motor
/// noise), optionally with one echo of a given height whose rising edge lies at a sample.
class SimulatedSensor {
public:
    explicit SimulatedSensor(const Conditions& c)
        : model_(noisy_sensor(c)), noise_(model_.sensor().noise), rng_(c.seed) {}

    void operator()(std::span<batdeck::IqSample> frame, int echo_index = -1,
                    float echo_lsb = 0.0F) {
        echoes_.clear();
        if (echo_index >= 0) {
            batdeck::sim::Echo e;
            // the envelope starts where its rising edge (30 % of the height, what the model's
            // delay refers to) lands on echo_index
            const double tau = 1.0 / (std::numbers::pi * model_.sensor().bandwidth_hz);
            e.delay_samples = echo_index - 1.097 * tau / model_.sample_period_s();
            e.amplitude = std::polar(static_cast<double>(echo_lsb),
                                     rng_.uniform(0.0, 2.0 * std::numbers::pi));
            echoes_.push_back(e);
        }
        model_.render(echoes_, frame, noise_, rng_);
    }

    [[nodiscard]] const batdeck::sim::EchoModel& model() const { return model_; }

private:
    batdeck::sim::EchoModel model_;
    batdeck::sim::MotorNoise noise_;
    batdeck::sim::Rng rng_;
    std::vector<batdeck::sim::Echo> echoes_;
};

}  // namespace batdeck_test

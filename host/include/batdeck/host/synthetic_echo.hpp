// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Host only: a small synthetic ICU-30201 frame generator for demos, tests and benchmarks.
///
/// Not the physical echo model of the simulator: a noise floor of Gaussian I and Q (its
/// magnitude is Rayleigh distributed, mean ~1700 LSB as the paper's motor-noise floor), an
/// exponentially decaying ringdown in the first samples, and one echo pulse as long as the
/// 512-cycle transmit burst (512 / 16 MUTCLK cycles per f_op period / N = 8 samples at N = 4)
/// at the sample index a reflector at `distance_m` produces.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <span>

#include "batdeck/core/iq_sample.hpp"
#include "batdeck/core/units.hpp"

namespace batdeck::host {

/// What SyntheticEcho draws: the paper's noise floor, a ringdown and one echo.
struct SyntheticEchoSettings {
    /// Index <-> distance of the frames (f_op, ODR divider, CIC delay).
    SampleGeometry geometry{};
    float noise_floor_mean_lsb = 1700.0F;  ///< mean magnitude of the noise (Rayleigh)
    float ringdown_peak_lsb = 30000.0F;    ///< magnitude at sample 0
    float ringdown_decay_samples = 3.0F;   ///< e-folding length of the ringdown
    float echo_amplitude_lsb = 12000.0F;   ///< peak magnitude of the echo
    float echo_length_samples = 8.0F;      ///< 512 transmit cycles at N = 4
};

/// Writes one frame. `distance_m <= 0` means no reflector.
class SyntheticEcho {
public:
    /// A generator with its own random stream: the same seed gives the same frames.
    explicit SyntheticEcho(std::uint32_t seed, SyntheticEchoSettings s = {}) : rng_(seed), s_(s) {}

    /// Fills `frame` with noise, the ringdown and an echo from a reflector `distance_m` away (none
    /// when <= 0).
    void operator()(std::span<IqSample> frame, float distance_m) {
        // Rayleigh mean = sigma * sqrt(pi / 2)
        const float sigma = s_.noise_floor_mean_lsb / 1.2533141F;
        std::normal_distribution<float> noise(0.0F, sigma);
        std::uniform_real_distribution<float> phase(0.0F, 6.2831853F);
        const float echo_index = distance_m > 0.0F ? s_.geometry.index_at(distance_m) : -1.0e9F;
        const float echo_phase = phase(rng_);
        for (std::size_t k = 0; k < frame.size(); ++k) {
            const auto t = static_cast<float>(k);
            float re = noise(rng_);
            float im = noise(rng_);
            const float ring = s_.ringdown_peak_lsb * std::exp(-t / s_.ringdown_decay_samples);
            re += ring;
            const float u = (t - echo_index) / s_.echo_length_samples;
            if (u >= 0.0F && u <= 1.0F) {
                const float env = s_.echo_amplitude_lsb * std::sin(3.1415927F * u);
                re += env * std::cos(echo_phase + 0.9F * t);
                im += env * std::sin(echo_phase + 0.9F * t);
            }
            frame[k] = IqSample{clamp16(im), clamp16(re)};
        }
    }

private:
    static std::int16_t clamp16(float v) {
        return static_cast<std::int16_t>(std::clamp(std::lround(v), -32768L, 32767L));
    }
    std::mt19937 rng_;
    SyntheticEchoSettings s_;
};

}  // namespace batdeck::host

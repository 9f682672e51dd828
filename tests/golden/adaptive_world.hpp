// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Host only: the synthetic measurements of the adaptive pipeline's golden sequence. Integer
/// arithmetic only (PCG32, fixed-point rotations, no libm, no float), so the frames are the same
/// on every machine and standard library: a high noise floor (Gaussian I and Q from an
/// Irwin-Hall sum, mean magnitude about 3.5k AU, twice the paper's), a phase-stable ringdown that
/// sinks into it after about 40 samples (twice the paper's mask) with a 2 % gain jitter per
/// measurement, optional motor-noise bursts over a span of samples, and one 8-sample echo with a
/// random carrier phase.

#include <array>
#include <cstddef>
#include <cstdint>

#include "batdeck/control/random.hpp"
#include "batdeck/core/iq_sample.hpp"

namespace batdeck::golden {

struct AdaptiveScene {
    int echo_index = -1;         ///< first sample of the echo (-1: none)
    std::int32_t echo_lsb = 0;   ///< peak magnitude of the echo
    std::size_t burst_from = 0;  ///< motor-noise burst over [burst_from, burst_to)
    std::size_t burst_to = 0;
    std::int32_t burst_gain_q8 = 256;  ///< noise gain inside the burst (Q8)
};

/// A random scene of the generated streams (the stress test, the M4 cost report's burst
/// stream): with `echoes`, an echo anywhere in the frame in two frames of three (2k-42k AU);
/// a motor-noise burst of 10-130 samples at 1-2.6 x the noise in one frame of four. `below(n)`
/// draws uniformly from 0 .. n - 1; the draws come in a fixed order, so a seed repeats a stream.
template <class Below>
constexpr AdaptiveScene random_scene(Below&& below, bool echoes = true) noexcept {
    AdaptiveScene sc;
    if (echoes && below(3) != 0) {
        sc.echo_index = static_cast<int>(below(340));
        sc.echo_lsb = static_cast<std::int32_t>(2000 + below(40000));
    }
    if (below(4) == 0) {
        sc.burst_from = below(300);
        sc.burst_to = sc.burst_from + 10 + below(120);
        sc.burst_gain_q8 = static_cast<std::int32_t>(256 + below(400));
    }
    return sc;
}

class AdaptiveWorld {
public:
    static constexpr std::size_t samples = 340;
    static constexpr std::int64_t sigma_lsb = 2800;  ///< per component: mean |z| ~ 3.5k AU
    static constexpr std::int64_t ring_peak_lsb = 30000;

    explicit AdaptiveWorld(std::uint64_t seed) : rng_(seed, 0x5EEDULL) {}

    void operator()(std::array<IqSample, samples>& frame, const AdaptiveScene& sc) {
        // Ringdown: A * r^k * exp(j (0.4 + 0.7 k)), r = 0.944 (30000 -> ~3000 in 40 samples),
        // as a Q30 complex rotation; the gain jitters by about 2 % per measurement.
        constexpr std::int64_t one = std::int64_t{1} << 30;
        constexpr std::int64_t rot_re = 775'253'435;  // 0.944 cos 0.7 in Q30
        constexpr std::int64_t rot_im = 652'986'960;  // 0.944 sin 0.7
        const std::int64_t jitter = gaussian() / 50;  // ~N(0, 0.02) in Q16
        std::int64_t ring_re = (ring_peak_lsb * 988'981'712 / one) * (65536 + jitter);  // cos 0.4
        std::int64_t ring_im = (ring_peak_lsb * 418'134'761 / one) * (65536 + jitter);  // sin 0.4
        // Echo: sin(pi v) envelope over 8 samples, carrier 0.9 rad per sample, random phase.
        constexpr std::int64_t env_q15[9] = {0, 12540, 23170, 30274, 32768, 30274, 23170, 12540, 0};
        constexpr std::int64_t car_re = 667'448'621;  // cos 0.9 in Q30
        constexpr std::int64_t car_im = 841'090'865;  // sin 0.9
        constexpr std::int64_t phase_re[8] = {one,  759'250'125,  0, -759'250'125,
                                              -one, -759'250'125, 0, 759'250'125};
        const std::uint32_t ph = rng_() >> 29U;
        std::int64_t echo_re = phase_re[ph];
        std::int64_t echo_im = phase_re[(ph + 6U) % 8U];  // sin = cos(x - pi/2)
        for (std::size_t k = 0; k < samples; ++k) {
            std::int64_t sigma = sigma_lsb;
            if (k >= sc.burst_from && k < sc.burst_to) { sigma = sigma * sc.burst_gain_q8 / 256; }
            std::int64_t re = gaussian() * sigma / 65536 + ring_re / 65536;
            std::int64_t im = gaussian() * sigma / 65536 + ring_im / 65536;
            const std::int64_t rr = (ring_re * rot_re - ring_im * rot_im) / one;
            ring_im = (ring_re * rot_im + ring_im * rot_re) / one;
            ring_re = rr;
            const auto kk = static_cast<int>(k);
            if (sc.echo_index >= 0 && kk >= sc.echo_index && kk <= sc.echo_index + 8) {
                const std::int64_t env = sc.echo_lsb * env_q15[kk - sc.echo_index] / 32768;
                re += env * echo_re / one;
                im += env * echo_im / one;
            }
            if (sc.echo_index >= 0) {
                const std::int64_t er = (echo_re * car_re - echo_im * car_im) / one;
                echo_im = (echo_re * car_im + echo_im * car_re) / one;
                echo_re = er;
            }
            frame[k] = IqSample{clamp16(im), clamp16(re)};
        }
    }

private:
    /// About N(0, 1) in Q16: the sum of four uniforms, scaled to unit variance.
    std::int64_t gaussian() {
        std::int64_t s = 0;
        for (int n = 0; n < 4; ++n) { s += static_cast<std::int64_t>(rng_() >> 16U) - 32768; }
        return s * 65536 / 37837;  // the sum's standard deviation is 65536 / sqrt(3)
    }
    static std::int16_t clamp16(std::int64_t v) {
        return static_cast<std::int16_t>(v < -32768 ? -32768 : (v > 32767 ? 32767 : v));
    }

    control::Pcg32 rng_;
};

}  // namespace batdeck::golden

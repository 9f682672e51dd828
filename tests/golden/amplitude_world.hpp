// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Synthetic on-sensor amplitude frames (CH_OUTPUT_AMP) for the amplitude golden sequence, shaped
/// after the real-sensor statistics of issue 11: blanked samples 0-13 (below 950 LSB), a ringdown
/// tail of 6.4-7.9k at samples 20-29, a floor of 2-6k whose per-sample mean moves by a few hundred
/// LSB along the frame, noise with a spread of about 0.35 x the floor, white from frame to frame
/// and correlated along fast time (AR(1), coefficient 3/4), and a wall echo of 1.9-3.3 x the
/// floor, about ten samples wide, fading by up to 20 % from frame to frame. Integer arithmetic only
/// (PCG32, no libm, no float), so the frames are the same on every machine and standard library.

#include <array>
#include <cstddef>
#include <cstdint>

#include "batdeck/control/random.hpp"

namespace batdeck::golden {

struct AmplitudeScene {
    std::int32_t floor_lsb = 4500;       ///< mean noise floor
    std::int32_t spread_permille = 350;  ///< noise spread / floor
    int echo_index = -1;                 ///< first sample of the wall's echo (-1: none)
    std::int32_t echo_ratio_x10 = 30;    ///< echo peak / floor, times ten
    std::int32_t echo_width = 10;        ///< samples
    bool ringdown_tail = true;           ///< the 6.4-7.9k tail after the mask
};

class AmplitudeWorld {
public:
    static constexpr std::size_t samples = 340;

    explicit AmplitudeWorld(std::uint64_t seed) : rng_(seed, 0xA3B17EULL) {}

    void operator()(std::array<std::uint16_t, samples>& frame, const AmplitudeScene& sc) {
        // the tail's peak for this frame: 6.4k .. 7.9k at sample 20 .. 22
        const std::int32_t tail_peak = 6400 + below(1501);
        const std::int32_t tail_at = 20 + below(3);
        // the echo's fading: 80 .. 120 % of its mean peak
        const std::int32_t fade_pct = 80 + below(41);
        std::int32_t g = gauss();  // AR(1) state, std about 1000
        for (std::size_t k = 0; k < samples; ++k) {
            const auto i = static_cast<std::int32_t>(k);
            std::int32_t v = 0;
            if (k < 14) {
                v = 300 + below(650);  // blanking
            } else {
                g = (3 * g) / 4 + (gauss() * 58) / 100;
                // the per-sample mean: +-280 LSB along the frame (a slow triangle)
                const std::int32_t phase = i % 160;
                const std::int32_t ramp = (phase < 80 ? phase : 160 - phase) * 7 - 280;
                const std::int64_t noise =
                    std::int64_t{g} * sc.spread_permille * sc.floor_lsb / 1'000'000;
                v = sc.floor_lsb + ramp + static_cast<std::int32_t>(noise);
                if (sc.ringdown_tail && i >= 14 && i < 32) {
                    const std::int32_t dist = i > tail_at ? i - tail_at : tail_at - i;
                    const std::int32_t tail = tail_peak - dist * (tail_peak / 9);
                    v = v > tail ? v : tail;
                }
                if (sc.echo_index >= 0 && i >= sc.echo_index && i < sc.echo_index + sc.echo_width) {
                    // a triangle over the echo's width, peak (ratio - 1) x floor above the floor
                    const std::int32_t half = sc.echo_width / 2;
                    const std::int32_t off = i - sc.echo_index;
                    const std::int32_t rise = off < half ? off + 1 : sc.echo_width - off;
                    const std::int64_t peak =
                        std::int64_t{sc.floor_lsb} * (sc.echo_ratio_x10 - 10) / 10 * fade_pct / 100;
                    v += static_cast<std::int32_t>(peak * rise / (half + 1));
                }
            }
            frame[k] = static_cast<std::uint16_t>(v < 0 ? 0 : (v > 65535 ? 65535 : v));
        }
    }

private:
    std::int32_t below(std::uint32_t n) { return static_cast<std::int32_t>(rng_() % n); }
    /// Irwin-Hall: the sum of four uniforms in -1000 .. 1000, std about 1155.
    std::int32_t gauss() {
        std::int32_t s = 0;
        for (int n = 0; n < 4; ++n) { s += below(2001) - 1000; }
        return s;
    }

    control::Pcg32 rng_;
};

}  // namespace batdeck::golden

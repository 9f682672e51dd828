// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// The adaptive detector's noise level L and spread S, robust over range (docs/detectors.md):
/// per frame, the mean m of the band maxima over a range of bands, then their mean with each
/// clipped at 1.25 m and the mean distance of the clipped maxima from m. The noise is nearly
/// stationary along range and an echo fills two or three bands, so clipped it moves these
/// statistics by a few per cent: an echo in view from the first frame is not learned as noise.
/// L and S are the mean of the first 8 frames' statistics, then an EMA that rises by 1/4 and
/// falls by 1/16 of the difference per frame: usable after a few frames at any frame rate.

#include <cstddef>
#include <cstdint>

#include "batdeck/core/fixed.hpp"
#include "batdeck/dsp/kernels/adaptive.hpp"

namespace batdeck {

/// One frame's noise statistics (Mag16 units).
struct NoiseLevelSample {
    std::uint32_t level;   ///< the clipped mean of the band maxima
    std::uint32_t spread;  ///< the mean distance of the clipped band maxima from their mean
};

/// L and S learned from the band maxima of bands [From, To), which come packed two per word
/// (band 2k in the low half of word k, band 2k + 1 in the high half), as BandPeakTracker's
/// prefilter writes them. Allocation-free, constexpr-constructible.
template <std::size_t From, std::size_t To>
class RobustNoiseLevel {
    static_assert(From < To, "RobustNoiseLevel: at least one band");

public:
    /// Bands the statistics are taken over.
    static constexpr std::uint32_t bands = static_cast<std::uint32_t>(To - From);

    /// This frame's statistics (no state changes), on the packed band maxima
    /// (`kernels::halves_sum`, `kernels::clipped_distance`).
    [[nodiscard]] static NoiseLevelSample measure(const std::uint32_t* maxima) noexcept {
        constexpr std::size_t pairs = end_pair - first_pair;
        std::uint32_t sum = edges(maxima, [](std::uint32_t v) noexcept { return v; });
        sum += kernels::halves_sum(maxima + first_pair, pairs);
        const std::uint32_t m = (sum + bands / 2U) / bands;
        const std::uint32_t clip = m + (m >> 2U);
        const std::uint32_t clip16 = clip < 0xFFFFU ? clip : 0xFFFFU;
        std::uint32_t clipped = 0;
        std::uint32_t distance = 0;
        kernels::clipped_distance(maxima + first_pair, pairs, clip16 * 0x00010001U, m * 0x00010001U,
                                  clipped, distance);
        clipped += edges(maxima, [&](std::uint32_t v) noexcept { return v < clip ? v : clip; });
        distance += edges(maxima, [&](std::uint32_t v) noexcept {
            v = v < clip ? v : clip;
            return v > m ? v - m : m - v;
        });
        return {(clipped + bands / 2U) / bands, (distance + bands / 2U) / bands};
    }

    /// Learns one frame's statistics; `frames_learned` frames have been learned before it.
    constexpr void learn(const NoiseLevelSample& s, std::uint16_t frames_learned) noexcept {
        level_ = learned(level_, s.level, frames_learned);
        spread_ = learned(spread_, s.spread, frames_learned);
    }
    /// Forgets L and S.
    constexpr void reset() noexcept {
        level_ = 0;
        spread_ = 0;
    }
    /// L, Mag16.
    [[nodiscard]] constexpr Mag16 level() const noexcept { return level_; }
    /// S, Mag16.
    [[nodiscard]] constexpr Mag16 spread() const noexcept { return spread_; }

private:
    static constexpr std::size_t first_pair = (From + 1) / 2;  // the first whole pair
    static constexpr std::size_t end_pair = To / 2;            // one past the last whole pair

    // f over the bands of [From, To) outside the whole pairs (an odd first band, an odd end).
    template <class F>
    [[nodiscard]] static constexpr std::uint32_t edges(const std::uint32_t* maxima, F f) noexcept {
        std::uint32_t r = 0;
        if constexpr (From % 2 == 1) { r += f(maxima[From / 2] >> 16U); }
        if constexpr (To % 2 == 1) { r += f(maxima[To / 2] & 0xFFFFU); }
        return r;
    }

    [[nodiscard]] static constexpr Mag16 learned(Mag16 old, std::uint32_t s,
                                                 std::uint16_t frames) noexcept {
        if (frames == 0) { return static_cast<Mag16>(s); }
        const std::int32_t d = static_cast<std::int32_t>(s) - std::int32_t{old};
        std::int32_t step;
        if (frames < 8) {
            const std::int32_t k = std::int32_t{frames} + 1;  // the mean of k frames
            step = d >= 0 ? (d + k / 2) / k : -((-d + k / 2) / k);
        } else {
            step = d > 0 ? round_div<4>(d) : round_div<16>(d);
        }
        return static_cast<Mag16>(std::int32_t{old} + step);
    }

    Mag16 level_ = 0;
    Mag16 spread_ = 0;
};

}  // namespace batdeck

// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Noise-floor tracking per range band, across measurements.
///
/// Real Crazyflie recordings differ from the paper's drone: noise floors of 2-6k AU and noise
/// peaks up to ~10.6k AU even after K_s = 3, where the paper's constant 6000 reports phantom
/// obstacles. What decides a false alarm is how high the noise *peaks* reach, so each band of
/// B samples tracks the typical maximum of its filtered values: an asymmetric EMA that rises
/// by 1/4 of the excess and decays by 1/32 of the deficit per measurement, which settles near
/// the upper tail of the band maximum (a detector then sets its threshold a margin above).
/// Only bands that lie before the frame's first detection are updated (first-peak logic makes
/// them target-free), and rejected frames never reach it, so a broken frame cannot lower it.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "batdeck/core/fixed.hpp"

namespace batdeck {

template <std::size_t N, std::size_t B = 8>
class BandPeakTracker {
    static_assert(N >= 1, "BandPeakTracker: N must be at least 1");
    static_assert(B >= 1 && B <= N, "BandPeakTracker: band width must be 1 .. N");

public:
    static constexpr std::size_t band_width = B;
    static constexpr std::size_t bands = (N + B - 1) / B;

    constexpr void reset() noexcept {
        peak_ = {};
        count_ = {};
    }
    constexpr void reset_bands_before(std::size_t sample) noexcept {
        for (std::size_t b = 0; b < bands && b * B < sample; ++b) {
            peak_[b] = 0;
            count_[b] = 0;
        }
    }

    /// Updates every band that ends at or before `clear_until` (exclusive sample index) with
    /// the maximum of `filtered` over the band.
    constexpr void update(std::span<const Mag16, N> filtered, std::size_t clear_until) noexcept {
        for (std::size_t b = 0; b < bands; ++b) {
            const std::size_t begin = b * B;
            const std::size_t stop = begin + B < N ? begin + B : N;
            if (stop > clear_until) { break; }
            Mag16 hi = 0;
            for (std::size_t i = begin; i < stop; ++i) { hi = filtered[i] > hi ? filtered[i] : hi; }
            if (count_[b] == 0) {
                peak_[b] = hi;
            } else {
                const std::int32_t p = peak_[b];
                const std::int32_t d = std::int32_t{hi} - p;
                peak_[b] = static_cast<Mag16>(p + (d > 0 ? round_div<4>(d) : round_div<32>(d)));
            }
            if (count_[b] < 0xFFU) { ++count_[b]; }
        }
    }

    [[nodiscard]] static constexpr std::size_t band_of(std::size_t i) noexcept { return i / B; }
    [[nodiscard]] constexpr Mag16 peak(std::size_t band) const noexcept { return peak_[band]; }
    [[nodiscard]] constexpr std::uint8_t frames(std::size_t band) const noexcept {
        return count_[band];
    }

private:
    std::array<Mag16, bands> peak_{};
    std::array<std::uint8_t, bands> count_{};
};

}  // namespace batdeck

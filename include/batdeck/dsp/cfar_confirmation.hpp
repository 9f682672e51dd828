// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// The adaptive detector's per-sample rule on a band whose maximum lies above its band
/// threshold tb (docs/detectors.md): the first sample i above t = max(tb, CFAR mean + offset)
/// whose 8-sample mean y[i .. i + 7] and y[i + 4] lie above t too. The CFAR mean is that of 16
/// reference cells ending 4 guard cells before i (the echo's rising edge stays out).

#include <cstddef>
#include <cstdint>

#include "batdeck/core/fixed.hpp"
#include "batdeck/dsp/first_peak.hpp"
#include "batdeck/dsp/kernels/adaptive.hpp"
#include "batdeck/dsp/kernels/packed_adaptive.hpp"

namespace batdeck {

/// The CFAR and fast-time confirmation of `AdaptiveEchoPipeline` over N filtered values in bands
/// of B. A value type without state.
template <std::size_t N, std::size_t B>
struct CfarConfirmation {
    /// Reference cells of the CFAR mean (a power of two: the mean is a shift).
    static constexpr std::uint32_t cells = 16;
    /// Guard cells between the cell under test and its reference cells.
    static constexpr std::uint32_t guard = 4;
    /// Fast-time confirmation: the mean of y[i .. i + 7] and y[i + 4] above T(i) too.
    static constexpr std::size_t span = 8;

    /// Mean of the reference cells of sample i of `y`, or 0 when they would reach before
    /// `start` (the detector's mask).
    [[nodiscard]] static constexpr std::uint32_t mean_at(const Mag16* y, std::size_t i,
                                                         std::size_t start) noexcept {
        if (i < start + guard + cells) { return 0; }
        std::uint32_t sum = 0;
        for (std::size_t j = i - guard - cells; j < i - guard; ++j) { sum += y[j]; }
        return sum / cells;
    }

    /// False when no sample of band b can pass for the band threshold tb: a sample passes only
    /// with y[i] and y[i + 4] above tb, which the band's words test in a few packed steps
    /// (`operator()` tests it sample by sample: the same result, at a compare and a branch per
    /// sample).
    [[nodiscard, gnu::always_inline]] static bool may_pass(const Mag16* y, std::size_t b,
                                                           std::uint32_t tb) noexcept {
        if constexpr (B == 8) {
            if (b * B + 12 <= N) { return kernels::band_has_candidates(y + b * B, tb); }
        }
        return true;
    }

    /// The rule on band b of `y` (its maximum above tb), from sample `start` on: the first
    /// sample found, or no_crossing; `threshold_at` becomes the threshold it crossed. The CFAR
    /// sum is computed only for a sample above tb whose y[i + 4] lies above tb too. Inlined into
    /// the caller: as a call, its arguments cost more per band than the rule.
    [[gnu::always_inline]] std::size_t operator()(const Mag16* y, std::size_t b, std::uint32_t tb,
                                                  std::size_t start, std::uint32_t offset,
                                                  Mag16& threshold_at) const noexcept {
        static_assert(cells == 16, "sum16 adds 16 cells");
        const std::size_t begin = b * B;
        const std::size_t end = begin + B < N - span ? begin + B : N - span;
        const std::size_t full = start + guard + cells;
        for (std::size_t i = begin < start ? start : begin; i < end; ++i) {
            const std::uint32_t v = y[i];
            if (v <= tb) { continue; }
            // y[i + 4] must lie above T(i) >= tb too: tested before the CFAR sum, which a noise
            // burst's humps would otherwise pay for sample by sample (the same result)
            const std::uint32_t mid = y[i + span / 2];
            if (mid <= tb) { continue; }
            std::uint32_t t = tb;
            if (i >= full) {
                const std::uint32_t by_cfar =
                    packed::sum16(y + (i - guard - cells)) / cells + offset;
                if (v <= by_cfar) { continue; }
                t = by_cfar > t ? by_cfar : t;
            }
            if (mid <= t) { continue; }  // the cheaper test first
            static_assert(span == 8, "sum8 adds the span");
            if (packed::sum8(y + i) <= t * span) { continue; }  // their mean above t too
            threshold_at = static_cast<Mag16>(t < mag16_max ? t : mag16_max);
            return i;
        }
        return no_crossing;
    }
};

}  // namespace batdeck

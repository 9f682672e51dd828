// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// First-peak ranging (paper: "OA Algorithm Implementation"): the closest obstacle is the
/// first sample after the ringdown whose filtered magnitude exceeds a constant threshold
/// (Thres_const = 6000 AU: measured motor noise stays below it). Double reflections arrive
/// later than the first echo, so they are never the first peak and need no filtering.

#include <cstddef>
#include <span>

namespace batdeck {

/// The paper's threshold, in sensor LSB (AU).
inline constexpr float paper_threshold = 6000.0F;

/// Index value meaning "nothing crossed".
inline constexpr std::size_t no_crossing = static_cast<std::size_t>(-1);

/// Scans a filtered frame for the first value strictly above `threshold`, starting at
/// `begin` (the ringdown mask). T is the pipeline's value type (Mag16 half-LSB steps or
/// float LSB), and so is the threshold.
template <class T>
struct FirstPeakRanger {
    T threshold{};  ///< in the value type's unit (Mag16: half-LSB steps)

    /// Whether a filtered value is a detection: strictly above the threshold. The pipelines
    /// ask this while they filter (one pass over the frame), the scan below after it.
    [[nodiscard]] constexpr bool crosses(T value) const noexcept { return value > threshold; }

    /// Index of the first crossing in `filtered` at or after `begin`, or `no_crossing`.
    [[nodiscard]] constexpr std::size_t operator()(std::span<const T> filtered,
                                                   std::size_t begin = 0) const noexcept {
        for (std::size_t i = begin; i < filtered.size(); ++i) {
            if (crosses(filtered[i])) { return i; }
        }
        return no_crossing;
    }

    /// Fractional position of the crossing between sample k-1 (value `before`, not above the
    /// threshold) and sample k (value `at`, above it), by linear interpolation: in [k-1, k).
    [[nodiscard]] constexpr float refine(std::size_t k, float before, float at,
                                         float threshold_value) const noexcept {
        const float rise = at - before;
        if (!(rise > 0.0F) || k == 0) { return static_cast<float>(k); }
        float frac = (threshold_value - before) / rise;
        frac = frac < 0.0F ? 0.0F : (frac > 1.0F ? 1.0F : frac);
        return static_cast<float>(k - 1) + frac;
    }
};

}  // namespace batdeck

// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Runtime settings of an echo pipeline, and how a threshold crossing becomes a Detection.
/// Shared by the firmware `EchoPipeline` and the host's runtime-sized pipeline, so both
/// report identically.

#include <cstddef>
#include <cstdint>
#include <iterator>
#include <span>
#include <type_traits>

#include "batdeck/core/detection.hpp"
#include "batdeck/core/fixed.hpp"
#include "batdeck/core/status.hpp"
#include "batdeck/core/units.hpp"
#include "batdeck/dsp/first_peak.hpp"
#include "batdeck/profile/assert.hpp"

namespace batdeck {

/// What a user tunes without recompiling.
struct PipelineSettings {
    float threshold = paper_threshold;  ///< LSB (AU); detection when filtered > threshold
    SampleGeometry geometry{};          ///< f_op, ODR divider, speed of sound, CIC correction
    bool refine = false;  ///< distance from the interpolated crossing instead of the index

    /// ok, the geometry's cause (see SampleGeometry::validate), or bad_threshold when the
    /// threshold is not in (0, full_scale) LSB (NaN fails); full_scale is the pipeline's.
    [[nodiscard]] constexpr ConfigStatus validate(float full_scale) const noexcept {
        if (const ConfigStatus g = geometry.validate(); g != ConfigStatus::ok) { return g; }
        if (!(threshold > 0.0F && threshold < full_scale)) { return ConfigStatus::bad_threshold; }
        return ConfigStatus::ok;
    }
};

/// A pipeline's filtered frame, all N samples: the values after the ringdown mask as the
/// filter holds them, and 0 inside the mask (never filtered, so no state is kept for them).
template <class T>
class FilteredFrame {
public:
    /// A view (nothing copied) of the filter state `after_mask`, behind `ringdown` masked
    /// samples.
    constexpr FilteredFrame(std::span<const T> after_mask, std::size_t ringdown) noexcept
        : after_mask_(after_mask), ringdown_(ringdown) {}

    /// N: the masked samples and the filtered ones.
    [[nodiscard]] constexpr std::size_t size() const noexcept {
        return ringdown_ + after_mask_.size();
    }
    /// Sample i of the frame (i < size()).
    [[nodiscard]] constexpr T operator[](std::size_t i) const noexcept {
        BATDECK_ASSERT(i < size());
        return i < ringdown_ ? T{} : after_mask_[i - ringdown_];
    }
    /// The ringdown mask's length, samples (they read as 0).
    [[nodiscard]] constexpr std::size_t ringdown() const noexcept { return ringdown_; }
    /// The filter state itself: samples ringdown .. size() - 1.
    [[nodiscard]] constexpr std::span<const T> after_mask() const noexcept { return after_mask_; }

    /// A forward iterator over all size() samples, yielding values (0 inside the mask).
    class iterator {
    public:
        using iterator_category = std::forward_iterator_tag;  ///< forward only
        using value_type = T;                                 ///< the filter's number type
        using difference_type = std::ptrdiff_t;               ///< std::ptrdiff_t
        using pointer = const T*;                             ///< for iterator_traits
        using reference = T;  ///< a value: masked samples have no storage

        constexpr iterator() noexcept = default;
        /// Sample `i` of `*f`.
        constexpr iterator(const FilteredFrame* f, std::size_t i) noexcept : f_(f), i_(i) {}
        /// The sample, as operator[] reads it.
        [[nodiscard]] constexpr T operator*() const noexcept { return (*f_)[i_]; }
        /// Next sample.
        constexpr iterator& operator++() noexcept {
            ++i_;
            return *this;
        }
        /// Next sample; returns the iterator before the step.
        constexpr iterator operator++(int) noexcept {
            iterator old = *this;
            ++i_;
            return old;
        }
        friend constexpr bool operator==(const iterator&, const iterator&) = default;

    private:
        const FilteredFrame* f_ = nullptr;
        std::size_t i_ = 0;
    };
    /// Sample 0.
    [[nodiscard]] constexpr iterator begin() const noexcept { return {this, 0}; }
    /// Past the last sample.
    [[nodiscard]] constexpr iterator end() const noexcept { return {this, size()}; }

private:
    std::span<const T> after_mask_;
    std::size_t ringdown_;
};

/// A filter value in sensor LSB.
[[nodiscard]] constexpr float value_to_lsb(Mag16 v) noexcept { return from_mag16(v); }
/// A float filter value already is in LSB.
[[nodiscard]] constexpr float value_to_lsb(float v) noexcept { return v; }

/// The threshold in the filters' number type: y / 2 > t  <=>  y > floor(2 t) for Mag16.
template <class Value>
[[nodiscard]] constexpr Value threshold_as(float threshold_lsb) noexcept {
    if constexpr (std::is_same_v<Value, Mag16>) {
        return to_mag16(threshold_lsb);
    } else {
        return threshold_lsb;
    }
}

/// Detection for a crossing at `first` in `filtered` (the samples after the mask, so the
/// sample index is first + ringdown), or "no target" when first == no_crossing.
template <class Value>
[[nodiscard]] constexpr Detection
crossing_detection(std::span<const Value> filtered, std::size_t first, std::size_t ringdown,
                   Value threshold, const PipelineSettings& s) noexcept {
    // Every field from a value, in one aggregate: a default-constructed Detection is zeroed with
    // a memset call on the M4 at -Os, which costs more than the whole conversion.
    const bool hit = first != no_crossing && first < filtered.size();
    std::size_t k = 0;
    float amplitude = 0.0F;
    float refined = 0.0F;
    float distance = 0.0F;
    if (hit) {
        k = first + ringdown;
        amplitude = value_to_lsb(filtered[first]);
        refined =
            first == 0
                ? static_cast<float>(k)
                : FirstPeakRanger<Value>{threshold}.refine(k, value_to_lsb(filtered[first - 1]),
                                                           amplitude, value_to_lsb(threshold));
        distance = s.geometry.distance_m(s.refine ? refined : static_cast<float>(k));
    }
    return Detection{FrameStatus::ok, hit,      static_cast<std::uint16_t>(k),
                     refined,         distance, amplitude};
}

}  // namespace batdeck

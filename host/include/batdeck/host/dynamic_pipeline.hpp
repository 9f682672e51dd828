// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Host only: the echo pipeline with its shape chosen at run time (sample count, ringdown,
/// K_s, K_f, magnitude stage), for tools that take them from a command line or a log header.
///
/// It runs the dsp stages' own steps (`box_push`, `ema_step`), the same frame checks and the
/// same Detection assembly as the firmware `EchoPipeline` (Mag16 state); the tests require
/// bit-identical results for equal shapes. Firmware uses `EchoPipeline`, whose sizes are
/// template parameters.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "batdeck/core/detection.hpp"
#include "batdeck/core/fixed.hpp"
#include "batdeck/core/iq_sample.hpp"
#include "batdeck/dsp/box.hpp"
#include "batdeck/dsp/ema.hpp"
#include "batdeck/dsp/first_peak.hpp"
#include "batdeck/dsp/frame_checks.hpp"
#include "batdeck/dsp/magnitude.hpp"
#include "batdeck/dsp/pipeline_settings.hpp"
#include "batdeck/dsp/pipeline_shape.hpp"

namespace batdeck::host {

using batdeck::MagnitudeKind;
using batdeck::PipelineShape;

/// EchoPipeline's Mag16 chain with its PipelineShape given at run time (state in
/// std::vector). Same settings, same frame checks, same Detection for the same shape.
class DynamicEchoPipeline {
public:
    /// Largest threshold the 16-bit state can exceed, LSB.
    static constexpr float full_scale = mag16_full_scale;

    /// Throws std::invalid_argument naming the reason when `shape.validate()` refuses it
    /// (check first with validate() to avoid the exception).
    explicit DynamicEchoPipeline(PipelineShape shape = {})
        : shape_(checked(shape)), ema_divider_(shape_.ks), box_divider_(shape_.kf),
          state_(shape_.samples - shape_.ringdown, 0),
          ring_(shape_.kf, 0), ranger_{threshold_as<Mag16>(settings_.threshold)} {}

    /// Applies new settings; on error keeps the previous ones and says why.
    [[nodiscard]] ConfigStatus configure(const PipelineSettings& s) {
        const ConfigStatus status = s.validate(full_scale);
        if (status == ConfigStatus::ok) {
            settings_ = s;
            ranger_.threshold = threshold_as<Mag16>(s.threshold);
        }
        return status;
    }
    /// Changes only the threshold (LSB); bad_threshold keeps the previous one.
    [[nodiscard]] ConfigStatus set_threshold(float threshold_lsb) {
        PipelineSettings s = settings_;
        s.threshold = threshold_lsb;
        return configure(s);
    }
    /// The settings in use.
    [[nodiscard]] const PipelineSettings& settings() const { return settings_; }
    /// The shape given to the constructor.
    [[nodiscard]] const PipelineShape& shape() const { return shape_; }
    /// Samples per frame: process() accepts exactly this many.
    [[nodiscard]] std::size_t sample_count() const { return shape_.samples; }
    /// The ringdown mask, samples.
    [[nodiscard]] std::size_t ringdown_samples() const { return shape_.ringdown; }
    /// Forgets the slow-time history; the next frame seeds the filter again.
    void reset() {
        std::fill(state_.begin(), state_.end(), Mag16{0});
        seeded_ = false;
    }

    /// One I/Q frame -> Detection; a frame that fails the checks (length, all zero,
    /// saturated) is rejected with its FrameStatus before it touches the filter state.
    Detection process(std::span<const IqSample> frame) {
        if (const FrameStatus s = check_frame(frame, shape_.samples, shape_.ringdown);
            s != FrameStatus::ok) {
            return Detection::rejected(s);
        }
        switch (shape_.magnitude) {
            case MagnitudeKind::exact:
                return run([&](std::size_t i) {
                    return to_mag16(std::uint32_t{ExactMagnitude{}(frame[i])});
                });
            case MagnitudeKind::alpha_max_beta_min:
                return run([&](std::size_t i) { return to_mag16(AlphaMaxBetaMin{}(frame[i])); });
            case MagnitudeKind::sqrtf:
            case MagnitudeKind::custom: break;  // custom: refused by the constructor
        }
        return run([&](std::size_t i) { return to_mag16(SqrtfMagnitude{}(frame[i])); });
    }
    /// One frame of on-sensor amplitudes (LSB) -> Detection; a wrong length, an all-zero or an
    /// all-65535 (saturated) frame is rejected.
    Detection process(std::span<const std::uint16_t> amplitudes) {
        if (const FrameStatus s = check_frame(amplitudes, shape_.samples); s != FrameStatus::ok) {
            return Detection::rejected(s);
        }
        return run([&](std::size_t i) { return to_mag16(std::uint32_t{amplitudes[i]}); });
    }
    /// One frame of float magnitudes (LSB) -> Detection; rejected for a wrong length, a NaN,
    /// infinite or negative value (non_finite) or an all-zero frame.
    Detection process(std::span<const float> magnitudes) {
        if (const FrameStatus s = check_frame(magnitudes, shape_.samples); s != FrameStatus::ok) {
            return Detection::rejected(s);
        }
        return run([&](std::size_t i) { return to_mag16(magnitudes[i]); });
    }

    /// Filtered magnitude (LSB) of sample i after the latest frame; 0 inside the mask.
    [[nodiscard]] float filtered(std::size_t i) const {
        return i < shape_.ringdown || i >= shape_.samples ? 0.0F
                                                          : from_mag16(state_[i - shape_.ringdown]);
    }
    /// The latest filtered frame, all samples (0 inside the mask).
    [[nodiscard]] FilteredFrame<Mag16> filtered_values() const {
        return {std::span<const Mag16>(state_), shape_.ringdown};
    }
    /// The filter state itself: samples ringdown .. samples - 1.
    [[nodiscard]] std::span<const Mag16> tracked_values() const { return state_; }

private:
    static PipelineShape checked(const PipelineShape& shape) {
        if (const ShapeStatus s = shape.validate(); s != ShapeStatus::ok) {
            throw std::invalid_argument(std::string("DynamicEchoPipeline: ") + to_string(s));
        }
        return shape;
    }

    template <class Source>
    Detection run(Source&& source) {
        const std::size_t r = shape_.ringdown;
        const std::size_t kf = shape_.kf;
        const std::size_t first_computed = r >= kf - 1 ? r - (kf - 1) : 0;
        std::fill(ring_.begin(), ring_.end(), Mag16{0});
        std::size_t pos = 0;
        std::uint32_t sum = 0;
        const auto box = [&](Mag16 x) -> Mag16 {
            if (kf == 1) { return x; }
            return static_cast<Mag16>(box_divider_(box_push(std::span<Mag16>(ring_), pos, sum, x)));
        };
        for (std::size_t i = first_computed; i < r; ++i) { (void)box(source(i)); }
        std::size_t first = no_crossing;
        for (std::size_t i = r; i < shape_.samples; ++i) {
            const Mag16 b = box(source(i));
            Mag16& y = state_[i - r];
            y = seeded_ ? ema_step(y, b, ema_divider_) : b;
            if (ranger_.crosses(y) && first == no_crossing) { first = i - r; }
        }
        seeded_ = true;
        return crossing_detection<Mag16>(state_, first, r, ranger_.threshold, settings_);
    }

    PipelineShape shape_;
    RoundDivider ema_divider_;
    UnsignedRoundDivider box_divider_;
    std::vector<Mag16> state_;
    std::vector<Mag16> ring_;
    PipelineSettings settings_{};
    FirstPeakRanger<Mag16> ranger_;
    bool seeded_ = false;
};

}  // namespace batdeck::host

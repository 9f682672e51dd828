// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Host only: the echo pipeline with its shape chosen at run time (sample count, ringdown,
/// K_s, K_f, magnitude stage), for tools that take them from a command line or a log header.
///
/// It uses the same stage formulas, the same frame checks and the same Detection assembly as
/// the firmware `EchoPipeline` (Mag16 state), and the tests require bit-identical results
/// for equal shapes. Firmware uses `EchoPipeline`, whose sizes are template parameters.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "batdeck/core/detection.hpp"
#include "batdeck/core/fixed.hpp"
#include "batdeck/core/iq_sample.hpp"
#include "batdeck/dsp/first_peak.hpp"
#include "batdeck/dsp/frame_checks.hpp"
#include "batdeck/dsp/magnitude.hpp"
#include "batdeck/dsp/pipeline_settings.hpp"

namespace batdeck::host {

enum class MagnitudeKind : std::uint8_t { sqrtf, exact, alpha_max_beta_min };

struct PipelineShape {
    std::size_t samples = 340;
    std::size_t ringdown = 20;
    std::uint32_t ks = 3;
    std::uint32_t kf = 1;
    MagnitudeKind magnitude = MagnitudeKind::sqrtf;

    /// Empty when the shape is usable, else the reason.
    [[nodiscard]] std::string problem() const {
        if (samples < 2 || samples > 4096) { return "sample count must be 2..4096"; }
        if (ringdown >= samples) { return "ringdown mask must be shorter than the frame"; }
        if (!RoundDivider::supports(ks)) { return "K_s must be 1..1024 and odd or a power of two"; }
        if (kf < 1 || kf > 64 || kf > samples) {
            return "K_f must be 1..64 and at most the sample count";
        }
        return {};
    }
};

class DynamicEchoPipeline {
public:
    /// `shape` must have no problem(); an invalid one is replaced by the reference shape.
    explicit DynamicEchoPipeline(PipelineShape shape = {})
        : shape_(shape.problem().empty() ? shape : PipelineShape{}), ema_divider_(shape_.ks),
          box_divider_(shape_.kf), state_(shape_.samples - shape_.ringdown, 0),
          ring_(shape_.kf, 0) {
        settings_ = PipelineSettings{};
        threshold_ = threshold_as<Mag16>(settings_.threshold);
    }

    ConfigStatus configure(const PipelineSettings& s) {
        const ConfigStatus status = s.validate(mag16_full_scale);
        if (status == ConfigStatus::ok) {
            settings_ = s;
            threshold_ = threshold_as<Mag16>(s.threshold);
        }
        return status;
    }
    [[nodiscard]] const PipelineSettings& settings() const { return settings_; }
    [[nodiscard]] const PipelineShape& shape() const { return shape_; }
    [[nodiscard]] std::size_t sample_count() const { return shape_.samples; }
    [[nodiscard]] std::size_t ringdown_samples() const { return shape_.ringdown; }
    void reset() {
        std::fill(state_.begin(), state_.end(), Mag16{0});
        seeded_ = false;
    }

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
            case MagnitudeKind::sqrtf: break;
        }
        return run([&](std::size_t i) { return to_mag16(SqrtfMagnitude{}(frame[i])); });
    }
    Detection process(std::span<const std::uint16_t> amplitudes) {
        if (const FrameStatus s = check_frame(amplitudes, shape_.samples); s != FrameStatus::ok) {
            return Detection::rejected(s);
        }
        return run([&](std::size_t i) { return to_mag16(std::uint32_t{amplitudes[i]}); });
    }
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
    [[nodiscard]] std::span<const Mag16> filtered_values() const { return state_; }

private:
    template <class Source>
    Detection run(Source&& source) {
        const std::size_t r = shape_.ringdown;
        const std::size_t kf = shape_.kf;
        const std::size_t first_computed = r >= kf - 1 ? r - (kf - 1) : 0;
        // Fast-time box: running sum over a ring, exactly as FastTimeBox<Mag16, K_f>.
        std::fill(ring_.begin(), ring_.end(), Mag16{0});
        std::size_t pos = 0;
        std::uint32_t sum = 0;
        const auto box = [&](Mag16 x) -> Mag16 {
            if (kf == 1) { return x; }
            sum += x;
            sum -= ring_[pos];
            ring_[pos] = x;
            pos = pos + 1 == kf ? 0 : pos + 1;
            return static_cast<Mag16>(box_divider_(sum));
        };
        for (std::size_t i = first_computed; i < r; ++i) { (void)box(source(i)); }
        std::size_t first = no_crossing;
        for (std::size_t i = r; i < shape_.samples; ++i) {
            const Mag16 b = box(source(i));
            Mag16& y = state_[i - r];
            if (seeded_) {
                const std::int32_t old = y;
                y = static_cast<Mag16>(old + ema_divider_(std::int32_t{b} - old));
            } else {
                y = b;
            }
            if (first == no_crossing && y > threshold_) { first = i - r; }
        }
        seeded_ = true;
        return crossing_detection<Mag16>(state_, first, r, threshold_, settings_);
    }

    PipelineShape shape_;
    RoundDivider ema_divider_;
    UnsignedRoundDivider box_divider_;
    std::vector<Mag16> state_;
    std::vector<Mag16> ring_;
    PipelineSettings settings_{};
    Mag16 threshold_ = 0;
    bool seeded_ = false;
};

}  // namespace batdeck::host

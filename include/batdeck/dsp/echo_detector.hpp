// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// What every echo pipeline offers, as a concept: the sensing loop, the tools and the tests
/// take any pipeline that satisfies it (`EchoPipeline`, `AdaptiveEchoPipeline`, the host's
/// runtime-shaped pipeline), and each member means the same in all of them.

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <span>

#include "batdeck/core/detection.hpp"
#include "batdeck/core/iq_sample.hpp"
#include "batdeck/core/status.hpp"
#include "batdeck/dsp/pipeline_settings.hpp"
#include "batdeck/dsp/pipeline_shape.hpp"

namespace batdeck {

/// Takes frames of `Sample`: `IqSample` (SonicLib order), `std::uint16_t` on-sensor
/// amplitudes or `float` magnitudes in LSB. A frame it cannot trust is rejected with its
/// FrameStatus before it touches any state.
template <class P, class Sample>
concept EchoDetectorOf = requires(P& p, std::span<const Sample> frame) {
    { p.process(frame) } -> std::same_as<Detection>;
};

/// An echo pipeline:
///   process(frame)         I/Q, amplitudes and float magnitudes -> Detection
///   configure(settings)    applies PipelineSettings, or keeps the old ones and says why
///   set_threshold(lsb)     changes only the threshold (the geometry stays)
///   settings()             the settings in force
///   full_scale             the largest threshold the filter state can exceed (LSB)
///   shape()                frame length, ringdown mask, K_s, K_f, magnitude stage
///   sample_count(), ringdown_samples()
///   filtered(i), filtered_values()  the latest filtered frame, all sample_count() samples
///   reset()                forgets the slow-time history
template <class P>
concept EchoDetector = EchoDetectorOf<P, IqSample> && EchoDetectorOf<P, std::uint16_t> &&
    EchoDetectorOf<P, float> &&
    requires(P& p, const P& cp, const PipelineSettings& s, float threshold, std::size_t i) {
    { p.configure(s) } -> std::same_as<ConfigStatus>;
    { p.set_threshold(threshold) } -> std::same_as<ConfigStatus>;
    { cp.settings() } -> std::same_as<const PipelineSettings&>;
    { P::full_scale } -> std::convertible_to<float>;
    { cp.shape() } -> std::convertible_to<PipelineShape>;
    { cp.sample_count() } -> std::same_as<std::size_t>;
    { cp.ringdown_samples() } -> std::same_as<std::size_t>;
    { cp.filtered(i) } -> std::same_as<float>;
    { cp.filtered_values().size() } -> std::convertible_to<std::size_t>;
    cp.filtered_values()[i];
    p.reset();
};

}  // namespace batdeck

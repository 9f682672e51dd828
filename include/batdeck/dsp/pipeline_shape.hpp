// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// The shape of an echo pipeline: frame length, ringdown mask, filter lengths and magnitude
/// stage. One type for both pipelines: `EchoPipeline::shape` is a constant of it, and the
/// host's runtime pipeline is built from one, so the two cannot describe a chain differently.

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "batdeck/core/fixed.hpp"
#include "batdeck/dsp/magnitude.hpp"

namespace batdeck {

/// Which I/Q -> magnitude stage a pipeline runs (`custom`: a user-supplied stage).
enum class MagnitudeKind : std::uint8_t { sqrtf, exact, alpha_max_beta_min, custom };

/// The MagnitudeKind of a magnitude stage type (`custom` for any other type).
template <class Magnitude>
inline constexpr MagnitudeKind magnitude_kind_of =
    std::is_same_v<Magnitude, SqrtfMagnitude>    ? MagnitudeKind::sqrtf
    : std::is_same_v<Magnitude, ExactMagnitude>  ? MagnitudeKind::exact
    : std::is_same_v<Magnitude, AlphaMaxBetaMin> ? MagnitudeKind::alpha_max_beta_min
                                                 : MagnitudeKind::custom;

/// Why a shape cannot run (16-bit filter state).
enum class [[nodiscard]] ShapeStatus : std::uint8_t{
    ok,
    bad_sample_count,  ///< outside 2 .. 4096
    bad_ringdown,      ///< the mask is not shorter than the frame
    bad_slow_time,     ///< K_s outside 1 .. 1024, or neither odd nor a power of two
    bad_fast_time,     ///< K_f outside 1 .. 64, or longer than the frame
    bad_magnitude,     ///< a custom magnitude stage (no runtime equivalent), or no MagnitudeKind
};

/// The cause with the valid range, in words (a static string).
[[nodiscard]] constexpr const char* to_string(ShapeStatus s) noexcept {
    switch (s) {
        case ShapeStatus::ok: return "ok";
        case ShapeStatus::bad_sample_count: return "sample count must be 2..4096";
        case ShapeStatus::bad_ringdown: return "ringdown mask must be shorter than the frame";
        case ShapeStatus::bad_slow_time:
            // Exact rounding without a division (RoundDivider) needs these divisors.
            return "K_s must be 1..1024 and odd or a power of two";
        case ShapeStatus::bad_fast_time: return "K_f must be 1..64 and at most the sample count";
        case ShapeStatus::bad_magnitude: return "magnitude stage must be sqrtf, exact or alpha-max";
    }
    return "unknown";
}

/// Frame length, ringdown mask, filter lengths and magnitude stage of a pipeline (defaults:
/// the paper's reference chain).
struct PipelineShape {
    std::size_t samples = 340;                       ///< N, samples per frame
    std::size_t ringdown = 20;                       ///< paper_ringdown_samples
    std::uint32_t ks = 3;                            ///< slow-time EMA length (1 = off)
    std::uint32_t kf = 1;                            ///< fast-time box length (1 = off)
    MagnitudeKind magnitude = MagnitudeKind::sqrtf;  ///< the I/Q -> magnitude stage

    /// Whether a pipeline with 16-bit state can run this shape, and if not, why.
    [[nodiscard]] constexpr ShapeStatus validate() const noexcept {
        if (samples < 2 || samples > 4096) { return ShapeStatus::bad_sample_count; }
        if (ringdown >= samples) { return ShapeStatus::bad_ringdown; }
        if (!RoundDivider::supports(ks)) { return ShapeStatus::bad_slow_time; }
        if (kf < 1 || kf > 64 || kf > samples) { return ShapeStatus::bad_fast_time; }
        // custom has no runtime equivalent; any other value is no MagnitudeKind at all (a cast
        // from a number), which the runtime pipeline would otherwise run as sqrtf
        if (magnitude != MagnitudeKind::sqrtf && magnitude != MagnitudeKind::exact &&
            magnitude != MagnitudeKind::alpha_max_beta_min) {
            return ShapeStatus::bad_magnitude;
        }
        return ShapeStatus::ok;
    }

    friend constexpr bool operator==(const PipelineShape&, const PipelineShape&) = default;
};

}  // namespace batdeck

// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// The one place that chooses a kernel for the reference chain (`EchoPipeline` with Mag16 state,
/// K_f = 1): the slow-time EMA of the tracked samples and their first crossing of the threshold,
/// for I/Q frames (sqrtf magnitude) and for on-sensor amplitudes. The pipelines call these
/// functions without an `#if`; each returns the first crossing (offset into the tracked samples,
/// or `no_crossing`) or `not_run` when this machine has no kernel for the shape, and then the
/// pipeline runs its portable loop, which is the specification every kernel is tested against.
///
/// | machine                  | I/Q                                         | amplitudes           |
/// |--------------------------|---------------------------------------------|----------------------|
/// | Cortex-M4 (DSP)          | `packed::sqrtf_ema`, every frame  | `packed::amplitude_ema`, every frame |
/// | x86-64 (SSE2)            | `kernel_sse2::sqrtf_ema_best` (AVX2 at run time) | `kernel_sse2::amplitude_ema` |
/// | others, `BATDECK_NO_SIMD`| portable loop                               | portable loop        |
///
/// On the M4 the result is never `not_run`, so the compiler drops the portable loop from
/// `process()` (flash).

#include <cstddef>
#include <cstdint>

#include "batdeck/core/fixed.hpp"
#include "batdeck/core/iq_sample.hpp"
#include "batdeck/dsp/first_peak.hpp"
#include "batdeck/dsp/kernels/packed_reference.hpp"
#include "batdeck/dsp/kernels/reference_sse2.hpp"
#include "batdeck/profile/arch.hpp"

namespace batdeck::kernels {

/// Returned when no kernel ran (never a valid offset, never `no_crossing`).
inline constexpr std::size_t not_run = no_crossing - 1;

/// sqrtf |iq| -> Mag16 -> EMA of `Count` samples at `frame` (the first one after the mask) into
/// `state`, first value above `threshold`.
template <std::size_t Ks, std::size_t Count>
[[nodiscard]] inline std::size_t reference_iq(const IqSample* frame, Mag16* state, bool seeded,
                                              Mag16 threshold) noexcept {
#if defined(BATDECK_ARCH_SSE2)
    if constexpr (kernel_sse2::supports_ks<Ks>) {
        return kernel_sse2::sqrtf_ema_best<Ks, Count>(frame, state, seeded, threshold);
    }
#elif defined(BATDECK_ARCH_ARM_DSP)
    if constexpr (packed::supports_ks<Ks>) {
        const std::size_t first = packed::sqrtf_ema<Ks, Count>(frame, state, seeded, threshold);
        return first < Count ? first : no_crossing;
    }
#endif
    (void)frame;
    (void)state;
    (void)seeded;
    (void)threshold;
    return not_run;
}

/// On-sensor amplitudes -> Mag16 -> EMA of `Count` samples at `amplitudes` (the first one after
/// the mask) into `state`, first value above `threshold`.
template <std::size_t Ks, std::size_t Count>
[[nodiscard]] inline std::size_t reference_amplitudes(const std::uint16_t* amplitudes, Mag16* state,
                                                      bool seeded, Mag16 threshold) noexcept {
#if defined(BATDECK_ARCH_SSE2)
    if constexpr (kernel_sse2::supports_ks<Ks>) {
        return kernel_sse2::amplitude_ema<Ks, Count>(amplitudes, state, seeded, threshold);
    }
#elif defined(BATDECK_ARCH_ARM_DSP)
    if constexpr (packed::supports_ks<Ks>) {
        const std::size_t first =
            packed::amplitude_ema<Ks, Count>(amplitudes, state, seeded, threshold);
        return first < Count ? first : no_crossing;
    }
#endif
    (void)amplitudes;
    (void)state;
    (void)seeded;
    (void)threshold;
    return not_run;
}

}  // namespace batdeck::kernels

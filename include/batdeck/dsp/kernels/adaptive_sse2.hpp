// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// x86-64 kernel of the adaptive chain's ringdown window (SSE2, the x86-64 baseline): the
/// magnitude of each sample minus the learned template sample, |iq - t|, exactly as
/// `RingdownTemplate::residual` computes it (int32 differences, exact as floats; the squares and
/// their sum rounded to float, IEEE's correctly rounded square root), then `to_mag16` and the
/// reference kernel's EMA (`kernel_sse2::ema_first`), four samples per step.

#include <cstddef>
#include <cstdint>

#include "batdeck/core/fixed.hpp"
#include "batdeck/core/iq_sample.hpp"
#include "batdeck/dsp/kernels/reference_sse2.hpp"
#include "batdeck/profile/arch.hpp"

#if defined(BATDECK_ARCH_SSE2)
#include <emmintrin.h>

namespace batdeck::kernel_sse2 {

/// Mag16 of |iq - t| for four samples, in int32 lanes.
[[nodiscard]] inline __m128i residual_mag16_4(const IqSample* p, const IqSample* t) noexcept {
    const __m128i f = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
    const __m128i g = _mm_loadu_si128(reinterpret_cast<const __m128i*>(t));
    // Sign-extended components of samples 0, 1 (lo) and 2, 3 (hi), their differences exact.
    const __m128i dlo = _mm_sub_epi32(_mm_srai_epi32(_mm_unpacklo_epi16(f, f), 16),
                                      _mm_srai_epi32(_mm_unpacklo_epi16(g, g), 16));
    const __m128i dhi = _mm_sub_epi32(_mm_srai_epi32(_mm_unpackhi_epi16(f, f), 16),
                                      _mm_srai_epi32(_mm_unpackhi_epi16(g, g), 16));
    const __m128 flo = _mm_cvtepi32_ps(dlo);
    const __m128 fhi = _mm_cvtepi32_ps(dhi);
    const __m128 slo = _mm_mul_ps(flo, flo);
    const __m128 shi = _mm_mul_ps(fhi, fhi);
    // One component's squares of the four samples plus the other's (the sum commutes).
    const __m128 sum = _mm_add_ps(_mm_shuffle_ps(slo, shi, _MM_SHUFFLE(2, 0, 2, 0)),
                                  _mm_shuffle_ps(slo, shi, _MM_SHUFFLE(3, 1, 3, 1)));
    const __m128 m2 = _mm_mul_ps(_mm_sqrt_ps(sum), _mm_set1_ps(2.0F));
    return _mm_cvttps_epi32(_mm_min_ps(m2, _mm_set1_ps(65535.0F)));
}

/// |iq - t| -> Mag16 -> the slow-time EMA of `Count` samples (a multiple of 4) into `state` (or,
/// when `seeded` is false, the new state).
template <std::size_t Ks, std::size_t Count>
inline void residual_ema(const IqSample* frame, const IqSample* tmpl, Mag16* state,
                         bool seeded) noexcept {
    static_assert(Count % 4 == 0, "kernel_sse2::residual_ema: groups of four samples (no tail)");
    (void)ema_first<Ks, Count>(
        [frame, tmpl](std::size_t j) noexcept { return residual_mag16_4(frame + j, tmpl + j); },
        [](std::size_t) noexcept { return Mag16{0}; },  // no tail: Count % 4 == 0
        state, seeded, static_cast<Mag16>(mag16_max));
}

}  // namespace batdeck::kernel_sse2

#endif  // BATDECK_ARCH_SSE2

// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// The one place that chooses a kernel for the adaptive chain's magnitudes and slow-time EMA
/// (`AdaptiveEchoPipeline`): every sample of an I/Q frame beyond the ringdown window (sqrtf
/// magnitude) and every on-sensor amplitude, without a threshold test (the adaptive search runs
/// on the band maxima afterwards). The pipeline calls these without an `#if`.
///
/// | machine                  | I/Q                                   | amplitudes                     |
/// |--------------------------|---------------------------------------|--------------------------------|
/// | x86-64 (SSE2)            | `kernel_sse2::sqrtf_ema_best` (AVX2 at run time) | `kernel_sse2::amplitude_ema` |
/// | x86-64, ringdown window  | `kernel_sse2::residual_ema`, `kernel_sse2::template_ema` (adaptive_sse2.hpp) |  |
/// | others (Cortex-M4 too)   | `packed::sqrtf_ema_groups`, `packed::residual_ema_groups`, `packed::template_ema` | `packed::amplitude_ema_groups` |
///
/// The confirmation's band test (`band_has_candidates`): PSUBUSW on x86-64, UQSUB16 elsewhere.
/// The band maxima of the filtered frame: PMAXSW on x86-64 (`band_maxima`), elsewhere
/// `packed::band_maxima_only` (packed_bands.hpp; LDM on the M4). The noise level's sums over the band maxima
/// (`halves_sum`, `clipped_distance`): four words per step with PSUBUSW on x86-64, the packed
/// loops elsewhere.
///
/// Every kernel computes exactly what the pipeline's portable loop computes (the reference
/// chain's kernels with the threshold at full scale, which nothing exceeds).

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "batdeck/core/fixed.hpp"
#include "batdeck/core/iq_sample.hpp"
#include "batdeck/dsp/kernels/adaptive_sse2.hpp"
#include "batdeck/dsp/kernels/packed_adaptive.hpp"
#include "batdeck/dsp/kernels/packed_bands.hpp"
#include "batdeck/dsp/kernels/reference_sse2.hpp"
#include "batdeck/profile/arch.hpp"

#if defined(BATDECK_ARCH_SSE2)
#include <emmintrin.h>
#endif

namespace batdeck::kernels {

/// Magnitudes of `Count` samples (a multiple of 4) at `in` -> Mag16 -> slow-time EMA into `state`
/// (4-byte aligned), or with `Seed` the new state: sqrtf |iq| of I/Q samples, on-sensor
/// amplitudes as they are. The one dispatch of both input kinds.
template <std::size_t Ks, std::size_t Count, bool Seed, class Sample>
inline void filtered_magnitudes(const Sample* in, Mag16* state) noexcept {
    static_assert(Count % 4 == 0, "kernels: groups of four samples");
    static_assert(std::is_same_v<Sample, IqSample> || std::is_same_v<Sample, std::uint16_t>,
                  "kernels: I/Q samples or on-sensor amplitudes");
#if defined(BATDECK_ARCH_SSE2)
    if constexpr (kernel_sse2::supports_ks<Ks>) {
        if constexpr (std::is_same_v<Sample, IqSample>) {
            (void)kernel_sse2::sqrtf_ema_best<Ks, Count>(in, state, !Seed,
                                                         static_cast<Mag16>(mag16_max));
        } else {
            (void)kernel_sse2::amplitude_ema<Ks, Count>(in, state, !Seed,
                                                        static_cast<Mag16>(mag16_max));
        }
        return;
    }
#endif
    if constexpr (std::is_same_v<Sample, IqSample>) {
        packed::sqrtf_ema_groups<Ks, Count / 4, Seed>(in, state);
    } else {
        packed::amplitude_ema_groups<Ks, Count / 4, Seed>(in, state);
    }
}

/// sqrtf |iq| -> Mag16 -> slow-time EMA of `Count` samples (a multiple of 4) at `frame` into
/// `state` (4-byte aligned), or with `Seed` the new state.
template <std::size_t Ks, std::size_t Count, bool Seed = false>
inline void magnitude_ema(const IqSample* frame, Mag16* state) noexcept {
    filtered_magnitudes<Ks, Count, Seed>(frame, state);
}

/// |iq - t| (the ringdown window minus its learned template `tmpl`) -> Mag16 -> slow-time EMA
/// of `Count` samples (a multiple of 4), all buffers 4-byte aligned, or with `Seed` the new state.
template <std::size_t Ks, std::size_t Count, bool Seed = false>
inline void residual_ema(const IqSample* frame, const IqSample* tmpl, Mag16* state) noexcept {
    static_assert(Count % 4 == 0, "kernels::residual_ema: groups of four samples");
#if defined(BATDECK_ARCH_SSE2)
    if constexpr (kernel_sse2::supports_ks<Ks>) {
        kernel_sse2::residual_ema<Ks, Count>(frame, tmpl, state, !Seed);
        return;
    }
#endif
    packed::residual_ema_groups<Ks, Count / 4, Seed>(frame, tmpl, state);
}

/// The ringdown template's EMA with length `Kt` (a power of two >= 4) over `n` samples, both
/// buffers 4-byte aligned (`RingdownTemplate::learn_alternate`).
template <std::size_t Kt>
BATDECK_M4_ALWAYS_INLINE inline void template_ema(const IqSample* frame, IqSample* tmpl,
                                                  std::size_t n) noexcept {
#if defined(BATDECK_ARCH_SSE2)
    const std::size_t done = kernel_sse2::template_ema<Kt>(frame, tmpl, n);
    if (done < n) { packed::template_ema<Kt>(frame + done, tmpl + done, n - done); }
#else
    packed::template_ema<Kt>(frame, tmpl, n);
#endif
}

/// The sum of both halves of each of `n` words (`RobustNoiseLevel`'s mean of the band maxima).
[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline std::uint32_t halves_sum(const std::uint32_t* w,
                                                                       std::size_t n) noexcept {
#if defined(BATDECK_ARCH_SSE2)
    std::uint32_t sum = 0;
    const std::size_t done = kernel_sse2::halves_sum(w, n, sum);
    return sum + packed::halves_sum(w + done, n - done);
#else
    return packed::halves_sum(w, n);
#endif
}

/// min(v, clip) and |min(v, clip) - m| summed over both halves of `n` words (`RobustNoiseLevel`'s
/// clipped mean and spread); `cc`, `mm`: clip and m in both halves.
BATDECK_M4_ALWAYS_INLINE inline void clipped_distance(const std::uint32_t* w, std::size_t n,
                                                      std::uint32_t cc, std::uint32_t mm,
                                                      std::uint32_t& clipped,
                                                      std::uint32_t& distance) noexcept {
#if defined(BATDECK_ARCH_SSE2)
    const std::size_t done = kernel_sse2::clipped_distance(w, n, cc, mm, clipped, distance);
    packed::clipped_distance(w + done, n - done, cc, mm, clipped, distance);
#else
    packed::clipped_distance(w, n, cc, mm, clipped, distance);
#endif
}

/// On-sensor amplitudes -> Mag16 -> slow-time EMA of `Count` samples (a multiple of 4), both
/// buffers 4-byte aligned, or with `Seed` the new state.
template <std::size_t Ks, std::size_t Count, bool Seed = false>
inline void amplitude_ema(const std::uint16_t* amplitudes, Mag16* state) noexcept {
    filtered_magnitudes<Ks, Count, Seed>(amplitudes, state);
}

/// True when some value of the band y[0 .. 7] lies above `t` (<= 65535) together with the
/// value four samples on (y[0 .. 11] are read; `y` 4-byte aligned): the adaptive confirmation's
/// packed band test. PSUBUSW on eight halves on x86-64, `packed::band_has_candidates` elsewhere.
[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline bool band_has_candidates(const Mag16* y,
                                                                       std::uint32_t t) noexcept {
#if defined(BATDECK_ARCH_SSE2)
    const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(y));
    const __m128i c = _mm_loadu_si128(reinterpret_cast<const __m128i*>(y + 4));
    const __m128i low = _mm_sub_epi16(a, _mm_subs_epu16(a, c));  // min(y[i], y[i + 4])
    const __m128i over = _mm_subs_epu16(low, _mm_set1_epi16(static_cast<short>(t)));
    return _mm_movemask_epi8(_mm_cmpeq_epi16(over, _mm_setzero_si128())) != 0xFFFF;
#else
    return packed::band_has_candidates(y, t);
#endif
}

/// Every B = 8-sample band's maximum of the N values at `y` into `maxima` (band 2k in the low half
/// of word k, 2k + 1 in the high half; a last band of four values; the padding band 0), as
/// BandPeakTracker::prefilter writes them. Returns false when this machine has no such kernel.
template <std::size_t N>
inline bool band_maxima(const Mag16* y, std::uint32_t* maxima) noexcept {
    static_assert(N % 8 == 0 || N % 8 == 4, "kernels::band_maxima: whole bands or a half band");
#if defined(BATDECK_ARCH_SSE2)
    constexpr std::size_t whole = N / 8;
    // Unsigned maxima with the signed PMAXSW: flip the sign bit before and after.
    const __m128i flip = _mm_set1_epi16(static_cast<short>(0x8000));
    const auto fold = [](__m128i m) noexcept {
        m = _mm_max_epi16(m, _mm_shuffle_epi32(m, _MM_SHUFFLE(1, 0, 3, 2)));
        m = _mm_max_epi16(m, _mm_shuffle_epi32(m, _MM_SHUFFLE(2, 3, 0, 1)));
        m = _mm_max_epi16(m, _mm_shufflelo_epi16(m, _MM_SHUFFLE(2, 3, 0, 1)));
        return (static_cast<std::uint32_t>(_mm_cvtsi128_si32(m)) & 0xFFFFU) ^ 0x8000U;
    };
    constexpr std::size_t bands = whole + (N % 8 != 0 ? 1 : 0);
    for (std::size_t k = 0; k < (bands + 1) / 2; ++k) { maxima[k] = 0; }
    for (std::size_t b = 0; b < whole; ++b) {
        const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(y + 8 * b));
        maxima[b / 2] |= fold(_mm_xor_si128(v, flip)) << (16U * (b % 2));
    }
    if constexpr (N % 8 != 0) {  // four values: the other four lanes hold the smallest value
        const __m128i v = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(y + 8 * whole));
        const __m128i x = _mm_unpacklo_epi64(_mm_xor_si128(v, flip), flip);
        maxima[whole / 2] |= fold(x) << (16U * (whole % 2));
    }
    return true;
#else
    if constexpr ((N / 8) % 2 == 0) {  // whole pairs, then perhaps a last band of four values
        packed::band_maxima_only(y, maxima, (N / 8) / 2, N % 8 != 0);
        return true;
    } else {
        (void)y;
        (void)maxima;
        return false;
    }
#endif
}

}  // namespace batdeck::kernels

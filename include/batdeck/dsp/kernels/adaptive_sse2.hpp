// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// x86-64 kernel of the adaptive chain's ringdown window (SSE2, the x86-64 baseline): the
/// magnitude of each sample minus the learned template sample, |iq - t|, exactly as
/// `RingdownTemplate::residual` computes it (the difference saturated to int16, then the |iq|
/// magnitude: exact square sum, IEEE's correctly rounded square root), then `to_mag16` and the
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

/// Mag16 of |iq - t| for four samples, in int32 lanes: PSUBSW (the saturated difference, as
/// QSUB16), then the |iq| magnitude.
[[nodiscard]] inline __m128i residual_mag16_4(const IqSample* p, const IqSample* t) noexcept {
    const __m128i f = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
    const __m128i g = _mm_loadu_si128(reinterpret_cast<const __m128i*>(t));
    return mag16_4(_mm_subs_epi16(f, g));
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

/// The ringdown template's EMA, t += round_div<K_t>(x - t) on both components of `n` samples,
/// four samples per step in int32 lanes: round_div<K_t>(d) = floor((d + K_t / 2) / K_t) is an
/// arithmetic shift, exactly what `packed::template_ema` computes with its halving adds. Returns
/// the samples done (a multiple of 4); the caller finishes the rest.
template <std::size_t Kt>
[[nodiscard]] inline std::size_t template_ema(const IqSample* frame, IqSample* tmpl,
                                              std::size_t n) noexcept {
    constexpr int shift = static_cast<int>(detail::log2_exact(static_cast<std::uint32_t>(Kt)));
    const __m128i half = _mm_set1_epi32(static_cast<int>(Kt / 2));
    const auto step = [half](__m128i x, __m128i t) noexcept {  // sign-extended int32 lanes
        return _mm_add_epi32(t, _mm_srai_epi32(_mm_add_epi32(_mm_sub_epi32(x, t), half), shift));
    };
    std::size_t k = 0;
    for (; k + 4 <= n; k += 4) {
        const __m128i f = _mm_loadu_si128(reinterpret_cast<const __m128i*>(frame + k));
        const __m128i g = _mm_loadu_si128(reinterpret_cast<const __m128i*>(tmpl + k));
        const __m128i lo = step(_mm_srai_epi32(_mm_unpacklo_epi16(f, f), 16),
                                _mm_srai_epi32(_mm_unpacklo_epi16(g, g), 16));
        const __m128i hi = step(_mm_srai_epi32(_mm_unpackhi_epi16(f, f), 16),
                                _mm_srai_epi32(_mm_unpackhi_epi16(g, g), 16));
        // the new values lie between t and x: they fit int16, the pack never saturates
        _mm_storeu_si128(reinterpret_cast<__m128i*>(tmpl + k), _mm_packs_epi32(lo, hi));
    }
    return k;
}

/// Both halves of each 32-bit lane, as unsigned 16-bit values, added into int32 lanes.
[[nodiscard]] inline __m128i add_halves(__m128i acc, __m128i v) noexcept {
    const __m128i zero = _mm_setzero_si128();
    return _mm_add_epi32(acc,
                         _mm_add_epi32(_mm_unpacklo_epi16(v, zero), _mm_unpackhi_epi16(v, zero)));
}

/// The four int32 lanes' sum.
[[nodiscard]] inline std::uint32_t lanes_sum(__m128i v) noexcept {
    v = _mm_add_epi32(v, _mm_shuffle_epi32(v, _MM_SHUFFLE(1, 0, 3, 2)));
    v = _mm_add_epi32(v, _mm_shuffle_epi32(v, _MM_SHUFFLE(2, 3, 0, 1)));
    return static_cast<std::uint32_t>(_mm_cvtsi128_si32(v));
}

/// `packed::halves_sum` on four words per step; returns the words done (a multiple of 4).
[[nodiscard]] inline std::size_t halves_sum(const std::uint32_t* w, std::size_t n,
                                            std::uint32_t& sum) noexcept {
    __m128i acc = _mm_setzero_si128();
    std::size_t k = 0;
    for (; k + 4 <= n; k += 4) {
        acc = add_halves(acc, _mm_loadu_si128(reinterpret_cast<const __m128i*>(w + k)));
    }
    sum += lanes_sum(acc);
    return k;
}

/// `packed::clipped_distance` on four words per step (PSUBUSW is UQSUB16 on eight halves);
/// returns the words done (a multiple of 4).
[[nodiscard]] inline std::size_t clipped_distance(const std::uint32_t* w, std::size_t n,
                                                  std::uint32_t cc, std::uint32_t mm,
                                                  std::uint32_t& clipped,
                                                  std::uint32_t& distance) noexcept {
    const __m128i c4 = _mm_set1_epi32(static_cast<int>(cc));
    const __m128i m4 = _mm_set1_epi32(static_cast<int>(mm));
    __m128i csum = _mm_setzero_si128();
    __m128i dsum = _mm_setzero_si128();
    std::size_t k = 0;
    for (; k + 4 <= n; k += 4) {
        const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(w + k));
        const __m128i c = _mm_sub_epi16(v, _mm_subs_epu16(v, c4));
        csum = add_halves(csum, c);
        dsum = add_halves(dsum, _mm_or_si128(_mm_subs_epu16(c, m4), _mm_subs_epu16(m4, c)));
    }
    clipped += lanes_sum(csum);
    distance += lanes_sum(dsum);
    return k;
}

}  // namespace batdeck::kernel_sse2

#endif  // BATDECK_ARCH_SSE2

// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// x86-64 kernels of the reference chain (sqrtf magnitude or on-sensor amplitude -> Mag16 ->
/// slow-time EMA -> first crossing), four samples per step with SSE2 (the x86-64 baseline, so no
/// special flags).
///
/// It computes exactly what the portable loop computes; the tests compare the two on every
/// difference d = x - y and on random frames:
/// - PMADDWD forms q² + i² of a pair in one step (CMSIS-DSP's SMUAD trick); the only sum that
///   overflows int32 is 2^31 (both components -32768), and it converts to -2^31 as a float,
///   so clearing the sign bit gives the exact float of the unsigned sum;
/// - SQRTPS is IEEE-754's correctly rounded square root, like VSQRT on the M4;
/// - round(d / K_s) for odd K_s: d * fl(1/K_s) is within 2^-9 of d / K_s for |d| < 2^16, and
///   d / K_s lies at least 1/(2 K_s) from a rounding boundary, so rounding to nearest with
///   CVTPS2DQ gives the exact value (assuming the default round-to-nearest mode of MXCSR);
///   powers of two use an add and an arithmetic shift, exactly as the portable code.

#include <cstddef>
#include <cstdint>

#include "batdeck/core/fixed.hpp"
#include "batdeck/core/iq_sample.hpp"
#include "batdeck/profile/arch.hpp"

#if defined(BATDECK_ARCH_SSE2)
#include <emmintrin.h>
#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace batdeck::kernel_sse2 {

template <std::size_t Ks>
inline constexpr bool supports_ks = Ks >= 1 && Ks <= 255 &&
                                    ((Ks % 2) == 1 ||
                                     detail::is_power_of_two(static_cast<std::uint32_t>(Ks)));

/// round(d / Ks) on four int32 lanes, |d| <= 65535; equals `round_div<Ks>`.
template <std::size_t Ks>
[[nodiscard]] inline __m128i round_div4(__m128i d) noexcept {
    if constexpr (Ks == 1) {
        return d;
    } else if constexpr (detail::is_power_of_two(static_cast<std::uint32_t>(Ks))) {
        constexpr int s = static_cast<int>(detail::log2_exact(static_cast<std::uint32_t>(Ks)));
        return _mm_srai_epi32(_mm_add_epi32(d, _mm_set1_epi32(static_cast<int>(Ks / 2))), s);
    } else {
        const __m128 inv = _mm_set1_ps(1.0F / static_cast<float>(Ks));
        return _mm_cvtps_epi32(_mm_mul_ps(_mm_cvtepi32_ps(d), inv));
    }
}

/// Mag16 magnitudes of four I/Q pairs held in `w`, in int32 lanes:
/// min(trunc(2 sqrtf(q² + i²)), 65535).
[[nodiscard]] inline __m128i mag16_4(__m128i w) noexcept {
    const __m128i sum = _mm_madd_epi16(w, w);
    const __m128 sign_clear = _mm_castsi128_ps(_mm_set1_epi32(0x7FFFFFFF));
    const __m128 f = _mm_and_ps(_mm_cvtepi32_ps(sum), sign_clear);
    const __m128 m2 = _mm_mul_ps(_mm_sqrt_ps(f), _mm_set1_ps(2.0F));
    return _mm_cvttps_epi32(_mm_min_ps(m2, _mm_set1_ps(65535.0F)));
}

/// The same for the four I/Q pairs at `p`.
[[nodiscard]] inline __m128i mag16_4(const IqSample* p) noexcept {
    return mag16_4(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
}

/// Four int32 lanes in 0 .. 65535 -> four uint16 in the low 64 bits.
[[nodiscard]] inline __m128i pack_u16(__m128i v) noexcept {
    const __m128i biased = _mm_sub_epi32(v, _mm_set1_epi32(32768));
    return _mm_xor_si128(_mm_packs_epi32(biased, biased), _mm_set1_epi16(-32768));
}

/// The EMA and the first-crossing test over `Count` samples, four per step, of the Mag16 values
/// `mag4(j)` (samples j .. j + 3 in int32 lanes) and, for the tail, `mag1(j)`. Updates (or seeds)
/// `state`, returns the offset of the first value above `threshold`, or `no_crossing`.
template <std::size_t Ks, std::size_t Count, class Mag4, class Mag1>
inline std::size_t ema_first(Mag4&& mag4, Mag1&& mag1, Mag16* state, bool seeded,
                             Mag16 threshold) noexcept {
    constexpr std::size_t none = static_cast<std::size_t>(-1);
    std::size_t first = none;
    const __m128i thr = _mm_set1_epi32(threshold);
    constexpr std::size_t body = Count - Count % 4;
    // Counted in blocks, not `j += 4`: GCC 12 otherwise warns about an impossible overflow
    // (-Waggressive-loop-optimizations) when the frame's array bound is known.
    for (std::size_t block = 0; block < body / 4; ++block) {
        const std::size_t j = 4 * block;
        const __m128i x = mag4(j);
        __m128i y = x;
        if (seeded) {
            const __m128i s = _mm_unpacklo_epi16(
                _mm_loadl_epi64(reinterpret_cast<const __m128i*>(state + j)), _mm_setzero_si128());
            y = _mm_add_epi32(s, round_div4<Ks>(_mm_sub_epi32(x, s)));
        }
        _mm_storel_epi64(reinterpret_cast<__m128i*>(state + j), pack_u16(y));
        if (first == none) {
            const int mask = _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpgt_epi32(y, thr)));
            if (mask != 0) {
                first = j + static_cast<std::size_t>(__builtin_ctz(static_cast<unsigned>(mask)));
            }
        }
    }
    for (std::size_t j = body; j < Count; ++j) {  // tail: the portable formulas
        const Mag16 x = mag1(j);
        Mag16 y = x;
        if (seeded) {
            const std::int32_t s = state[j];
            y = static_cast<Mag16>(s +
                                   round_div<static_cast<std::uint32_t>(Ks)>(std::int32_t{x} - s));
        }
        state[j] = y;
        if (first == none && y > threshold) { first = j; }
    }
    return first;
}

/// Runs the chain over `Count` I/Q samples starting at the first sample after the mask.
/// Updates (or seeds) `state`, returns the offset of the first value above `threshold`,
/// or `no_crossing` (size_t(-1)).
template <std::size_t Ks, std::size_t Count>
inline std::size_t sqrtf_ema(const IqSample* frame, Mag16* state, bool seeded,
                             Mag16 threshold) noexcept {
    return ema_first<Ks, Count>(
        [frame](std::size_t j) noexcept { return mag16_4(frame + j); },
        [frame](std::size_t j) noexcept {
            return to_mag16(arch::sqrt_f32(static_cast<float>(squared_magnitude(frame[j]))));
        },
        state, seeded, threshold);
}

/// The chain on `Count` on-sensor amplitudes: PADDUSW a + a (saturated at 65535) is `to_mag16`
/// of an integer amplitude, then the EMA and the test as for I/Q.
template <std::size_t Ks, std::size_t Count>
inline std::size_t amplitude_ema(const std::uint16_t* amplitudes, Mag16* state, bool seeded,
                                 Mag16 threshold) noexcept {
    return ema_first<Ks, Count>(
        [amplitudes](std::size_t j) noexcept {
            const __m128i a = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(amplitudes + j));
            return _mm_unpacklo_epi16(_mm_adds_epu16(a, a), _mm_setzero_si128());
        },
        [amplitudes](std::size_t j) noexcept { return to_mag16(std::uint32_t{amplitudes[j]}); },
        state, seeded, threshold);
}

#if (defined(__GNUC__) || defined(__clang__)) && defined(__x86_64__) && !defined(BATDECK_NO_AVX2)
#define BATDECK_HAS_AVX2_KERNEL 1
/// The same chain eight samples per step, for CPUs with AVX2 (chosen at run time: the
/// library is built for the x86-64 baseline). Identical results: the same IEEE operations
/// on wider registers; FMA is not enabled for this code, so nothing is contracted.
template <std::size_t Ks, std::size_t Count>
__attribute__((target("avx2"))) inline std::size_t
sqrtf_ema_avx2(const IqSample* frame, Mag16* state, bool seeded, Mag16 threshold) noexcept {
    constexpr std::size_t none = static_cast<std::size_t>(-1);
    std::size_t first = none;
    const __m256i thr = _mm256_set1_epi32(threshold);
    const __m256 sign_clear = _mm256_castsi256_ps(_mm256_set1_epi32(0x7FFFFFFF));
    const __m256 two = _mm256_set1_ps(2.0F);
    const __m256 top = _mm256_set1_ps(65535.0F);
    constexpr std::size_t body = Count - Count % 8;
    for (std::size_t block = 0; block < body / 8; ++block) {
        const std::size_t j = 8 * block;
        const __m256i w = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(frame + j));
        const __m256i sum = _mm256_madd_epi16(w, w);
        const __m256 f = _mm256_and_ps(_mm256_cvtepi32_ps(sum), sign_clear);
        const __m256i x =
            _mm256_cvttps_epi32(_mm256_min_ps(_mm256_mul_ps(_mm256_sqrt_ps(f), two), top));
        __m256i y = x;
        if (seeded) {
            const __m256i s =
                _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(state + j)));
            const __m256i d = _mm256_sub_epi32(x, s);
            __m256i q;
            if constexpr (Ks == 1) {
                q = d;
            } else if constexpr (detail::is_power_of_two(static_cast<std::uint32_t>(Ks))) {
                constexpr int sh =
                    static_cast<int>(detail::log2_exact(static_cast<std::uint32_t>(Ks)));
                q = _mm256_srai_epi32(
                    _mm256_add_epi32(d, _mm256_set1_epi32(static_cast<int>(Ks / 2))), sh);
            } else {
                q = _mm256_cvtps_epi32(_mm256_mul_ps(
                    _mm256_cvtepi32_ps(d), _mm256_set1_ps(1.0F / static_cast<float>(Ks))));
            }
            y = _mm256_add_epi32(s, q);
        }
        const __m256i packed = _mm256_permute4x64_epi64(_mm256_packus_epi32(y, y), 0x08);
        _mm_storeu_si128(reinterpret_cast<__m128i*>(state + j), _mm256_castsi256_si128(packed));
        if (first == none) {
            const int mask = _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpgt_epi32(y, thr)));
            if (mask != 0) {
                first = j + static_cast<std::size_t>(__builtin_ctz(static_cast<unsigned>(mask)));
            }
        }
    }
    if constexpr (body < Count) {
        const std::size_t rest =
            sqrtf_ema<Ks, Count - body>(frame + body, state + body, seeded, threshold);
        if (first == none && rest != none) { first = body + rest; }
    }
    return first;
}

[[nodiscard]] inline bool cpu_has_avx2() noexcept { return __builtin_cpu_supports("avx2") != 0; }
#endif

/// The fastest kernel this CPU runs; all give identical results.
template <std::size_t Ks, std::size_t Count>
inline std::size_t sqrtf_ema_best(const IqSample* frame, Mag16* state, bool seeded,
                                  Mag16 threshold) noexcept {
#if defined(BATDECK_HAS_AVX2_KERNEL)
    if (cpu_has_avx2()) { return sqrtf_ema_avx2<Ks, Count>(frame, state, seeded, threshold); }
#endif
    return sqrtf_ema<Ks, Count>(frame, state, seeded, threshold);
}

}  // namespace batdeck::kernel_sse2

#endif  // BATDECK_ARCH_SSE2

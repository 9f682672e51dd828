// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Cortex-M4F kernels of `BandPeakTracker` (dsp/noise_floor.hpp) and of the adaptive pipeline's
/// first-peak prefilter: every band's maximum with the set of pairs of bands above their
/// thresholds, and the band peaks and thresholds on pairs of bands (with the steps of the
/// every-frame update or of the alternating one of the steady state), on packed halfwords.
/// Each computes exactly what the portable code of its stage computes; the golden image checks
/// the assembly under QEMU.

#include <cstddef>
#include <cstdint>

#include "batdeck/core/fixed.hpp"
#include "batdeck/dsp/kernels/packed.hpp"
#include "batdeck/dsp/kernels/packed_reference.hpp"
#include "batdeck/profile/cortex_m4.hpp"

namespace batdeck::packed {

/// The threshold rule of `BandPeakTracker` (PeakThresholdRule) with its halfword values in both
/// halves, as `band_pairs` uses them.
struct BandRule {
    std::uint32_t margin_q8;      ///< Q8 margin over the peak (at most 64 x 256)
    std::uint32_t min2;           ///< lowest threshold, both halves
    std::uint32_t fixed2;         ///< threshold of a band with too few frames, both halves
    std::uint32_t floor_frames2;  ///< frames before a band is trusted, both halves
};

/// True when `band_maxima` and `band_pairs` take bands of B values: B = 8.
template <std::size_t B>
inline constexpr bool supports_band_pairs = B == 8;

namespace kdetail {

/// The maxima of bands 2k (low half) and 2k + 1 (high half) of the 16 values at y: UMAX16 over
/// the words of each band, then PKHBT/PKHTB and one more.
[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline std::uint32_t pair_max(const Mag16* y) noexcept {
    const std::uint32_t a = m4::umax16(m4::umax16(load_u32(y), load_u32(y + 2)),
                                       m4::umax16(load_u32(y + 4), load_u32(y + 6)));
    const std::uint32_t b = m4::umax16(m4::umax16(load_u32(y + 8), load_u32(y + 10)),
                                       m4::umax16(load_u32(y + 12), load_u32(y + 14)));
    return m4::umax16((a & 0xFFFFU) | (b << 16U), (a >> 16U) | (b & 0xFFFF0000U));
}

/// The maximum of the four values at y, in the low half.
[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline std::uint32_t half_max(const Mag16* y) noexcept {
    const std::uint32_t m = m4::umax16(load_u32(y), load_u32(y + 2));
    return (m & 0xFFFFU) > (m >> 16U) ? (m & 0xFFFFU) : (m >> 16U);
}

/// round_div<4>(d) and round_div<32>(d) of d = hi - p for both halves, from h = floor(d / 2)
/// (UHSUB16): floor((h + 1) / 2) = floor((d + 2) / 4), and four halvings with the biases -2, -1,
/// +1, +1 (SHSUB16, SHSUB16, SHADD16, SHADD16: floor((h - 2 - 2 + 4 + 8) / 16)) =
/// floor((d + 16) / 32); the step is the first where hi > p, the second elsewhere.
[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline std::uint32_t peak_step(std::uint32_t hi,
                                                                      std::uint32_t p) noexcept {
    constexpr std::uint32_t one = 0x00010001U;
    constexpr std::uint32_t two = 0x00020002U;
    const std::uint32_t h = m4::uhsub16(hi, p);
    const std::uint32_t rise = m4::shadd16(h, one);
    const std::uint32_t fall =
        m4::shadd16(m4::shadd16(m4::shsub16(m4::shsub16(h, two), one), one), one);
    return m4::sadd16(p, m4::select_ge16(p, hi, fall, rise));
}

/// The step of the alternating band update (each band every second measurement): round_div<2>(d)
/// and round_div<16>(d) of d = hi - p for both halves, from h = floor(d / 2) (UHSUB16): the rise
/// gives p + ceil(d / 2) = hi - h (USUB16), the fall three halvings with the biases -2, +1, +1
/// (floor((h - 2 + 2 + 4) / 8) = floor((d + 8) / 16)) added to p.
[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline std::uint32_t
peak_step_alternate(std::uint32_t hi, std::uint32_t p) noexcept {
    constexpr std::uint32_t one = 0x00010001U;
    constexpr std::uint32_t two = 0x00020002U;
    const std::uint32_t h = m4::uhsub16(hi, p);
    // hi - h per halfword, wrapping (USUB16 in the kernel's assembly)
    const std::uint32_t rise = ((hi - h) & 0xFFFFU) | (((hi >> 16U) - (h >> 16U)) << 16U);
    const std::uint32_t fall =
        m4::sadd16(p, m4::shadd16(m4::shadd16(m4::shsub16(h, two), one), one));
    return m4::select_ge16(p, hi, fall, rise);
}

/// The thresholds of a pair of bands with the peaks p and frame counts `frames` (both halves).
[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline std::uint32_t
pair_threshold(std::uint32_t p, std::uint32_t frames, const BandRule& r) noexcept {
    const std::uint32_t t0 =
        m4::usat<16>(static_cast<std::int32_t>(((p & 0xFFFFU) * r.margin_q8) >> 8U));
    const std::uint32_t t1 =
        m4::usat<16>(static_cast<std::int32_t>(((p >> 16U) * r.margin_q8) >> 8U));
    const std::uint32_t t = m4::umax16(t0 | (t1 << 16U), r.min2);
    return m4::select_ge16(frames, r.floor_frames2, t, r.fixed2);
}

}  // namespace kdetail

/// The first step of the adaptive first-peak search and of the band update: every band's maximum
/// of the N values at y (B = 8; `pairs` pairs of bands, then with `half` a last band of four
/// values) into maxima[k] (band 2k low, 2k + 1 high), and the set of pairs (bit k) in which a
/// band's maximum lies above its threshold (thr: one halfword per band, 4-byte aligned). A
/// sample at or below its band's threshold cannot be the first peak, so only these pairs need the
/// exact rule. At most 32 pairs (the flag is a CMP and an ADC: no branch).
BATDECK_M4_ALWAYS_INLINE inline std::uint32_t band_maxima(const Mag16* y, const Mag16* thr,
                                                          std::uint32_t* maxima, std::size_t pairs,
                                                          bool half) noexcept {
    const Mag16* v = kdetail::assume_aligned4(y);
    const Mag16* q = kdetail::assume_aligned4(thr);
#if defined(BATDECK_M4_ASM)
    std::uint32_t w0;
    std::uint32_t w1;
    std::uint32_t w2;
    std::uint32_t w3;
    std::uint32_t w4;
    std::uint32_t flags = 0;
    std::uint32_t n = pairs + (half ? 1U : 0U);
    std::uint32_t* out = maxima;
    const std::uint32_t last = half ? 1U : 0U;  // a local: addressed from sp, no register
    __asm__ volatile(
        "add     lr, %[y], %[n], lsl #5\n\t"  // 32 bytes per pair (a half band counts as one)
        "ldr     %[w0], %[last]\n\t"
        "cmp     %[w0], #0\n\t"
        "it      ne\n\t"
        "subne   lr, lr, #32\n\t"  // the pairs end one pair earlier
        "cmp     %[y], lr\n\t"
        "beq     2f\n\t"
        "1:\n\t"
        "ldrd    %[w0], %[w1], [%[y]], #8\n\t"
        "ldrd    %[w2], %[w3], [%[y]], #8\n\t"
        "usub16  %[w4], %[w0], %[w1]\n\t"
        "sel     %[w0], %[w0], %[w1]\n\t"
        "usub16  %[w4], %[w2], %[w3]\n\t"
        "sel     %[w2], %[w2], %[w3]\n\t"
        "usub16  %[w4], %[w0], %[w2]\n\t"
        "sel     %[w0], %[w0], %[w2]\n\t"
        "ldrd    %[w1], %[w2], [%[y]], #8\n\t"
        "usub16  %[w3], %[w1], %[w2]\n\t"
        "sel     %[w1], %[w1], %[w2]\n\t"
        "ldrd    %[w2], %[w3], [%[y]], #8\n\t"
        "usub16  %[w4], %[w2], %[w3]\n\t"
        "sel     %[w2], %[w2], %[w3]\n\t"
        "usub16  %[w4], %[w1], %[w2]\n\t"
        "sel     %[w1], %[w1], %[w2]\n\t"
        "pkhbt   %[w2], %[w0], %[w1], lsl #16\n\t"
        "pkhtb   %[w3], %[w1], %[w0], asr #16\n\t"
        "usub16  %[w4], %[w2], %[w3]\n\t"
        "sel     %[w0], %[w2], %[w3]\n\t"
        "str     %[w0], [%[out]], #4\n\t"
        "ldr     %[w1], [%[q]], #4\n\t"  // the pair's thresholds
        "uqsub16 %[w0], %[w0], %[w1]\n\t"
        "cmp     %[w0], #1\n\t"            // C: a maximum above its threshold
        "adc     %[fl], %[fl], %[fl]\n\t"  // flags = flags << 1 | C
        "cmp     %[y], lr\n\t"
        "bne     1b\n\t"
        "2:\n\t"
        "ldr     %[w0], %[last]\n\t"
        "cmp     %[w0], #0\n\t"
        "beq     3f\n\t"
        "ldrd    %[w0], %[w1], [%[y]]\n\t"  // the last band: four values
        "usub16  %[w4], %[w0], %[w1]\n\t"
        "sel     %[w0], %[w0], %[w1]\n\t"
        "uxth    %[w2], %[w0]\n\t"
        "cmp     %[w2], %[w0], lsr #16\n\t"
        "it      lo\n\t"
        "lsrlo   %[w2], %[w0], #16\n\t"
        "str     %[w2], [%[out]]\n\t"
        "ldrh    %[w1], [%[q]]\n\t"
        "uqsub16 %[w0], %[w2], %[w1]\n\t"
        "cmp     %[w0], #1\n\t"
        "adc     %[fl], %[fl], %[fl]\n\t"
        "3:\n\t"
        "rbit    %[fl], %[fl]\n\t"  // pair 0 in bit 0
        "rsb     %[w0], %[n], #32\n\t"
        "lsr     %[fl], %[fl], %[w0]\n\t"
        : [w0] "=&r"(w0), [w1] "=&r"(w1), [w2] "=&r"(w2), [w3] "=&r"(w3), [w4] "=&r"(w4),
          [y] "+r"(v), [q] "+r"(q), [out] "+r"(out), [fl] "+r"(flags)
        : [n] "r"(n), [last] "m"(last)
        : "lr", "cc", "memory");
    return flags;
#else
    std::uint32_t flags = 0;
    for (std::size_t k = 0; k < pairs; ++k) {
        maxima[k] = kdetail::pair_max(v + 16 * k);
        if (m4::uqsub16(maxima[k], kdetail::load_u32(q + 2 * k)) != 0U) {
            flags |= std::uint32_t{1} << k;
        }
    }
    if (half) {
        maxima[pairs] = kdetail::half_max(v + 16 * pairs);
        if (maxima[pairs] > q[2 * pairs]) { flags |= std::uint32_t{1} << pairs; }
    }
    return flags;
#endif
}

/// `band_maxima` without the thresholds (the adaptive search tests them itself): the maxima of
/// `pairs` pairs of bands of the values at y (4-byte aligned) into maxima[k], and with `half` a
/// last band of four values (high half 0). On the M4 one LDM brings a pair's sixteen values.
BATDECK_M4_ALWAYS_INLINE inline void band_maxima_only(const Mag16* y, std::uint32_t* maxima,
                                                      std::size_t pairs, bool half) noexcept {
    const Mag16* v = kdetail::assume_aligned4(y);
    std::uint32_t* out = maxima;
#if defined(BATDECK_M4_ASM)
    if (pairs != 0) {
        // The sixteen values in r4-r11 (LDM needs them in ascending order: fixed registers, r7
        // saved by hand as in the amplitude kernel), the operands in r0-r2, LR the scratch.
        register const Mag16* ry __asm__("r0") = v;
        register std::uint32_t* rout __asm__("r1") = out;
        register const Mag16* rend __asm__("r2") = v + 16 * pairs;
        __asm__ volatile("push    {r7}\n"
                         "1:\n\t"
                         "ldmia   %[y]!, {r4-r11}\n\t"
                         "usub16  lr, r4, r5\n\t"
                         "sel     r4, r4, r5\n\t"
                         "usub16  lr, r6, r7\n\t"
                         "sel     r6, r6, r7\n\t"
                         "usub16  lr, r4, r6\n\t"
                         "sel     r4, r4, r6\n\t"  // band 2k, per half
                         "usub16  lr, r8, r9\n\t"
                         "sel     r8, r8, r9\n\t"
                         "usub16  lr, r10, r11\n\t"
                         "sel     r10, r10, r11\n\t"
                         "usub16  lr, r8, r10\n\t"
                         "sel     r8, r8, r10\n\t"  // band 2k + 1, per half
                         "pkhbt   r5, r4, r8, lsl #16\n\t"
                         "pkhtb   r6, r8, r4, asr #16\n\t"
                         "usub16  lr, r5, r6\n\t"
                         "sel     r5, r5, r6\n\t"
                         "str     r5, [%[out]], #4\n\t"
                         "cmp     %[y], %[end]\n\t"
                         "bne     1b\n\t"
                         "pop     {r7}"
                         : [y] "+r"(ry), [out] "+r"(rout)
                         : [end] "r"(rend)
                         : "r4", "r5", "r6", "r8", "r9", "r10", "r11", "lr", "cc", "memory");
        v = ry;
        out = rout;
    }
#else
    for (std::size_t k = 0; k < pairs; ++k, v += 16) { *out++ = kdetail::pair_max(v); }
#endif
    if (half) { *out = kdetail::half_max(v); }
}

/// `BandPeakTracker::update` for the bands [0, 2 pairs) (and with `half` one more band, the last
/// one when N % 8 == 4), every one of them updated before (frame count >= 1), from their maxima
/// (`band_maxima`): per pair of bands both peaks' asymmetric EMA at once (`peak_step`), both frame
/// counts (UQADD8 saturates them at 255) and both thresholds (MUL and USAT per band, then the
/// minimum and the fixed threshold of a band with too few frames for both halves). `w` is the
/// tracker's halfword array (peaks at w[0], counts at w[P], thresholds at w[2 P]).
/// With `Alternate` the peaks take the steps of the alternating update (`peak_step_alternate`:
/// rise 1/2, fall 1/16 of the difference).
template <std::size_t P, bool Alternate = false>
BATDECK_M4_ALWAYS_INLINE inline void band_pairs(const std::uint32_t* maxima, std::uint16_t* w,
                                                std::size_t pairs, bool half,
                                                const BandRule& rule) noexcept {
    std::uint16_t* base = kdetail::assume_aligned4(w);
#if defined(BATDECK_M4_ASM)
    static_assert(4 * P <= 4095, "band_pairs: offsets beyond LDR's immediate");
    std::uint32_t w0;
    std::uint32_t w1;
    std::uint32_t w2;
    std::uint32_t w3;
    std::uint32_t w4;
    const std::uint32_t* mx = maxima;
    std::uint32_t n = pairs;               // becomes the minimum threshold once the end is in lr
    const std::uint32_t min2 = rule.min2;  // locals: addressed from sp, no register
    const std::uint32_t last = half ? 1U : 0U;
#define BATDECK_K4_STEP                                                                            \
    "uhsub16 %[w2], %[w0], %[w1]\n\t"                                                              \
    "shadd16 %[w3], %[w2], %[one]\n\t"                                                             \
    "shsub16 %[w2], %[w2], %[two]\n\t"                                                             \
    "shsub16 %[w2], %[w2], %[one]\n\t"                                                             \
    "shadd16 %[w2], %[w2], %[one]\n\t"                                                             \
    "shadd16 %[w2], %[w2], %[one]\n\t"                                                             \
    "usub16  %[w4], %[w1], %[w0]\n\t"                                                              \
    "sel     %[w2], %[w2], %[w3]\n\t"                                                              \
    "sadd16  %[w1], %[w1], %[w2]\n\t"
#define BATDECK_K4_STEP_ALTERNATE                                                                  \
    "uhsub16 %[w2], %[w0], %[w1]\n\t" /* h = floor((hi - p) / 2) */                                \
    "usub16  %[w3], %[w0], %[w2]\n\t" /* rise: hi - h */                                           \
    "shsub16 %[w2], %[w2], %[two]\n\t"                                                             \
    "shadd16 %[w2], %[w2], %[one]\n\t"                                                             \
    "shadd16 %[w2], %[w2], %[one]\n\t" /* round_div<16>(hi - p) */                                 \
    "sadd16  %[w2], %[w1], %[w2]\n\t"  /* fall: p + it */                                          \
    "usub16  %[w4], %[w1], %[w0]\n\t"                                                              \
    "sel     %[w1], %[w2], %[w3]\n\t"
#define BATDECK_K4_PEAKS(ld, st)                                                                   \
    ld "     %[w1], [%[w]]\n\t"                         /* peaks */                                \
        BATDECK_K4_PEAK_STEP "uxth    %[w0], %[w1]\n\t" /* thresholds */                           \
       "mul     %[w0], %[w0], %[m]\n\t"                                                            \
       "usat    %[w0], #16, %[w0], asr #8\n\t"                                                     \
       "lsr     %[w2], %[w1], #16\n\t"                                                             \
       "mul     %[w2], %[w2], %[m]\n\t"                                                            \
       "usat    %[w2], #16, %[w2], asr #8\n\t"                                                     \
       "pkhbt   %[w0], %[w0], %[w2], lsl #16\n\t"                                                  \
       "usub16  %[w3], %[w0], %[n]\n\t"                                                            \
       "sel     %[w0], %[w0], %[n]\n\t" ld "     %[w2], [%[w], %[frames]]\n\t" /* frame counts */  \
       "uqadd8  %[w2], %[w2], %[one]\n\t" st "     %[w2], [%[w], %[frames]]\n\t"                   \
       "usub16  %[w3], %[w2], %[ff2]\n\t"                                                          \
       "sel     %[w0], %[w0], %[fixed2]\n\t" st "     %[w0], [%[w], %[thresholds]]\n\t"
#define BATDECK_K4_BAND_PAIRS                                                                           \
    "add     lr, %[mx], %[n], lsl #2\n\t"                                                               \
    "ldr     %[n], %[min2]\n\t"                                                                         \
    "cmp     %[mx], lr\n\t"                                                                             \
    "beq     2f\n\t"                                                                                    \
    "1:\n\t"                                                                                            \
    "ldr     %[w0], [%[mx]], #4\n\t" /* hi = max(band 2k) | max(band 2k + 1) << 16 */                   \
        BATDECK_K4_PEAKS(                                                                               \
            "ldr",                                                                                      \
            "str") "str     %[w1], [%[w]], #4\n\t"                                                      \
                   "cmp     %[mx], lr\n\t"                                                              \
                   "bne     1b\n\t"                                                                     \
                   "2:\n\t"                                                                             \
                   "ldr     %[w0], %[last]\n\t" /* the last band of four values: the low halves only */ \
                   "cmp     %[w0], #0\n\t"                                                              \
                   "beq     9f\n\t"                                                                     \
                   "ldr     %[w0], [%[mx]]\n\t" BATDECK_K4_PEAKS(                                       \
                       "ldrh", "strh") "strh    %[w1], [%[w]]\n\t"                                      \
                                       "9:\n\t"
#define BATDECK_K4_BAND_PAIRS_OPERANDS                                                             \
    : [w0] "=&r"(w0), [w1] "=&r"(w1), [w2] "=&r"(w2), [w3] "=&r"(w3), [w4] "=&r"(w4),             \
      [mx] "+r"(mx), [w] "+r"(base), [n] "+r"(n)                                                   \
    : [one] "r"(0x00010001U), [two] "r"(0x00020002U), [m] "r"(rule.margin_q8),                     \
      [ff2] "r"(rule.floor_frames2), [fixed2] "r"(rule.fixed2), [min2] "m"(min2),                  \
      [last] "m"(last), [frames] "n"(2 * P), [thresholds] "n"(4 * P)                               \
    : "lr", "cc", "memory"
    if constexpr (Alternate) {
#define BATDECK_K4_PEAK_STEP BATDECK_K4_STEP_ALTERNATE
        __asm__ volatile(BATDECK_K4_BAND_PAIRS BATDECK_K4_BAND_PAIRS_OPERANDS);
#undef BATDECK_K4_PEAK_STEP
    } else {
#define BATDECK_K4_PEAK_STEP BATDECK_K4_STEP
        __asm__ volatile(BATDECK_K4_BAND_PAIRS BATDECK_K4_BAND_PAIRS_OPERANDS);
#undef BATDECK_K4_PEAK_STEP
    }
#undef BATDECK_K4_BAND_PAIRS_OPERANDS
#undef BATDECK_K4_BAND_PAIRS
#undef BATDECK_K4_STEP_ALTERNATE
#undef BATDECK_K4_STEP
#undef BATDECK_K4_PEAKS
#else
    for (std::size_t k = 0; k <= pairs; ++k) {
        if (k == pairs && !half) { break; }
        std::uint16_t* const b = base + 2 * k;
        const std::uint32_t p = Alternate
                                    ? kdetail::peak_step_alternate(maxima[k], kdetail::load_u32(b))
                                    : kdetail::peak_step(maxima[k], kdetail::load_u32(b));
        const std::uint32_t frames = m4::uqadd8(kdetail::load_u32(b + P), 0x00010001U);
        const std::uint32_t t = kdetail::pair_threshold(p, frames, rule);
        if (k < pairs) {
            kdetail::store_u32(b, p);
            kdetail::store_u32(b + P, frames);
            kdetail::store_u32(b + 2 * P, t);
        } else {  // the last band: low halves only
            b[0] = static_cast<std::uint16_t>(p);
            b[P] = static_cast<std::uint16_t>(frames);
            b[2 * P] = static_cast<std::uint16_t>(t);
        }
    }
#endif
}

}  // namespace batdeck::packed

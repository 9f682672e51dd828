// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Cortex-M4F kernels of `AdaptiveEchoPipeline` (dsp/adaptive_pipeline.hpp), with the contract of
/// the reference kernels (dsp/kernels/reference_cortex_m4.hpp, whose |iq| body and packed EMA
/// they share): the magnitude and EMA loops without the threshold test (|iq|, |iq - template| with
/// VMUL + VMLA for the ringdown window, on-sensor amplitudes with UQADD16), the band maxima and
/// first-peak prefilter, the first-peak rule on a flagged band (`band_first_peak`: word tests
/// against the band's threshold, the CFAR sum only for a value above it), the band peaks and
/// thresholds on pairs of bands (with the steps of the every-frame update or of the alternating one
/// of the steady state), the template's EMA (K_t = 16 over the window, K_t = 8 over its
/// alternating halves) and the CFAR sum (bench/m4/README.md counts them). Those loops run on every
/// machine (the adaptive pipeline's `process()` uses them on the host as well), so the host test
/// suite and the golden vectors cover their formulas; the hand-scheduled assembly they use on the
/// M4 is checked by the golden image under QEMU, on the committed frames and on generated ones.

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "batdeck/core/fixed.hpp"
#include "batdeck/core/iq_sample.hpp"
#include "batdeck/dsp/kernels/cortex_m4_packed.hpp"
#include "batdeck/dsp/kernels/reference_cortex_m4.hpp"
#include "batdeck/profile/cortex_m4.hpp"

namespace batdeck::kernel_cortex_m4 {

// ---------------------------------------------------------------------------------------------
// Kernels of the adaptive pipeline (dsp/adaptive_pipeline.hpp): the magnitudes and the EMA without
// a threshold test (|iq| as in the reference kernel, |iq - template| in the ringdown window), the
// band maxima with the first-peak prefilter, the band peaks and thresholds, and the template's
// EMA, on packed halfwords. Each computes exactly what the portable code of its stage computes
// (the golden vectors prove it on an emulated STM32F405, and the host test suite runs these same
// loops, with the portable forms of the helpers, against it).
// ---------------------------------------------------------------------------------------------

namespace kdetail {

/// The residual magnitudes of samples p[0], p[1] minus the template t[0], t[1] (complex), as
/// `RingdownTemplate::residual` computes them (`m4::mag16_from_diff`), in the halves of a word.
[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline std::uint32_t
residual_mags(const IqSample* p, const IqSample* t, std::uint32_t& x1) noexcept {
    x1 = m4::mag16_from_diff(std::int32_t{p[1].q} - t[1].q, std::int32_t{p[1].i} - t[1].i);
    return m4::mag16_from_diff(std::int32_t{p[0].q} - t[0].q, std::int32_t{p[0].i} - t[0].i);
}

#if defined(BATDECK_M4_VFP_ASM)
// Two samples of the residual loop: q and i differences to the template in the core (SXTH, ASR,
// SUB; exact in int32), both squares and their sum in the FPU (VCVT.F32.S32, VMUL, then VMLA,
// which rounds the product before adding it, as arch::rounded asks), VSQRT and to_mag16 as in the
// |iq| loop, leaving the two magnitudes in a and b (27 instructions).
#define BATDECK_K4_RESIDUAL_MAGS                                                                   \
    "ldrd    %[a], %[b], [%[p]], #8\n\t"                                                           \
    "ldrd    %[c], %[d], [%[tp]], #8\n\t"                                                          \
    "sxth    %[e], %[a]\n\t"                                                                       \
    "sxth    %[f], %[c]\n\t"                                                                       \
    "sub     %[e], %[e], %[f]\n\t"                                                                 \
    "asr     %[a], %[a], #16\n\t"                                                                  \
    "sub     %[a], %[a], %[c], asr #16\n\t"                                                        \
    "sxth    %[c], %[b]\n\t"                                                                       \
    "sxth    %[f], %[d]\n\t"                                                                       \
    "sub     %[c], %[c], %[f]\n\t"                                                                 \
    "asr     %[b], %[b], #16\n\t"                                                                  \
    "sub     %[b], %[b], %[d], asr #16\n\t"                                                        \
    "vmov    s12, s13, %[e], %[a]\n\t"                                                             \
    "vmov    s14, s15, %[c], %[b]\n\t"                                                             \
    "vcvt.f32.s32 s12, s12\n\t"                                                                    \
    "vcvt.f32.s32 s13, s13\n\t"                                                                    \
    "vcvt.f32.s32 s14, s14\n\t"                                                                    \
    "vcvt.f32.s32 s15, s15\n\t"                                                                    \
    "vmul.f32 s12, s12, s12\n\t"                                                                   \
    "vmla.f32 s12, s13, s13\n\t"                                                                   \
    "vmul.f32 s13, s14, s14\n\t"                                                                   \
    "vmla.f32 s13, s15, s15\n\t"                                                                   \
    "vsqrt.f32 s12, s12\n\t"                                                                       \
    "vsqrt.f32 s13, s13\n\t"                                                                       \
    "vcvt.u16.f32 s12, s12, #1\n\t"                                                                \
    "vcvt.u16.f32 s13, s13, #1\n\t"                                                                \
    "vmov    %[a], %[b], s12, s13\n\t"

// The EMA of the pair's state word with the magnitudes a, b, stored (8 instructions).
#define BATDECK_K4_RESIDUAL_EMA                                                                    \
    "ldr     %[c], [%[s]]\n\t"                                                                     \
    "uxth    %[d], %[c]\n\t"                                                                       \
    "sub     %[a], %[a], %[d]\n\t"                                                                 \
    "sub     %[b], %[b], %[c], lsr #16\n\t"                                                        \
    "smmlar  %[c], %[a], %[m], %[c]\n\t"                                                           \
    "smmulr  %[b], %[b], %[m]\n\t"                                                                 \
    "add     %[c], %[c], %[b], lsl #16\n\t"                                                        \
    "str     %[c], [%[s]], #4\n\t"

// The first frame after the calibration re-seeds the window: the magnitudes are the state.
#define BATDECK_K4_RESIDUAL_SEED                                                                   \
    "pkhbt   %[c], %[a], %[b], lsl #16\n\t"                                                        \
    "str     %[c], [%[s]], #4\n\t"

// The residual loop over `Groups` groups (two pairs each), STATE the EMA or the seeding.
#define BATDECK_K4_RESIDUAL_LOOP(STATE)                                                            \
    __asm__ volatile("addw    lr, %[p], %[bytes]\n\t"                                              \
                     "1:\n\t" BATDECK_K4_RESIDUAL_MAGS STATE BATDECK_K4_RESIDUAL_MAGS STATE        \
                     "cmp     %[p], lr\n\t"                                                        \
                     "bne     1b"                                                                  \
                     : [a] "=&r"(a), [b] "=&r"(b), [c] "=&r"(c), [d] "=&r"(d), [e] "=&r"(e),       \
                       [f] "=&r"(f), [p] "+r"(p), [tp] "+r"(t), [s] "+r"(s)                        \
                     : [m] "r"(kdetail::multiplier<Ks>), [bytes] "n"(Groups * 16)                  \
                     : "s12", "s13", "s14", "s15", "lr", "cc", "memory")
#endif

}  // namespace kdetail

/// |iq| -> Mag16 -> slow-time EMA over `Groups` x 4 samples at `state` (a seeded filter, both
/// buffers 4-byte aligned), no threshold test; with `Seed` (the first frame after a reset) the
/// magnitudes become the state. For odd K_s a hand-scheduled loop of two groups per iteration:
/// the reference kernel's body without the test, 36 instructions per four samples.
template <std::size_t Ks, std::size_t Groups, bool Seed = false>
inline void sqrtf_ema_groups(const IqSample* frame, Mag16* state) noexcept {
    static_assert(supports_ks<Ks>, "kernel_cortex_m4: K_s must be odd or a power of two");
    const IqSample* p = kdetail::assume_aligned4(frame);
    Mag16* s = kdetail::assume_aligned4(state);
    std::size_t j = 0;
    if constexpr (Seed) {
        for (; j < 2 * Groups; ++j, p += 2, s += 2) {  // pairs of samples
            std::uint32_t x0;
            std::uint32_t x1;
            m4::mag16_pair(m4::iq_square_sum(kdetail::load_u32(p)),
                           m4::iq_square_sum(kdetail::load_u32(p + 1)), x0, x1);
            kdetail::store_u32(s, x0 | (x1 << 16U));
        }
        return;
    }
#if defined(BATDECK_M4_VFP_ASM)
    constexpr std::size_t pairs = Groups / 2;
    if constexpr ((Ks % 2) == 1 && Ks > 1 && pairs >= 1 && pairs * 32 <= 4095) {
        std::uint32_t w0;
        std::uint32_t w1;
        std::uint32_t w2;
        std::uint32_t w3;
        std::uint32_t ya;
        std::uint32_t yb;
        std::uint32_t t;
        __asm__ volatile(
            "addw    lr, %[p], %[bytes]\n\t"
            "1:\n\t"                                       //
            BATDECK_K4_SQRTF_GROUP BATDECK_K4_SQRTF_GROUP  //
            "cmp     %[p], lr\n\t"
            "bne     1b\n\t"
            ".if     %c[odd]\n\t"   // an odd group at the end
            BATDECK_K4_SQRTF_GROUP  //
            ".endif"
            : [w0] "=&r"(w0), [w1] "=&r"(w1), [w2] "=&r"(w2), [w3] "=&r"(w3), [ya] "=&r"(ya),
              [yb] "=&r"(yb), [t] "=&r"(t), [p] "+r"(p), [s] "+r"(s)
            : [m] "r"(kdetail::multiplier<Ks>), [bytes] "n"(pairs * 32), [odd] "n"(Groups % 2)
            : "s12", "s13", "s14", "s15", "lr", "cc", "memory");
        j = Groups;
    }
#endif
    for (; j < Groups; ++j, p += 4, s += 4) {
        (void)kdetail::seeded_pair<Ks>(p, s);
        (void)kdetail::seeded_pair<Ks>(p + 2, s + 2);
    }
}

/// The same for the samples of the ringdown window once its template is learned: the magnitude
/// of each sample minus the template sample (complex), |iq - t|, as `RingdownTemplate::residual`
/// computes it, through the EMA or, with `Seed`, as the new state (the first frame after the
/// calibration). `tmpl` is 4-byte aligned like the other buffers. For odd K_s a hand-scheduled
/// loop, 35 instructions per two samples (29 with `Seed`).
template <std::size_t Ks, std::size_t Groups, bool Seed = false>
inline void residual_ema_groups(const IqSample* frame, const IqSample* tmpl,
                                Mag16* state) noexcept {
    static_assert(supports_ks<Ks>, "kernel_cortex_m4: K_s must be odd or a power of two");
    const IqSample* p = kdetail::assume_aligned4(frame);
    const IqSample* t = kdetail::assume_aligned4(tmpl);
    Mag16* s = kdetail::assume_aligned4(state);
    std::size_t j = 0;
#if defined(BATDECK_M4_VFP_ASM)
    if constexpr ((Ks % 2) == 1 && Ks > 1 && Groups >= 1 && Groups * 16 <= 4095) {
        std::uint32_t a;
        std::uint32_t b;
        std::uint32_t c;
        std::uint32_t d;
        std::uint32_t e;
        std::uint32_t f;
        if constexpr (Seed) {
            BATDECK_K4_RESIDUAL_LOOP(BATDECK_K4_RESIDUAL_SEED);
        } else {
            BATDECK_K4_RESIDUAL_LOOP(BATDECK_K4_RESIDUAL_EMA);
        }
        j = 2 * Groups;
    }
#endif
    for (; j < 2 * Groups; ++j, p += 2, t += 2, s += 2) {  // pairs of samples
        std::uint32_t x1 = 0;
        const std::uint32_t x0 = kdetail::residual_mags(p, t, x1);
        kdetail::store_u32(s, Seed ? (x0 | (x1 << 16U))
                                   : kdetail::ema_pair<Ks>(kdetail::load_u32(s), x0, x1));
    }
}

/// On-sensor amplitudes (uint16, 4-byte aligned) -> Mag16 -> slow-time EMA over `Groups` x 4
/// samples at `state`, or with `Seed` the new state: one UQADD16 converts a pair (a + a saturated
/// at 65535 is `to_mag16` of an integer amplitude).
template <std::size_t Ks, std::size_t Groups, bool Seed = false>
inline void amplitude_ema_groups(const std::uint16_t* amplitudes, Mag16* state) noexcept {
    static_assert(supports_ks<Ks>, "kernel_cortex_m4: K_s must be odd or a power of two");
    const std::uint16_t* a = kdetail::assume_aligned4(amplitudes);
    Mag16* s = kdetail::assume_aligned4(state);
    for (std::size_t j = 0; j < 2 * Groups; ++j, a += 2, s += 2) {  // pairs of samples
        const std::uint32_t w = kdetail::load_u32(a);
        const std::uint32_t x = m4::uqadd16(w, w);
        kdetail::store_u32(
            s, Seed ? x : kdetail::ema_pair<Ks>(kdetail::load_u32(s), x & 0xFFFFU, x >> 16U));
    }
}

/// Sum of the 16 Mag16 values y[0 .. 15] (`y` 2-byte aligned, the values' array 4-byte aligned):
/// eight word loads, each word's halves added (UXTAH and an ADD with LSR #16), the odd case with
/// one halfword at each end.
[[nodiscard]] inline std::uint32_t sum16(const Mag16* y) noexcept {
    const auto halves = [](std::uint32_t w) noexcept { return (w & 0xFFFFU) + (w >> 16U); };
    if ((reinterpret_cast<std::uintptr_t>(y) & 2U) == 0U) {
        const Mag16* a = kdetail::assume_aligned4(y);
        return halves(kdetail::load_u32(a)) + halves(kdetail::load_u32(a + 2)) +
               halves(kdetail::load_u32(a + 4)) + halves(kdetail::load_u32(a + 6)) +
               halves(kdetail::load_u32(a + 8)) + halves(kdetail::load_u32(a + 10)) +
               halves(kdetail::load_u32(a + 12)) + halves(kdetail::load_u32(a + 14));
    }
    const Mag16* a = kdetail::assume_aligned4(y + 1);
    return std::uint32_t{y[0]} + y[15] + halves(kdetail::load_u32(a)) +
           halves(kdetail::load_u32(a + 2)) + halves(kdetail::load_u32(a + 4)) +
           halves(kdetail::load_u32(a + 6)) + halves(kdetail::load_u32(a + 8)) +
           halves(kdetail::load_u32(a + 10)) + halves(kdetail::load_u32(a + 12));
}

/// The first-peak rule of the adaptive pipeline on one band whose samples all have a full CFAR
/// window: the offset of the first of the `n` values at y (n even, `y` 4-byte aligned, the 20
/// values before it readable) that lies above `tb` and above its CFAR threshold
/// ((sum of the 16 values 20 .. 5 before it) / 16 x `q8`) >> 8 (that threshold into `by_cfar`),
/// or n. One word test (UQSUB16 against the threshold in both halves) per pair of values, and the
/// CFAR sum (four LDRD, UXTAH and ADD with LSR #16 per word) only for a value above `tb`: on the
/// M4 7 instructions per pair below the threshold, about 30 per value above it.
[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline std::uint32_t
band_first_peak(const Mag16* y, std::uint32_t n, std::uint32_t tb, std::uint32_t q8,
                std::uint32_t& by_cfar) noexcept {
    const Mag16* const a = kdetail::assume_aligned4(y);
    const std::uint32_t tb2 = tb * 0x00010001U;
#if defined(BATDECK_M4_ASM)
    std::uint32_t j;  // byte offset of the value under test
    std::uint32_t v;
    std::uint32_t sum;
    std::uint32_t w0;
    std::uint32_t w1;
    std::uint32_t w2;
    std::uint32_t w3;
#define BATDECK_K4_HALVES(w)                                                                       \
    "uxtah   %[s], %[s], " w "\n\t"                                                                \
    "add     %[s], %[s], " w ", lsr #16\n\t"
// The CFAR sum of the value at y + j from that of the value before it: + y[n - 5] - y[n - 21].
#define BATDECK_K4_SLIDE                                                                           \
    "add     %[w3], %[y], %[j]\n\t"                                                                \
    "ldrh    %[w0], [%[w3], #-10]\n\t"                                                             \
    "ldrh    %[w1], [%[w3], #-42]\n\t"                                                             \
    "add     %[s], %[s], %[w0]\n\t"                                                                \
    "sub     %[s], %[s], %[w1]\n\t"
// The sum of the 16 values at [w3 - 40, w3 - 8) (w3 = y + j + odd; `base` sets it), into s.
#define BATDECK_K4_SUM16(base)                                                                     \
    base "ldrd    %[w0], %[w1], [%[w3], #-40]\n\t"                                                 \
         "ldrd    %[w2], %[w3], [%[w3], #-32]\n\t"                                                 \
         "uxth    %[s], %[w0]\n\t"                                                                 \
         "add     %[s], %[s], %[w0], lsr #16\n\t" BATDECK_K4_HALVES("%[w1]")                       \
             BATDECK_K4_HALVES("%[w2]") BATDECK_K4_HALVES("%[w3]") base                            \
        "ldrd    %[w0], %[w1], [%[w3], #-24]\n\t"                                                  \
        "ldrd    %[w2], %[w3], [%[w3], #-16]\n\t" BATDECK_K4_HALVES("%[w0]")                       \
            BATDECK_K4_HALVES("%[w1]") BATDECK_K4_HALVES("%[w2]") BATDECK_K4_HALVES("%[w3]")
    __asm__ volatile(
        "movs    %[j], #0\n\t"
        "1:\n\t"
        "ldr     %[v], [%[y], %[j]]\n\t"  // a pair of values
        "uqsub16 %[v], %[v], %[tb2]\n\t"  // non-zero: one of them above tb
        "cmp     %[v], #0\n\t"
        "bne     3f\n\t"
        "2:\n\t"
        "adds    %[j], %[j], #4\n\t"
        "cmp     %[j], %[nb]\n\t"
        "bne     1b\n\t"
        "b       9f\n\t"
        "3:\n\t"
        "ldrh    %[v], [%[y], %[j]]\n\t"  // the even value: its window is 4-byte aligned
        "cmp     %[v], %[tb]\n\t"
        "bls     5f\n\t"                                   //
        BATDECK_K4_SUM16("add     %[w3], %[y], %[j]\n\t")  // s: the CFAR sum of this value
        "30:\n\t"
        "lsrs    %[w0], %[s], #4\n\t"
        "mul     %[w0], %[w0], %[q8]\n\t"
        "cmp     %[v], %[w0], lsr #8\n\t"
        "bhi     8f\n\t"
        "adds    %[j], %[j], #2\n\t"      // the odd value after a rejected even one:
        "ldrh    %[v], [%[y], %[j]]\n\t"  // slide the sum by one value
        "cmp     %[v], %[tb]\n\t"
        "bls     6f\n\t" BATDECK_K4_SLIDE "b       50f\n\t"
        "5:\n\t"
        "adds    %[j], %[j], #2\n\t"      // the odd value: the aligned 16 values one earlier,
        "ldrh    %[v], [%[y], %[j]]\n\t"  // minus the first, plus the one after them
        "cmp     %[v], %[tb]\n\t"
        "bls     6f\n\t"                                                               //
        BATDECK_K4_SUM16("add     %[w3], %[y], %[j]\n\tsub     %[w3], %[w3], #2\n\t")  //
        "add     %[w3], %[y], %[j]\n\t"
        "ldrh    %[w0], [%[w3], #-42]\n\t"
        "ldrh    %[w1], [%[w3], #-10]\n\t"
        "sub     %[s], %[s], %[w0]\n\t"
        "add     %[s], %[s], %[w1]\n\t"
        "50:\n\t"
        "lsrs    %[w0], %[s], #4\n\t"
        "mul     %[w0], %[w0], %[q8]\n\t"
        "cmp     %[v], %[w0], lsr #8\n\t"
        "bhi     8f\n\t"
        "adds    %[j], %[j], #2\n\t"  // the next pair after a rejected odd value
        "cmp     %[j], %[nb]\n\t"
        "beq     9f\n\t"
        "ldr     %[v], [%[y], %[j]]\n\t"
        "uqsub16 %[v], %[v], %[tb2]\n\t"
        "cmp     %[v], #0\n\t"
        "beq     2b\n\t"
        "ldrh    %[v], [%[y], %[j]]\n\t"
        "cmp     %[v], %[tb]\n\t"
        "bls     5b\n\t" BATDECK_K4_SLIDE  // the even value: slide the sum by one
        "b       30b\n\t"
        "6:\n\t"
        "adds    %[j], %[j], #2\n\t"
        "cmp     %[j], %[nb]\n\t"
        "bne     1b\n\t"
        "b       9f\n\t"
        "8:\n\t"
        "lsr     %[s], %[w0], #8\n\t"
        "9:\n\t"
        "lsr     %[j], %[j], #1\n\t"
        : [j] "=&r"(j), [v] "=&r"(v), [s] "=&r"(sum), [w0] "=&r"(w0), [w1] "=&r"(w1),
          [w2] "=&r"(w2), [w3] "=&r"(w3)
        : [y] "r"(a), [nb] "r"(2 * n), [tb] "r"(tb), [tb2] "r"(tb2), [q8] "r"(q8)
        : "cc", "memory");
#undef BATDECK_K4_SUM16
#undef BATDECK_K4_SLIDE
#undef BATDECK_K4_HALVES
    if (j != n) { by_cfar = sum; }
    return j;
#else
    for (std::uint32_t k = 0; k < n; k += 2) {
        if (m4::uqsub16(kdetail::load_u32(a + k), tb2) == 0U) { continue; }
        for (std::uint32_t j = k; j < k + 2; ++j) {
            const std::uint32_t v = a[j];
            if (v <= tb) { continue; }
            const std::uint32_t by = ((sum16(a + j - 20) >> 4U) * q8) >> 8U;
            if (v > by) {
                by_cfar = by;
                return j;
            }
        }
    }
    return n;
#endif
}

/// True when `template_ema` supports the template EMA length K_t (a power of two >= 4).
template <std::size_t Kt>
inline constexpr bool
    supports_template_kt = Kt >= 4 && Kt <= 32768 &&
                           batdeck::detail::is_power_of_two(static_cast<std::uint32_t>(Kt));

/// The ringdown template's EMA, t += round_div<K_t>(x - t) on both components of `n` samples
/// (both buffers 4-byte aligned), one sample per 32-bit word: SHSUB16 gives h = floor(d / 2) of
/// both differences d = x - t exactly, SHADD16 with K_t / 4 and then log2(K_t) - 2 halvings give
/// floor((h + K_t / 4) / (K_t / 2)) = floor((d + K_t / 2) / K_t) = round_div<K_t>(d), and SADD16
/// adds it (the new value lies between t and x, so it fits the half).
template <std::size_t Kt>
BATDECK_M4_ALWAYS_INLINE inline void template_ema(const IqSample* frame, IqSample* tmpl,
                                                  std::size_t n) noexcept {
    static_assert(supports_template_kt<Kt>, "kernel_cortex_m4: K_t must be a power of two >= 4");
    constexpr unsigned halvings = batdeck::detail::log2_exact(static_cast<std::uint32_t>(Kt)) - 2U;
    constexpr std::uint32_t bias = static_cast<std::uint32_t>(Kt / 4) * 0x00010001U;
    const IqSample* p = kdetail::assume_aligned4(frame);
    IqSample* t = kdetail::assume_aligned4(tmpl);
    std::size_t k = 0;
#if defined(BATDECK_M4_ASM)
    if constexpr (Kt == 16 || Kt == 8) {
        // Four samples per step: LDRD of the frame and of the template twice, five DSP
        // instructions per sample (four for K_t = 8: one halving less), STRD twice.
        const std::size_t quads = n / 4;
        if (quads != 0) {
            std::uint32_t x0;
            std::uint32_t x1;
            std::uint32_t x2;
            std::uint32_t x3;
            std::uint32_t t0;
            std::uint32_t t1;
            const IqSample* const end = p + 4 * quads;
#define BATDECK_K4_TEMPLATE_HALVE(xa, xb)                                                          \
    "shadd16 " xa ", " xa ", %[zero]\n\t" /* / 2 */                                                \
    "shadd16 " xb ", " xb ", %[zero]\n\t"
#define BATDECK_K4_TEMPLATE_PAIR(xa, xb, ta, tb)                                                   \
    "shsub16 " xa ", " xa ", " ta "\n\t" /* h = floor((x - t) / 2) */                              \
    "shsub16 " xb ", " xb ", " tb "\n\t"                                                           \
    "shadd16 " xa ", " xa ", %[bias]\n\t" /* floor((h + K_t / 4) / 2) */                           \
    "shadd16 " xb ", " xb                                                                          \
    ", %[bias]\n\t" BATDECK_K4_TEMPLATE_HALVE(xa, xb) /* / 2: round_div<8>(x - t) */               \
        BATDECK_K4_TEMPLATE_EXTRA(xa, xb)             /* K_t = 16: / 2 once more */                \
        "sadd16  " ta ", " ta ", " xa "\n\t"                                                       \
        "sadd16  " tb ", " tb ", " xb "\n\t"
#define BATDECK_K4_TEMPLATE_EXTRA(xa, xb) ""
#define BATDECK_K4_TEMPLATE_LOOP                                                                   \
    "1:\n\t"                                                                                       \
    "ldrd    %[x0], %[x1], [%[p]], #8\n\t"                                                         \
    "ldrd    %[x2], %[x3], [%[p]], #8\n\t"                                                         \
    "ldrd    %[t0], %[t1], [%[t]]\n\t" /* */                                                       \
        BATDECK_K4_TEMPLATE_PAIR("%[x0]", "%[x1]", "%[t0]",                                        \
                                 "%[t1]") "strd    %[t0], %[t1], [%[t]], #8\n\t"                   \
                                          "ldrd    %[t0], %[t1], [%[t]]\n\t" /* */                 \
        BATDECK_K4_TEMPLATE_PAIR("%[x2]", "%[x3]", "%[t0]",                                        \
                                 "%[t1]") "strd    %[t0], %[t1], [%[t]], #8\n\t"                   \
                                          "cmp     %[p], %[end]\n\t"                               \
                                          "bne     1b"
            if constexpr (Kt == 8) {
                __asm__ volatile(BATDECK_K4_TEMPLATE_LOOP
                                 : [x0] "=&r"(x0), [x1] "=&r"(x1), [x2] "=&r"(x2), [x3] "=&r"(x3),
                                   [t0] "=&r"(t0), [t1] "=&r"(t1), [p] "+r"(p), [t] "+r"(t)
                                 : [bias] "r"(bias), [zero] "r"(0U), [end] "r"(end)
                                 : "cc", "memory");
            } else {
#undef BATDECK_K4_TEMPLATE_EXTRA
#define BATDECK_K4_TEMPLATE_EXTRA(xa, xb) BATDECK_K4_TEMPLATE_HALVE(xa, xb)
                __asm__ volatile(BATDECK_K4_TEMPLATE_LOOP
                                 : [x0] "=&r"(x0), [x1] "=&r"(x1), [x2] "=&r"(x2), [x3] "=&r"(x3),
                                   [t0] "=&r"(t0), [t1] "=&r"(t1), [p] "+r"(p), [t] "+r"(t)
                                 : [bias] "r"(bias), [zero] "r"(0U), [end] "r"(end)
                                 : "cc", "memory");
            }
#undef BATDECK_K4_TEMPLATE_LOOP
#undef BATDECK_K4_TEMPLATE_EXTRA
#undef BATDECK_K4_TEMPLATE_PAIR
#undef BATDECK_K4_TEMPLATE_HALVE
            k = 4 * quads;
            p -= k;  // the tail below indexes from the start again
            t -= k;
        }
    }
#endif
    for (; k < n; ++k) {
        const std::uint32_t tw = kdetail::load_u32(t + k);
        std::uint32_t r = m4::shadd16(m4::shsub16(kdetail::load_u32(p + k), tw), bias);
        for (unsigned h = 0; h < halvings; ++h) { r = m4::shadd16(r, 0U); }
        kdetail::store_u32(t + k, m4::sadd16(tw, r));
    }
}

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
/// exact rule. At most 32 pairs; 27 instructions per pair on the M4 (the flag is a CMP and an
/// ADC: no branch).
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

/// `BandPeakTracker::update` for the bands [0, 2 pairs) (and with `half` one more band, the last
/// one when N % 8 == 4), every one of them updated before (frame count >= 1), from their maxima
/// (`band_maxima`): per pair of bands both peaks' asymmetric EMA at once (`peak_step`), both frame
/// counts (UQADD8 saturates them at 255) and both thresholds (MUL and USAT per band, then the
/// minimum and the fixed threshold of a band with too few frames for both halves). `w` is the
/// tracker's halfword array (peaks at w[0], counts at w[P], thresholds at w[2 P]); 29
/// instructions per pair on the M4.
/// With `Alternate` the peaks take the steps of the alternating update (`peak_step_alternate`:
/// rise 1/2, fall 1/16 of the difference; 28 instructions per pair).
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

}  // namespace batdeck::kernel_cortex_m4

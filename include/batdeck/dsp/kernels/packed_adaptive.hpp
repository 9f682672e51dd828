// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Cortex-M4F kernels of `AdaptiveEchoPipeline` (dsp/adaptive_pipeline.hpp), magnitudes and
/// filters, with the contract of the reference kernels (packed_reference.hpp, whose |iq| body
/// and packed EMA they share): the magnitude and EMA loops without the threshold test (|iq|,
/// |iq - template| with QSUB16 for the ringdown window, on-sensor amplitudes with UQADD16),
/// the CFAR sum, and the ringdown template's EMA (K_t = 16 over the window, K_t = 8 over its
/// alternating halves). The band kernels are in packed_bands.hpp. These loops run on every
/// machine (the adaptive pipeline's `process()` uses them on the host as well), so the host test
/// suite and the golden vectors cover their formulas; the hand-scheduled assembly they use on the
/// M4 is checked by the golden image under QEMU, on the committed frames and on generated ones.

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "batdeck/core/fixed.hpp"
#include "batdeck/core/iq_sample.hpp"
#include "batdeck/dsp/kernels/packed.hpp"
#include "batdeck/dsp/kernels/packed_reference.hpp"
#include "batdeck/profile/cortex_m4.hpp"
namespace batdeck::packed {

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
/// `RingdownTemplate::residual` computes them: QSUB16 (the saturated difference), then the |iq|
/// magnitude of it (SMUAD, `m4::mag16_pair`), in the halves of a word.
[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline std::uint32_t
residual_mags(const IqSample* p, const IqSample* t, std::uint32_t& x1) noexcept {
    std::uint32_t x0;
    m4::mag16_pair(m4::iq_square_sum(m4::qsub16(load_u32(p), load_u32(t))),
                   m4::iq_square_sum(m4::qsub16(load_u32(p + 1), load_u32(t + 1))), x0, x1);
    return x0;
}

#if defined(BATDECK_M4_VFP_ASM)
// Two samples of the residual loop: the saturated differences to the template (QSUB16), then the
// |iq| loop's magnitude (SMUAD, VCVT.F32.U32, VSQRT, VCVT.U16.F32 #1), leaving the two
// magnitudes in a and b (14 instructions).
#define BATDECK_K4_RESIDUAL_MAGS                                                                   \
    "ldrd    %[a], %[b], [%[p]], #8\n\t"                                                           \
    "ldrd    %[c], %[d], [%[tp]], #8\n\t"                                                          \
    "qsub16  %[a], %[a], %[c]\n\t"                                                                 \
    "qsub16  %[b], %[b], %[d]\n\t"                                                                 \
    "smuad   %[a], %[a], %[a]\n\t"                                                                 \
    "smuad   %[b], %[b], %[b]\n\t"                                                                 \
    "vmov    s12, s13, %[a], %[b]\n\t"                                                             \
    "vcvt.f32.u32 s12, s12\n\t"                                                                    \
    "vcvt.f32.u32 s13, s13\n\t"                                                                    \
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
                     : [a] "=&r"(a), [b] "=&r"(b), [c] "=&r"(c), [d] "=&r"(d), [p] "+r"(p),        \
                       [tp] "+r"(t), [s] "+r"(s)                                                   \
                     : [m] "r"(kdetail::multiplier<Ks>), [bytes] "n"(Groups * 16)                  \
                     : "s12", "s13", "lr", "cc", "memory")
#endif

}  // namespace kdetail

#if defined(BATDECK_M4_VFP_ASM)
namespace kdetail {

/// The hand-scheduled |iq| loop of `sqrtf_ema_groups` over `groups` (>= 1) groups of four
/// samples, two per iteration and an odd one after. One function for every group count (not
/// inlined): the window's 64 samples and the rest share it, one copy in flash.
template <std::size_t Ks>
[[gnu::noinline]] inline void sqrtf_ema_run(const IqSample* p, Mag16* s,
                                            std::size_t groups) noexcept {
    BATDECK_K4_SQRTF_REGISTERS;
    if (const IqSample* const end = p + 8 * (groups / 2); p != end) {
        __asm__ volatile("1:\n\t"                                       //
                         BATDECK_K4_SQRTF_GROUP BATDECK_K4_SQRTF_GROUP  //
                         "cmp     %[p], %[end]\n\t"
                         "bne     1b"
                         : BATDECK_K4_SQRTF_OUTPUTS, [p] "+r"(p), [s] "+r"(s)
                         : [m] "r"(multiplier<Ks>), [end] "r"(end)
                         : "s12", "s13", "s14", "s15", "cc", "memory");
    }
    if (groups % 2 != 0) {  // an odd group at the end
        __asm__ volatile(BATDECK_K4_SQRTF_GROUP
                         : BATDECK_K4_SQRTF_OUTPUTS, [p] "+r"(p), [s] "+r"(s)
                         : [m] "r"(multiplier<Ks>)
                         : "s12", "s13", "s14", "s15", "cc", "memory");
    }
}

}  // namespace kdetail
#endif

/// |iq| -> Mag16 -> slow-time EMA over `Groups` x 4 samples at `state` (a seeded filter, both
/// buffers 4-byte aligned), no threshold test; with `Seed` (the first frame after a reset) the
/// magnitudes become the state. For odd K_s a hand-scheduled loop of two groups per iteration:
/// the reference kernel's body without the test, 36 instructions per four samples.
template <std::size_t Ks, std::size_t Groups, bool Seed = false>
inline void sqrtf_ema_groups(const IqSample* frame, Mag16* state) noexcept {
    static_assert(supports_ks<Ks>, "packed kernels: K_s must be odd or a power of two");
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
    if constexpr ((Ks % 2) == 1 && Ks > 1 && Groups >= 1) {
        kdetail::sqrtf_ema_run<Ks>(p, s, Groups);
        return;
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
/// loop, 22 instructions per two samples (16 with `Seed`).
template <std::size_t Ks, std::size_t Groups, bool Seed = false>
inline void residual_ema_groups(const IqSample* frame, const IqSample* tmpl,
                                Mag16* state) noexcept {
    static_assert(supports_ks<Ks>, "packed kernels: K_s must be odd or a power of two");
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
    static_assert(supports_ks<Ks>, "packed kernels: K_s must be odd or a power of two");
    const std::uint16_t* a = kdetail::assume_aligned4(amplitudes);
    Mag16* s = kdetail::assume_aligned4(state);
    std::size_t j = 0;
#if defined(BATDECK_M4_ASM)
    // The reference kernel's blocks of eight samples (LDM/STM), without its threshold test.
    if constexpr (!Seed && (Ks % 2) == 1 && Ks > 1 && Groups >= 2) {
        constexpr std::size_t blocks = Groups / 2;
        kdetail::amplitude_blocks<Ks>(a, s, a + 8 * blocks);
        a += 8 * blocks;
        s += 8 * blocks;
        j = 4 * blocks;
    }
#endif
    for (; j < 2 * Groups; ++j, a += 2, s += 2) {  // pairs of samples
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

/// Sum of the 8 Mag16 values y[0 .. 7] (`y` 2-byte aligned, the values' array 4-byte aligned):
/// four word loads, or three and a halfword at each end.
[[nodiscard]] inline std::uint32_t sum8(const Mag16* y) noexcept {
    const auto halves = [](std::uint32_t w) noexcept { return (w & 0xFFFFU) + (w >> 16U); };
    if ((reinterpret_cast<std::uintptr_t>(y) & 2U) == 0U) {
        const Mag16* a = kdetail::assume_aligned4(y);
        return halves(kdetail::load_u32(a)) + halves(kdetail::load_u32(a + 2)) +
               halves(kdetail::load_u32(a + 4)) + halves(kdetail::load_u32(a + 6));
    }
    const Mag16* a = kdetail::assume_aligned4(y + 1);
    return std::uint32_t{y[0]} + y[7] + halves(kdetail::load_u32(a)) +
           halves(kdetail::load_u32(a + 2)) + halves(kdetail::load_u32(a + 4));
}

/// True when some value of the band y[0 .. 7] (`y` 4-byte aligned; y[0 .. 11] are read) lies above
/// `t` (<= 65535) together with the value four samples on: per word of two samples
/// min(y[i], y[i + 4]) (a - max(a - c, 0)) tested with one UQSUB16, instead of a compare and a
/// branch per sample.
[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline bool band_has_candidates(const Mag16* y,
                                                                       std::uint32_t t) noexcept {
    const Mag16* const a = kdetail::assume_aligned4(y);
    const std::uint32_t tt = t * 0x00010001U;
    const auto over = [tt](std::uint32_t v, std::uint32_t ahead) noexcept {
        return uqsub16(v - uqsub16(v, ahead), tt);
    };
    const std::uint32_t w2 = kdetail::load_u32(a + 4);
    const std::uint32_t w3 = kdetail::load_u32(a + 6);
    return (over(kdetail::load_u32(a), w2) | over(kdetail::load_u32(a + 2), w3) |
            over(w2, kdetail::load_u32(a + 8)) | over(w3, kdetail::load_u32(a + 10))) != 0U;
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
    static_assert(supports_template_kt<Kt>, "packed kernels: K_t must be a power of two >= 4");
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

}  // namespace batdeck::packed

// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Cortex-M4F kernel of the reference chain (sqrtf magnitude -> Mag16 -> slow-time EMA -> first
/// crossing), four samples per loop iteration, shaped for the M4's DSP and FPU instructions. It
/// computes exactly what the portable loop of `EchoPipeline` computes (same contract as
/// kernel_sse2.hpp; the golden vectors prove it on an emulated STM32F405):
///
/// - LDRD brings two I/Q pairs; SMUAD forms q² + i² of each (CMSIS-DSP's trick; the one sum beyond
///   int32, 2^31 at both components -32768, is exact as the unsigned value it is);
/// - one VMOV moves two sums into the FPU, VCVT.F32.U32 converts them exactly as
///   `static_cast<float>(uint32)`, VSQRT is IEEE's correctly rounded root, and the fixed-point
///   VCVT.U16.F32 #1 is `to_mag16`: trunc(2 x) saturated at 65535; one VMOV brings both back;
/// - the EMA y + round_div<K_s>(x - y) runs on the packed state word of two samples: for odd K_s,
///   SMMLAR adds the rounded high word of d * round(2^32 / K_s) (the very formula of
///   `RoundDivider`) to the whole word, and SMMULR plus an add with LSL #16 updates the upper
///   half; no carry crosses the halves because every new value lies between its old value and
///   its input, so within 0 .. 65535. Powers of two use an add and an arithmetic shift;
/// - UQSUB16 of a new state word against the threshold in both halves is non-zero exactly when
///   one of its two values exceeds it; after the first crossing the threshold becomes 0xFFFF, so
///   the test stays in the loop (two UQSUB16 and an ORRS per four samples) and never fires again.
///
/// 42 instructions per four samples, no division anywhere. The fast loop needs a seeded filter
/// and 4-byte aligned buffers (`aligned()`: LDRD/STRD fault on unaligned addresses); the first
/// frame after a reset and an I/Q buffer without alignas(4) take a one-sample-per-step loop of the
/// same formulas (halfword loads, any alignment). So `EchoPipeline` calls this kernel for every
/// I/Q frame on the M4 and its portable loop is not linked into `process()`. On other machines
/// the helpers of profile/cortex_m4.hpp take their portable forms, and the host test suite runs
/// this same code against the portable loop.

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "batdeck/core/fixed.hpp"
#include "batdeck/core/iq_sample.hpp"
#include "batdeck/profile/cortex_m4.hpp"

namespace batdeck::kernel_cortex_m4 {

template <std::size_t Ks>
inline constexpr bool supports_ks = Ks >= 1 && Ks <= 1024 &&
                                    ((Ks % 2) == 1 ||
                                     detail::is_power_of_two(static_cast<std::uint32_t>(Ks)));

/// True when the kernel may run on these buffers (both 4-byte aligned).
[[nodiscard]] inline bool aligned(const IqSample* frame, const Mag16* state) noexcept {
    return ((reinterpret_cast<std::uintptr_t>(frame) | reinterpret_cast<std::uintptr_t>(state)) &
            3U) == 0U;
}

namespace kdetail {

template <class T>
[[nodiscard]] inline T* assume_aligned4(T* p) noexcept {
#if defined(__GNUC__) || defined(__clang__)
    return static_cast<T*>(__builtin_assume_aligned(p, 4));
#else
    return p;
#endif
}

inline constexpr std::size_t none = static_cast<std::size_t>(-1);

/// round(2^32 / K), as `RoundDivider` computes it; fits int32 for odd K >= 3.
template <std::size_t Ks>
inline constexpr std::int32_t multiplier = static_cast<std::int32_t>(
    ((std::int64_t{1} << 32) + static_cast<std::int64_t>(Ks / 2)) / static_cast<std::int64_t>(Ks));

/// round_div<Ks>(d) for |d| <= 65535 (the EMA's x - y).
template <std::size_t Ks>
[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline std::int32_t round_div(std::int32_t d) noexcept {
    if constexpr (Ks == 1) {
        return d;
    } else if constexpr ((Ks % 2) == 1) {
        return m4::smmulr(d, multiplier<Ks>);
    } else {
        constexpr unsigned s = batdeck::detail::log2_exact(static_cast<std::uint32_t>(Ks));
        return (d + static_cast<std::int32_t>(Ks / 2)) >> s;
    }
}

/// y + round_div<Ks>(x - y) for both halves of the packed state word `yy` (sample j low, j + 1
/// high) with the inputs x0, x1 (0 .. 65535).
template <std::size_t Ks>
[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline std::uint32_t
ema_pair(std::uint32_t yy, std::uint32_t x0, std::uint32_t x1) noexcept {
    if constexpr (Ks == 1) {
        return x0 | (x1 << 16U);
    } else {
        const auto y0 = static_cast<std::int32_t>(yy & 0xFFFFU);
        const auto y1 = static_cast<std::int32_t>(yy >> 16U);
        const std::int32_t d0 = static_cast<std::int32_t>(x0) - y0;
        const std::int32_t d1 = static_cast<std::int32_t>(x1) - y1;
        std::uint32_t low;  // yy with its low half updated
        if constexpr ((Ks % 2) == 1) {
            low = static_cast<std::uint32_t>(
                m4::smmlar(d0, multiplier<Ks>, static_cast<std::int32_t>(yy)));
        } else {
            low = yy + static_cast<std::uint32_t>(round_div<Ks>(d0));
        }
        return low + (static_cast<std::uint32_t>(round_div<Ks>(d1)) << 16U);
    }
}

[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline std::uint32_t load_u32(const void* p) noexcept {
    std::uint32_t w;
    std::memcpy(&w, p, sizeof w);
    return w;
}

BATDECK_M4_ALWAYS_INLINE inline void store_u32(void* p, std::uint32_t w) noexcept {
    std::memcpy(p, &w, sizeof w);
}

/// One sample the portable way (odd tails).
template <std::size_t Ks>
[[nodiscard]] inline Mag16 single(IqSample s, Mag16& y, bool seeded) noexcept {
    const std::uint32_t x = m4::mag16_from_sum(squared_magnitude(s));
    const std::int32_t prev = y;
    y = seeded ? static_cast<Mag16>(prev + round_div<Ks>(static_cast<std::int32_t>(x) - prev))
               : static_cast<Mag16>(x);
    return y;
}

}  // namespace kdetail

namespace kdetail {

/// One step of the seeded loop: two samples at `p`, their state word at `s`. Returns the new
/// state word (low half: sample j, high half: sample j + 1).
template <std::size_t Ks>
[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline std::uint32_t seeded_pair(const IqSample* p,
                                                                        Mag16* s) noexcept {
    std::uint64_t w;  // both I/Q pairs in one LDRD (the pointer is 4-byte aligned)
    std::memcpy(&w, p, sizeof w);
    std::uint32_t x0;
    std::uint32_t x1;
    m4::mag16_pair(m4::iq_square_sum(static_cast<std::uint32_t>(w)),
                   m4::iq_square_sum(static_cast<std::uint32_t>(w >> 32U)), x0, x1);
    const std::uint32_t yy = ema_pair<Ks>(load_u32(s), x0, x1);
    store_u32(s, yy);
    return yy;
}

/// The seeded loop over `steps` x 4 samples at `p` (state at `s`; steps >= 1). Returns the first
/// state element of the four-sample group holding the first value above `threshold`, or nullptr.
/// UQSUB16 of a new state word against the threshold in both halves is non-zero exactly when one
/// of its two values is above it; after the first hit the threshold becomes 0xFFFF, so the test
/// stays in the loop and never fires again.
template <std::size_t Ks>
[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline Mag16*
seeded_loop4(const IqSample* p, Mag16* s, std::size_t steps, Mag16 threshold) noexcept {
    std::uint32_t thr2 = std::uint32_t{threshold} * 0x00010001U;
    Mag16* found = nullptr;
#if defined(BATDECK_M4_VFP_ASM)
    if constexpr ((Ks % 2) == 1 && Ks > 1) {
        // The same operations as the portable loop below, scheduled by hand: built from the
        // helpers, GCC at -Os spills registers, splits the 64-bit loads and adds moves (about
        // 11.5 instructions per sample instead of 10.5).
        const IqSample* const end = p + 4 * steps;
        std::uint32_t w0;
        std::uint32_t w1;
        std::uint32_t w2;
        std::uint32_t w3;
        std::uint32_t ya;
        std::uint32_t yb;
        std::uint32_t t;
        __asm__ volatile(
            "1:\n\t"
            "ldrd    %[w0], %[w1], [%[p]], #8\n\t"  // two I/Q words (q low, i high) each
            "ldrd    %[w2], %[w3], [%[p]], #8\n\t"
            "smuad   %[w0], %[w0], %[w0]\n\t"  // q*q + i*i
            "smuad   %[w1], %[w1], %[w1]\n\t"
            "smuad   %[w2], %[w2], %[w2]\n\t"
            "smuad   %[w3], %[w3], %[w3]\n\t"
            "vmov    s12, s13, %[w0], %[w1]\n\t"
            "vmov    s14, s15, %[w2], %[w3]\n\t"
            "vcvt.f32.u32 s12, s12\n\t"  // (float) of the unsigned sum
            "vcvt.f32.u32 s13, s13\n\t"
            "vcvt.f32.u32 s14, s14\n\t"
            "vcvt.f32.u32 s15, s15\n\t"
            "vsqrt.f32 s12, s12\n\t"
            "vsqrt.f32 s13, s13\n\t"
            "vsqrt.f32 s14, s14\n\t"
            "vsqrt.f32 s15, s15\n\t"
            "vcvt.u16.f32 s12, s12, #1\n\t"  // to_mag16: trunc(2 x), saturated at 65535
            "vcvt.u16.f32 s13, s13, #1\n\t"
            "vcvt.u16.f32 s14, s14, #1\n\t"
            "vcvt.u16.f32 s15, s15, #1\n\t"
            "vmov    %[w0], %[w1], s12, s13\n\t"  // x0 .. x3
            "vmov    %[w2], %[w3], s14, s15\n\t"
            "ldrd    %[ya], %[yb], [%[s]]\n\t"  // state words: y0 | y1 << 16, y2 | y3 << 16
            "uxth    %[t], %[ya]\n\t"
            "sub     %[w0], %[w0], %[t]\n\t"            // d0 = x0 - y0
            "sub     %[w1], %[w1], %[ya], lsr #16\n\t"  // d1 = x1 - y1
            "smmlar  %[ya], %[w0], %[m], %[ya]\n\t"     // word + round(d0 / K)
            "smmulr  %[w1], %[w1], %[m]\n\t"            // round(d1 / K)
            "add     %[ya], %[ya], %[w1], lsl #16\n\t"
            "uxth    %[t], %[yb]\n\t"
            "sub     %[w2], %[w2], %[t]\n\t"
            "sub     %[w3], %[w3], %[yb], lsr #16\n\t"
            "smmlar  %[yb], %[w2], %[m], %[yb]\n\t"
            "smmulr  %[w3], %[w3], %[m]\n\t"
            "add     %[yb], %[yb], %[w3], lsl #16\n\t"
            "strd    %[ya], %[yb], [%[s]], #8\n\t"
            "uqsub16 %[w0], %[ya], %[thr]\n\t"  // non-zero: a value above the threshold
            "uqsub16 %[w1], %[yb], %[thr]\n\t"
            "orrs    %[w0], %[w0], %[w1]\n\t"
            "beq     2f\n\t"
            "sub     %[found], %[s], #8\n\t"  // the group just stored
            "mov     %[thr], #-1\n\t"         // test off: no half exceeds 0xFFFF
            "2:\n\t"
            "cmp     %[p], %[end]\n\t"
            "bne     1b"
            : [w0] "=&r"(w0), [w1] "=&r"(w1), [w2] "=&r"(w2), [w3] "=&r"(w3), [ya] "=&r"(ya),
              [yb] "=&r"(yb), [t] "=&r"(t), [p] "+r"(p), [s] "+r"(s), [thr] "+r"(thr2),
              [found] "+r"(found)
            : [m] "r"(multiplier<Ks>), [end] "r"(end)
            : "s12", "s13", "s14", "s15", "cc", "memory");
        return found;
    }
#endif
    do {
        const std::uint32_t a = seeded_pair<Ks>(p, s);
        const std::uint32_t b = seeded_pair<Ks>(p + 2, s + 2);
        if ((m4::uqsub16(a, thr2) | m4::uqsub16(b, thr2)) != 0U) {
            found = s;
            thr2 = 0xFFFFFFFFU;
        }
        p += 4;
        s += 4;
    } while (--steps != 0);
    return found;
}

/// Offset of the first value above the threshold in the state words at `s` (the rare path,
/// taken once per frame at most).
[[nodiscard]] inline std::size_t first_above(const Mag16* s, std::size_t n,
                                             Mag16 threshold) noexcept {
    std::size_t k = 0;
    while (k < n && s[k] <= threshold) { ++k; }
    return k;
}

}  // namespace kdetail

namespace kdetail {

/// Any alignment, seeded or not: one sample per step, I/Q read as two halfwords (no unaligned
/// word access), the same formulas.
template <std::size_t Ks, std::size_t Count>
inline std::size_t generic(const IqSample* frame, Mag16* state, bool seeded,
                           Mag16 threshold) noexcept {
    std::size_t first = none;
    for (std::size_t j = 0; j < Count; ++j) {
        const Mag16 v = single<Ks>(frame[j], state[j], seeded);
        if (v > threshold && first == none) { first = j; }
    }
    return first;
}

}  // namespace kdetail

/// Runs the chain over `Count` samples starting at the first sample after the mask. Updates
/// (or, when `seeded` is false, seeds) `state` and returns the offset of the first value above
/// `threshold`, or `no_crossing` (size_t(-1)). The fast path needs a seeded filter and 4-byte
/// aligned buffers (`aligned()`); any other call takes a one-sample-per-step loop of the same
/// formulas (the first frame after a reset, an I/Q buffer without alignas(4)).
template <std::size_t Ks, std::size_t Count>
inline std::size_t sqrtf_ema(const IqSample* frame, Mag16* state, bool seeded,
                             Mag16 threshold) noexcept {
    static_assert(supports_ks<Ks>, "kernel_cortex_m4: K_s must be odd or a power of two");
    static_assert(std::endian::native == std::endian::little,
                  "kernel_cortex_m4: packed I/Q words assume a little-endian machine");
    static_assert(Count >= 1, "kernel_cortex_m4: empty frame");
    if (!seeded || !aligned(frame, state)) {
        return kdetail::generic<Ks, Count>(frame, state, seeded, threshold);
    }
    const IqSample* const f = kdetail::assume_aligned4(frame);
    Mag16* const y = kdetail::assume_aligned4(state);

    constexpr std::size_t body = Count - Count % 2;
    constexpr std::size_t steps = body / 4;
    std::size_t first = kdetail::none;
    const IqSample* p = f;
    Mag16* s = y;
    if constexpr (steps > 0) {
        if (Mag16* const g = kdetail::seeded_loop4<Ks>(p, s, steps, threshold); g != nullptr) {
            first = static_cast<std::size_t>(g - y) + kdetail::first_above(g, 4, threshold);
        }
        p += 4 * steps;
        s += 4 * steps;
    }
    if constexpr (body % 4 != 0) {
        const std::uint32_t a = kdetail::seeded_pair<Ks>(p, s);
        if (first == kdetail::none &&
            m4::uqsub16(a, std::uint32_t{threshold} * 0x00010001U) != 0U) {
            first = static_cast<std::size_t>(s - y) + kdetail::first_above(s, 2, threshold);
        }
    }
    if constexpr (body < Count) {
        const Mag16 v = kdetail::single<Ks>(f[body], y[body], true);
        if (first == kdetail::none && v > threshold) { first = body; }
    }
    return first;
}

}  // namespace batdeck::kernel_cortex_m4

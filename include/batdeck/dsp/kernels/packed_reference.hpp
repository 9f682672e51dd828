// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Cortex-M4F kernels of the reference chain (`EchoPipeline` with Mag16 state and K_f = 1): the
/// slow-time EMA of every tracked sample and the first crossing of the threshold, for I/Q frames
/// (sqrtf magnitude) and for on-sensor amplitudes. Each computes exactly what the portable loop of
/// `EchoPipeline` computes; the host test suite runs their C++ forms (the portable helpers of
/// profile/cortex_m4.hpp) against it, and the golden image proves the assembly on an emulated
/// STM32F405. `dsp/kernels/reference.hpp` chooses them.
///
/// I/Q (`sqrtf_ema`), four samples per step:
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
/// On-sensor amplitudes (`amplitude_ema`), eight samples per block: LDM brings eight amplitudes
/// and LDM their four state words; UQADD16 a + a (saturated at 65535) is `to_mag16` of an integer
/// amplitude for both samples of a word; the EMA takes the two differences from the packed words
/// (d1 = x1 - y1 from the upper halves, d0 = (x - y) - d1 * 2^16 exactly), then the same SMMLAR /
/// SMMULR as above; STM stores the block. The loop tests every block (four UQSUB16 and three ORR)
/// until the first crossing and leaves it there; the rest of the frame takes the same blocks
/// without the test.
///
/// The fast loops need a seeded filter and 4-byte aligned buffers (`aligned4()`: LDRD, LDM and STM
/// fault on unaligned addresses); the first frame after a reset and a buffer without alignas(4)
/// take a one-sample-per-step loop of the same formulas (halfword loads, any alignment). No
/// division anywhere.

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "batdeck/core/fixed.hpp"
#include "batdeck/core/iq_sample.hpp"
#include "batdeck/dsp/kernels/packed.hpp"
#include "batdeck/profile/cortex_m4.hpp"

namespace batdeck::packed {

namespace kdetail {

/// One sample the portable way (odd tails, the one-sample loops): y + round_div<Ks>(x - y), or x
/// when the filter is not seeded.
template <std::size_t Ks>
[[nodiscard]] inline Mag16 ema_one(std::uint32_t x, Mag16& y, bool seeded) noexcept {
    const std::int32_t prev = y;
    y = seeded ? static_cast<Mag16>(prev + round_div<Ks>(static_cast<std::int32_t>(x) - prev))
               : static_cast<Mag16>(x);
    return y;
}

/// The magnitude of one I/Q sample as the kernels compute it.
[[nodiscard]] inline std::uint32_t mag16_of(IqSample s) noexcept {
    return m4::mag16_from_sum(squared_magnitude(s));
}

/// The Mag16 value of one on-sensor amplitude.
[[nodiscard]] inline std::uint32_t mag16_of(std::uint16_t a) noexcept {
    return to_mag16(std::uint32_t{a});
}

/// Any alignment, seeded or not: one sample per step (I/Q read as two halfwords: no unaligned
/// word access), the same formulas.
template <std::size_t Ks, std::size_t Count, class Sample>
inline std::size_t generic(const Sample* frame, Mag16* state, bool seeded,
                           Mag16 threshold) noexcept {
    std::size_t first = none;
    for (std::size_t j = 0; j < Count; ++j) {
        const Mag16 v = ema_one<Ks>(mag16_of(frame[j]), state[j], seeded);
        if (v > threshold && first == none) { first = j; }
    }
    return first;
}

#if defined(BATDECK_M4_VFP_ASM)
// The hand-scheduled body of one group of four samples of the |iq| loop (36 instructions): two
// LDRD, SMUAD q² + i², VCVT.F32.U32, VSQRT, VCVT.U16.F32 #1 (to_mag16), the packed EMA on two
// state words, STRD. `seeded_loop4` adds the threshold test; the adaptive kernels use it as is.
#define BATDECK_K4_SQRTF_GROUP                                                                     \
    "ldrd    %[w0], %[w1], [%[p]], #8\n\t"                                                         \
    "ldrd    %[w2], %[w3], [%[p]], #8\n\t"                                                         \
    "smuad   %[w0], %[w0], %[w0]\n\t"                                                              \
    "smuad   %[w1], %[w1], %[w1]\n\t"                                                              \
    "smuad   %[w2], %[w2], %[w2]\n\t"                                                              \
    "smuad   %[w3], %[w3], %[w3]\n\t"                                                              \
    "vmov    s12, s13, %[w0], %[w1]\n\t"                                                           \
    "vmov    s14, s15, %[w2], %[w3]\n\t"                                                           \
    "vcvt.f32.u32 s12, s12\n\t"                                                                    \
    "vcvt.f32.u32 s13, s13\n\t"                                                                    \
    "vcvt.f32.u32 s14, s14\n\t"                                                                    \
    "vcvt.f32.u32 s15, s15\n\t"                                                                    \
    "vsqrt.f32 s12, s12\n\t"                                                                       \
    "vsqrt.f32 s13, s13\n\t"                                                                       \
    "vsqrt.f32 s14, s14\n\t"                                                                       \
    "vsqrt.f32 s15, s15\n\t"                                                                       \
    "vcvt.u16.f32 s12, s12, #1\n\t"                                                                \
    "vcvt.u16.f32 s13, s13, #1\n\t"                                                                \
    "vcvt.u16.f32 s14, s14, #1\n\t"                                                                \
    "vcvt.u16.f32 s15, s15, #1\n\t"                                                                \
    "vmov    %[w0], %[w1], s12, s13\n\t"                                                           \
    "vmov    %[w2], %[w3], s14, s15\n\t"                                                           \
    "ldrd    %[ya], %[yb], [%[s]]\n\t"                                                             \
    "uxth    %[t], %[ya]\n\t"                                                                      \
    "sub     %[w0], %[w0], %[t]\n\t"                                                               \
    "sub     %[w1], %[w1], %[ya], lsr #16\n\t"                                                     \
    "smmlar  %[ya], %[w0], %[m], %[ya]\n\t"                                                        \
    "smmulr  %[w1], %[w1], %[m]\n\t"                                                               \
    "add     %[ya], %[ya], %[w1], lsl #16\n\t"                                                     \
    "uxth    %[t], %[yb]\n\t"                                                                      \
    "sub     %[w2], %[w2], %[t]\n\t"                                                               \
    "sub     %[w3], %[w3], %[yb], lsr #16\n\t"                                                     \
    "smmlar  %[yb], %[w2], %[m], %[yb]\n\t"                                                        \
    "smmulr  %[w3], %[w3], %[m]\n\t"                                                               \
    "add     %[yb], %[yb], %[w3], lsl #16\n\t"                                                     \
    "strd    %[ya], %[yb], [%[s]], #8\n\t"
#endif  // BATDECK_M4_VFP_ASM

// The scratch registers of BATDECK_K4_SQRTF_GROUP (locals of the function that runs it), and
// its output operands (every asm statement that runs it lists them first).
#define BATDECK_K4_SQRTF_REGISTERS std::uint32_t w0, w1, w2, w3, ya, yb, t
#define BATDECK_K4_SQRTF_OUTPUTS                                                                   \
    [w0] "=&r"(w0), [w1] "=&r"(w1), [w2] "=&r"(w2), [w3] "=&r"(w3), [ya] "=&r"(ya),                \
        [yb] "=&r"(yb), [t] "=&r"(t)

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
        // helpers, GCC at -Os spills registers, splits the 64-bit loads and adds moves
        // (more instructions per sample than this body).
        const IqSample* const end = p + 4 * steps;
        BATDECK_K4_SQRTF_REGISTERS;
        __asm__ volatile(
            "1:\n\t"                            //
            BATDECK_K4_SQRTF_GROUP              // the |iq| and EMA body, then the test
            "uqsub16 %[w0], %[ya], %[thr]\n\t"  // non-zero: a value above the threshold
            "uqsub16 %[w1], %[yb], %[thr]\n\t"
            "orrs    %[w0], %[w0], %[w1]\n\t"
            "beq     2f\n\t"
            "sub     %[found], %[s], #8\n\t"  // the group just stored
            "mov     %[thr], #-1\n\t"         // test off: no half exceeds 0xFFFF
            "2:\n\t"
            "cmp     %[p], %[end]\n\t"
            "bne     1b"
            : BATDECK_K4_SQRTF_OUTPUTS, [p] "+r"(p), [s] "+r"(s), [thr] "+r"(thr2),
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

// What every reference-chain kernel needs of its shape (a compile error otherwise).
template <std::size_t Ks, std::size_t Count>
constexpr void check_chain() noexcept {
    static_assert(supports_ks<Ks>, "packed kernels: K_s must be odd or a power of two");
    static_assert(std::endian::native == std::endian::little,
                  "packed kernels: packed I/Q and amplitude words assume a little-endian machine");
    static_assert(Count >= 1, "packed kernels: empty frame");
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
    kdetail::check_chain<Ks, Count>();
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
        const Mag16 v = kdetail::ema_one<Ks>(kdetail::mag16_of(f[body]), y[body], true);
        if (first == kdetail::none && v > threshold) { first = body; }
    }
    return first;
}

// ---------------------------------------------------------------------------------------------
// On-sensor amplitudes (uint16 per sample, SonicLib's CH_OUTPUT_AMP).
// ---------------------------------------------------------------------------------------------

namespace kdetail {

/// Two amplitudes (the word at `a`) -> Mag16 (UQADD16 a + a: `to_mag16` of an integer amplitude,
/// saturated at 65535) -> the EMA of the state word at `s`; returns the new state word.
template <std::size_t Ks>
BATDECK_M4_ALWAYS_INLINE inline std::uint32_t amplitude_pair(const std::uint16_t* a,
                                                             Mag16* s) noexcept {
    const std::uint32_t w = load_u32(a);
    const std::uint32_t x = m4::uqadd16(w, w);
    const std::uint32_t yy = ema_pair<Ks>(load_u32(s), x & 0xFFFFU, x >> 16U);
    store_u32(s, yy);
    return yy;
}

/// Offset of the first value above the threshold (both halves of `thr2`) in the state words at
/// `s`, one of which holds such a value: a word test per pair, then its low half.
[[nodiscard]] inline std::size_t first_above_pairs(const Mag16* s, std::uint32_t thr2) noexcept {
    std::size_t k = 0;
    while (m4::uqsub16(load_u32(s + k), thr2) == 0U) { k += 2; }
    return (s[k] > (thr2 & 0xFFFFU)) ? k : k + 1;
}

#if defined(BATDECK_M4_ASM)
// One pair of samples: amplitude word x (after UQADD16) and state word y. d1 = x1 - y1 from the
// upper halves (LR), d0 = (x - y) - d1 * 2^16 (exact: |d0| < 2^16), then the EMA as in
// BATDECK_K4_SQRTF_GROUP (7 instructions).
#define BATDECK_K4_AMPLITUDE_PAIR(x, y)                                                            \
    "lsr     lr, " x ", #16\n\t"                                                                   \
    "sub     lr, lr, " y ", lsr #16\n\t"                                                           \
    "sub     " x ", " x ", " y "\n\t"                                                              \
    "sub     " x ", " x ", lr, lsl #16\n\t"                                                        \
    "smmlar  " y ", " x ", %[m], " y "\n\t"                                                        \
    "smmulr  lr, lr, %[m]\n\t"                                                                     \
    "add     " y ", " y ", lr, lsl #16\n\t"
// Eight samples: LDM of four amplitude words (r4-r7) and of their state words (r8-r11), UQADD16,
// four pairs, STM (35 instructions).
#define BATDECK_K4_AMPLITUDE_BLOCK                                                                 \
    "ldmia   %[p]!, {r4-r7}\n\t"                                                                   \
    "ldm     %[s], {r8-r11}\n\t"                                                                   \
    "uqadd16 r4, r4, r4\n\t"                                                                       \
    "uqadd16 r5, r5, r5\n\t"                                                                       \
    "uqadd16 r6, r6, r6\n\t"                                                                       \
    "uqadd16 r7, r7, r7\n\t" BATDECK_K4_AMPLITUDE_PAIR("r4", "r8")                                 \
        BATDECK_K4_AMPLITUDE_PAIR("r5", "r9") BATDECK_K4_AMPLITUDE_PAIR("r6", "r10")               \
            BATDECK_K4_AMPLITUDE_PAIR("r7", "r11") "stmia   %[s]!, {r8-r11}\n\t"
// The block's four new state words against the threshold in both halves; to 8: on a crossing.
#define BATDECK_K4_AMPLITUDE_TEST                                                                  \
    "uqsub16 r4, r8, %[thr]\n\t"                                                                   \
    "uqsub16 r5, r9, %[thr]\n\t"                                                                   \
    "uqsub16 r6, r10, %[thr]\n\t"                                                                  \
    "uqsub16 r7, r11, %[thr]\n\t"                                                                  \
    "orr     r4, r4, r5\n\t"                                                                       \
    "orr     r6, r6, r7\n\t"                                                                       \
    "orrs    r4, r4, r6\n\t"                                                                       \
    "bne     8f\n\t"
// r7 is saved by hand: it is the frame pointer of builds that keep one, which may not name it as
// clobbered. The operands sit in r0-r3 and r12 (register variables), the block in r4-r11 and LR.
#define BATDECK_K4_AMPLITUDE_CLOBBERS                                                              \
    "r4", "r5", "r6", "r8", "r9", "r10", "r11", "lr", "cc", "memory"

/// The seeded blocks of eight samples from `p` (state at `s`), `Blocks` of them, four per loop
/// iteration (the first iteration enters at the block that leaves a multiple of four), each tested
/// against the threshold (both halves of `thr2`). Stops after the first block that holds a crossing
/// and returns true, `p` and `s` just past it; false after the last block.
template <std::size_t Ks, std::size_t Blocks>
BATDECK_M4_ALWAYS_INLINE inline bool amplitude_blocks_tested(const std::uint16_t*& p, Mag16*& s,
                                                             std::uint32_t thr2) noexcept {
    static_assert(Blocks >= 1 && (Ks % 2) == 1 && Ks > 1);
    register const std::uint16_t* rp __asm__("r0") = p;
    register Mag16* rs __asm__("r1") = s;
    register const std::uint16_t* rend __asm__("r2") = p + 8 * Blocks;
    register std::int32_t rm __asm__("r3") = multiplier<Ks>;
    register std::uint32_t rthr __asm__("r12") = thr2;
    __asm__ volatile("push    {r7}\n\t"
                     ".if     %c[rest] == 1\n\t"
                     "b       4f\n\t"
                     ".elseif %c[rest] == 2\n\t"
                     "b       3f\n\t"
                     ".elseif %c[rest] == 3\n\t"
                     "b       2f\n\t"
                     ".endif\n"
                     "1:\n\t" BATDECK_K4_AMPLITUDE_BLOCK BATDECK_K4_AMPLITUDE_TEST
                     "2:\n\t" BATDECK_K4_AMPLITUDE_BLOCK BATDECK_K4_AMPLITUDE_TEST
                     "3:\n\t" BATDECK_K4_AMPLITUDE_BLOCK BATDECK_K4_AMPLITUDE_TEST
                     "4:\n\t" BATDECK_K4_AMPLITUDE_BLOCK BATDECK_K4_AMPLITUDE_TEST
                     "cmp     %[p], %[end]\n\t"
                     "bne     1b\n\t"
                     "b       9f\n"
                     "8:\n\t"
                     "movs    %[m], #0\n"  // the crossing: m = 0 tells the caller
                     "9:\n\t"
                     "pop     {r7}"
                     : [p] "+r"(rp), [s] "+r"(rs), [m] "+r"(rm)
                     : [end] "r"(rend), [thr] "r"(rthr), [rest] "n"(Blocks % 4)
                     : BATDECK_K4_AMPLITUDE_CLOBBERS);
    p = rp;
    s = rs;
    return rm == 0;
}

/// The same blocks from `p` up to `end` without the test (after the first crossing).
template <std::size_t Ks>
BATDECK_M4_ALWAYS_INLINE inline void amplitude_blocks(const std::uint16_t* p, Mag16* s,
                                                      const std::uint16_t* end) noexcept {
    static_assert((Ks % 2) == 1 && Ks > 1);
    register const std::uint16_t* rp __asm__("r0") = p;
    register Mag16* rs __asm__("r1") = s;
    register const std::uint16_t* rend __asm__("r2") = end;
    register std::int32_t rm __asm__("r3") = multiplier<Ks>;
    __asm__ volatile("push    {r7}\n\t"
                     "cmp     %[p], %[end]\n\t"
                     "beq     9f\n"
                     "1:\n\t" BATDECK_K4_AMPLITUDE_BLOCK "cmp     %[p], %[end]\n\t"
                     "bne     1b\n"
                     "9:\n\t"
                     "pop     {r7}"
                     : [p] "+r"(rp), [s] "+r"(rs)
                     : [end] "r"(rend), [m] "r"(rm)
                     : BATDECK_K4_AMPLITUDE_CLOBBERS);
}
#undef BATDECK_K4_AMPLITUDE_CLOBBERS
#undef BATDECK_K4_AMPLITUDE_TEST
#undef BATDECK_K4_AMPLITUDE_BLOCK
#undef BATDECK_K4_AMPLITUDE_PAIR
#endif  // BATDECK_M4_ASM

}  // namespace kdetail

/// The reference chain over `Count` on-sensor amplitudes starting at the first sample after the
/// mask: to_mag16, the slow-time EMA (or, when `seeded` is false, the seeding) of `state`, and the
/// offset of the first value above `threshold`, or `no_crossing` (size_t(-1)). The fast path
/// needs a seeded filter and 4-byte aligned buffers (`aligned4()`); any other call takes a
/// one-sample-per-step loop of the same formulas.
template <std::size_t Ks, std::size_t Count>
inline std::size_t amplitude_ema(const std::uint16_t* amplitudes, Mag16* state, bool seeded,
                                 Mag16 threshold) noexcept {
    kdetail::check_chain<Ks, Count>();
    if (!seeded || !aligned4(amplitudes, state)) {
        return kdetail::generic<Ks, Count>(amplitudes, state, seeded, threshold);
    }
    const std::uint16_t* const a = kdetail::assume_aligned4(amplitudes);
    Mag16* const y = kdetail::assume_aligned4(state);
    const std::uint32_t thr2 = std::uint32_t{threshold} * 0x00010001U;
    std::size_t first = kdetail::none;
    std::size_t j = 0;
#if defined(BATDECK_M4_ASM)
    constexpr std::size_t blocks = Count / 8;
    if constexpr ((Ks % 2) == 1 && Ks > 1 && blocks >= 1) {
        const std::uint16_t* p = a;
        Mag16* s = y;
        if (kdetail::amplitude_blocks_tested<Ks, blocks>(p, s, thr2)) {
            first = static_cast<std::size_t>(s - y) - 8 + kdetail::first_above_pairs(s - 8, thr2);
            kdetail::amplitude_blocks<Ks>(p, s, a + 8 * blocks);
        }
        j = 8 * blocks;
    }
#endif
    for (; j + 2 <= Count; j += 2) {  // the pairs the assembly did not take
        const std::uint32_t yy = kdetail::amplitude_pair<Ks>(a + j, y + j);
        if (first == kdetail::none && m4::uqsub16(yy, thr2) != 0U) {
            first = j + kdetail::first_above(y + j, 2, threshold);
        }
    }
    if constexpr (Count % 2 == 1) {
        constexpr std::size_t last = Count - 1;
        const Mag16 v = kdetail::ema_one<Ks>(kdetail::mag16_of(a[last]), y[last], true);
        if (first == kdetail::none && v > threshold) { first = last; }
    }
    return first;
}

}  // namespace batdeck::packed

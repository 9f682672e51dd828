// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Cortex-M4F profile: the DSP and single-precision FPU instructions batdeck's M4 kernels are
/// built from, each with a portable definition of exactly the same result.
///
/// On an ARMv7E-M target (`__ARM_FEATURE_DSP`, hard-float single-precision VFP) every helper is one
/// instruction (two where a value must cross between the core and the FPU); elsewhere (the host,
/// a Cortex-M0/M3) the portable expression runs. The host test suite checks the portable forms
/// against batdeck's reference formulas, and the bare-metal golden image proves the instruction
/// forms bit-identical on an emulated STM32F405. Single precision only: no helper touches double.
///
/// | helper                | instruction(s)                          | result                         |
/// |-----------------------|-----------------------------------------|--------------------------------|
/// | `smuad(a, b)`         | SMUAD                                   | a.lo*b.lo + a.hi*b.hi (wraps)  |
/// | `iq_square_sum(w)`    | SMUAD w, w                              | q² + i² of a packed I/Q pair   |
/// | `smmulr(a, b)`        | SMMULR                                  | (a*b + 2^31) >> 32             |
/// | `smmlar(a, b, acc)`   | SMMLAR                                  | acc + ((a*b + 2^31) >> 32)     |
/// | `usat<B>(x)`          | USAT                                    | clamp(x, 0, 2^B - 1)           |
/// | `uqsub16(a, b)`       | UQSUB16                                 | per halfword max(a - b, 0)     |
/// | `umax16(a, b)`        | USUB16, SEL                             | per halfword unsigned max      |
/// | `qsub16(a, b)`        | QSUB16                                  | per halfword a - b saturated, signed |
/// | `shsub16(a, b)`       | SHSUB16                                 | per halfword floor((a - b) / 2), signed |
/// | `shadd16(a, b)`       | SHADD16                                 | per halfword floor((a + b) / 2), signed |
/// | `sadd16(a, b)`        | SADD16                                  | per halfword a + b (wraps)     |
/// | `uhsub16(a, b)`       | UHSUB16                                 | per halfword floor((a - b) / 2) of unsigned halves, as int16 |
/// | `uqadd8(a, b)`        | UQADD8                                  | per byte min(a + b, 255)       |
/// | `uqadd16(a, b)`       | UQADD16                                 | per halfword min(a + b, 65535) |
/// | `select_ge16(a, b, x, y)` | USUB16, SEL                         | per halfword a >= b (unsigned) ? x : y |
/// | `vsqrt(x)`            | VSQRT.F32                               | correctly rounded sqrt         |
/// | `mag16_from_sum(s)`   | VMOV, VCVT.F32.U32, VSQRT, VCVT.U16.F32 #1, VMOV | to_mag16(sqrtf((float)s)) |
/// | `mag16_pair(s0, s1)`  | the same on two samples, one VMOV each way | two Mag16 magnitudes         |
///
/// `mag16_from_sum` uses the fixed-point conversion VCVT.U16.F32 with one fraction bit: it
/// computes trunc(2 x) saturated to 0 .. 65535, which is `to_mag16(x)` for every non-negative x
/// (including the exact scaling by two), in one instruction.

#include <cstdint>

#include "batdeck/core/fixed.hpp"
#include "batdeck/profile/arch.hpp"

#if defined(__arm__) && defined(BATDECK_ARCH_ARM_DSP) && !defined(BATDECK_NO_ASM) &&               \
    (defined(__GNUC__) || defined(__clang__))
#define BATDECK_M4_ASM 1  // the instruction forms below are in use
#endif
#if defined(BATDECK_M4_ASM) && defined(BATDECK_ARCH_ARM_VFP_SP)
#define BATDECK_M4_VFP_ASM 1
#endif

/// Forces inlining where -Os would otherwise keep a call in a per-sample loop.
#if defined(__GNUC__) || defined(__clang__)
#define BATDECK_M4_ALWAYS_INLINE __attribute__((always_inline))
#else
#define BATDECK_M4_ALWAYS_INLINE
#endif

namespace batdeck::m4 {

/// True when the helpers compile to the M4's DSP instructions (false: portable forms).
inline constexpr bool uses_dsp_instructions =
#if defined(BATDECK_M4_ASM)
    true;
#else
    false;
#endif

/// True when the magnitude helpers use the FPU's VSQRT and fixed-point VCVT directly.
inline constexpr bool uses_vfp_instructions =
#if defined(BATDECK_M4_VFP_ASM)
    true;
#else
    false;
#endif

namespace detail {
[[nodiscard]] constexpr std::int32_t lo16(std::uint32_t w) noexcept {
    return static_cast<std::int16_t>(static_cast<std::uint16_t>(w & 0xFFFFU));
}
[[nodiscard]] constexpr std::int32_t hi16(std::uint32_t w) noexcept {
    return static_cast<std::int16_t>(static_cast<std::uint16_t>(w >> 16U));
}
}  // namespace detail

namespace portable {
// What the one-instruction helpers compute, in portable C++ (the forms every other machine runs).

[[nodiscard]] constexpr std::uint32_t halves(std::int32_t lo, std::int32_t hi) noexcept {
    return (static_cast<std::uint32_t>(lo) & 0xFFFFU) | (static_cast<std::uint32_t>(hi) << 16U);
}
[[nodiscard]] constexpr std::uint32_t smuad(std::uint32_t a, std::uint32_t b) noexcept {
    const auto lo = static_cast<std::uint32_t>(detail::lo16(a) * detail::lo16(b));
    const auto hi = static_cast<std::uint32_t>(detail::hi16(a) * detail::hi16(b));
    return lo + hi;
}
[[nodiscard]] constexpr std::int32_t smmulr(std::int32_t a, std::int32_t b) noexcept {
    return static_cast<std::int32_t>((std::int64_t{a} * b + (std::int64_t{1} << 31)) >> 32);
}
[[nodiscard]] constexpr std::uint32_t uqsub16(std::uint32_t a, std::uint32_t b) noexcept {
    const std::uint32_t alo = a & 0xFFFFU;
    const std::uint32_t blo = b & 0xFFFFU;
    const std::uint32_t ahi = a >> 16U;
    const std::uint32_t bhi = b >> 16U;
    return (alo > blo ? alo - blo : 0U) | ((ahi > bhi ? ahi - bhi : 0U) << 16U);
}
[[nodiscard]] constexpr std::uint32_t qsub16(std::uint32_t a, std::uint32_t b) noexcept {
    const auto sat = [](std::int32_t v) noexcept {
        return v > 32767 ? 32767 : (v < -32768 ? -32768 : v);
    };
    return halves(sat(detail::lo16(a) - detail::lo16(b)), sat(detail::hi16(a) - detail::hi16(b)));
}
[[nodiscard]] constexpr std::uint32_t shsub16(std::uint32_t a, std::uint32_t b) noexcept {
    return halves((detail::lo16(a) - detail::lo16(b)) >> 1,
                  (detail::hi16(a) - detail::hi16(b)) >> 1);
}
[[nodiscard]] constexpr std::uint32_t shadd16(std::uint32_t a, std::uint32_t b) noexcept {
    return halves((detail::lo16(a) + detail::lo16(b)) >> 1,
                  (detail::hi16(a) + detail::hi16(b)) >> 1);
}
[[nodiscard]] constexpr std::uint32_t sadd16(std::uint32_t a, std::uint32_t b) noexcept {
    return halves(detail::lo16(a) + detail::lo16(b), detail::hi16(a) + detail::hi16(b));
}
[[nodiscard]] constexpr std::uint32_t uhsub16(std::uint32_t a, std::uint32_t b) noexcept {
    const auto lo = static_cast<std::int32_t>(a & 0xFFFFU) - static_cast<std::int32_t>(b & 0xFFFFU);
    const auto hi = static_cast<std::int32_t>(a >> 16U) - static_cast<std::int32_t>(b >> 16U);
    return halves(lo >> 1, hi >> 1);
}
[[nodiscard]] constexpr std::uint32_t uqadd8(std::uint32_t a, std::uint32_t b) noexcept {
    std::uint32_t r = 0;
    for (unsigned k = 0; k < 32U; k += 8U) {
        const std::uint32_t v = ((a >> k) & 0xFFU) + ((b >> k) & 0xFFU);
        r |= (v > 0xFFU ? 0xFFU : v) << k;
    }
    return r;
}
[[nodiscard]] constexpr std::uint32_t uqadd16(std::uint32_t a, std::uint32_t b) noexcept {
    const std::uint32_t lo = (a & 0xFFFFU) + (b & 0xFFFFU);
    const std::uint32_t hi = (a >> 16U) + (b >> 16U);
    return (lo > 0xFFFFU ? 0xFFFFU : lo) | ((hi > 0xFFFFU ? 0xFFFFU : hi) << 16U);
}

}  // namespace portable

// `name(a, b)`: the DSP instruction of that name on two core registers (one assembly body for
// all of them), or its portable form.
#if defined(BATDECK_M4_ASM)
#define BATDECK_M4_DSP2_BODY(T, name)                                                              \
    T r;                                                                                           \
    __asm__(#name " %0, %1, %2" : "=r"(r) : "r"(a), "r"(b));                                       \
    return r;
#else
#define BATDECK_M4_DSP2_BODY(T, name) return portable::name(a, b);
#endif
#define BATDECK_M4_DSP2(T, name)                                                                   \
    [[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline T name(T a, T b) noexcept {                      \
        BATDECK_M4_DSP2_BODY(T, name)                                                              \
    }

/// SMUAD: signed 16x16 products of the low and of the high halves, summed. The only sum that
/// leaves the int32 range is 2^31 (both halves of both operands -32768); as an unsigned value
/// it is exact, so the result is returned unsigned.
BATDECK_M4_DSP2(std::uint32_t, smuad)
/// SMMULR: the rounded high word of the signed 64-bit product, (a * b + 2^31) >> 32.
BATDECK_M4_DSP2(std::int32_t, smmulr)
/// UQSUB16: per 16-bit half, max(a - b, 0). Non-zero exactly when some half of a exceeds the
/// same half of b: one instruction tests two Mag16 values against a threshold.
BATDECK_M4_DSP2(std::uint32_t, uqsub16)
/// QSUB16: per signed 16-bit half, a - b saturated to -32768 .. 32767.
BATDECK_M4_DSP2(std::uint32_t, qsub16)
/// SHSUB16: per signed 16-bit half, floor((a - b) / 2), exact (the difference has 17 bits).
BATDECK_M4_DSP2(std::uint32_t, shsub16)
/// SHADD16: per signed 16-bit half, floor((a + b) / 2), exact.
BATDECK_M4_DSP2(std::uint32_t, shadd16)
/// SADD16: per 16-bit half, a + b modulo 2^16 (exact whenever the sum fits the half).
BATDECK_M4_DSP2(std::uint32_t, sadd16)
/// UHSUB16: per unsigned 16-bit half, floor((a - b) / 2) of the (17-bit signed) difference, as an
/// int16 bit pattern: exact, whatever the order of a and b.
BATDECK_M4_DSP2(std::uint32_t, uhsub16)
/// UQADD8: per byte, the sum saturated at 255.
BATDECK_M4_DSP2(std::uint32_t, uqadd8)
/// UQADD16: per unsigned 16-bit half, the sum saturated at 65535.
BATDECK_M4_DSP2(std::uint32_t, uqadd16)

#undef BATDECK_M4_DSP2
#undef BATDECK_M4_DSP2_BODY

/// q² + i² of an I/Q pair read as one little-endian 32-bit word (q in the low half, SonicLib's
/// order): one SMUAD, as CMSIS-DSP's arm_cmplx_mag_q15. Equals `squared_magnitude`.
[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline std::uint32_t
iq_square_sum(std::uint32_t word) noexcept {
    return smuad(word, word);
}

// `name(a, b, acc)`: the accumulating DSP instruction of that name (one assembly body for both),
// or `portable`.
#if defined(BATDECK_M4_ASM)
#define BATDECK_M4_DSP3(T, name, portable)                                                         \
    [[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline T name(T a, T b, T acc) noexcept {               \
        T r;                                                                                       \
        __asm__(#name " %0, %1, %2, %3" : "=r"(r) : "r"(a), "r"(b), "r"(acc));                     \
        return r;                                                                                  \
    }
#else
#define BATDECK_M4_DSP3(T, name, portable)                                                         \
    [[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline T name(T a, T b, T acc) noexcept {               \
        return portable;                                                                           \
    }
#endif

/// SMMLAR: acc + smmulr(a, b) (modulo 2^32), one instruction.
BATDECK_M4_DSP3(std::int32_t, smmlar,
                static_cast<std::int32_t>(static_cast<std::uint32_t>(acc) +
                                          static_cast<std::uint32_t>(smmulr(a, b))))
/// SMLAD: acc + the signed 16x16 products of the low and of the high halves (modulo 2^32); with
/// b = 0x00010001 the sum of both halves of a, when both are below 32768.
BATDECK_M4_DSP3(std::uint32_t, smlad, acc + portable::smuad(a, b))

#undef BATDECK_M4_DSP3

/// USAT: x clamped to 0 .. 2^Bits - 1.
template <unsigned Bits>
[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline std::uint32_t usat(std::int32_t x) noexcept {
    static_assert(Bits >= 1 && Bits <= 31, "usat: 1 .. 31 bits");
#if defined(BATDECK_M4_ASM)
    std::uint32_t r;
    __asm__("usat %0, %1, %2" : "=r"(r) : "I"(Bits), "r"(x));
    return r;
#else
    constexpr std::int32_t top = static_cast<std::int32_t>((std::uint32_t{1} << Bits) - 1U);
    return static_cast<std::uint32_t>(x < 0 ? 0 : (x > top ? top : x));
#endif
}

/// USUB16 + SEL: the unsigned maximum of each 16-bit half (USUB16 sets the GE flags of the halves
/// where a >= b, SEL takes those halves from a and the others from b).
[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline std::uint32_t umax16(std::uint32_t a,
                                                                   std::uint32_t b) noexcept {
#if defined(BATDECK_M4_ASM)
    std::uint32_t r;
    __asm__("usub16 %0, %1, %2\n\t"
            "sel %0, %1, %2"
            : "=&r"(r)
            : "r"(a), "r"(b)
            : "cc");
    return r;
#else
    const std::uint32_t lo = (a & 0xFFFFU) >= (b & 0xFFFFU) ? (a & 0xFFFFU) : (b & 0xFFFFU);
    const std::uint32_t hi = (a >> 16U) >= (b >> 16U) ? (a >> 16U) : (b >> 16U);
    return lo | (hi << 16U);
#endif
}

/// USUB16 + SEL: per 16-bit half, (a >= b, unsigned) ? x : y.
[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline std::uint32_t
select_ge16(std::uint32_t a, std::uint32_t b, std::uint32_t x, std::uint32_t y) noexcept {
#if defined(BATDECK_M4_ASM)
    std::uint32_t r;
    __asm__("usub16 %0, %1, %2\n\t"
            "sel %0, %3, %4"
            : "=&r"(r)
            : "r"(a), "r"(b), "r"(x), "r"(y)
            : "cc");
    return r;
#else
    const std::uint32_t lo = (a & 0xFFFFU) >= (b & 0xFFFFU) ? x : y;
    const std::uint32_t hi = (a >> 16U) >= (b >> 16U) ? x : y;
    return (lo & 0xFFFFU) | (hi & 0xFFFF0000U);
#endif
}

/// VSQRT.F32: the correctly rounded single-precision square root.
[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline float vsqrt(float x) noexcept {
    return arch::sqrt_f32(x);
}

/// Mag16 magnitude of q² + i²: to_mag16(sqrtf((float)sum)), with the unsigned conversion (so
/// 2^31 converts exactly), VSQRT and the saturating fixed-point conversion trunc(2 x).
[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline std::uint32_t
mag16_from_sum(std::uint32_t sum) noexcept {
#if defined(BATDECK_M4_VFP_ASM)
    float f = static_cast<float>(sum);
    std::uint32_t r;
    __asm__("vsqrt.f32 %1, %1\n\t"
            "vcvt.u16.f32 %1, %1, #1\n\t"
            "vmov %0, %1"
            : "=r"(r), "+t"(f));
    return r;
#else
    return to_mag16(arch::sqrt_f32(static_cast<float>(sum)));
#endif
}

/// Two Mag16 magnitudes at once: on the M4 one VMOV moves both sums into the FPU and one moves
/// both results back (s14/s15, caller-saved).
BATDECK_M4_ALWAYS_INLINE inline void mag16_pair(std::uint32_t sum0, std::uint32_t sum1,
                                                std::uint32_t& mag0, std::uint32_t& mag1) noexcept {
#if defined(BATDECK_M4_VFP_ASM)
    __asm__("vmov s14, s15, %2, %3\n\t"
            "vcvt.f32.u32 s14, s14\n\t"
            "vcvt.f32.u32 s15, s15\n\t"
            "vsqrt.f32 s14, s14\n\t"
            "vsqrt.f32 s15, s15\n\t"
            "vcvt.u16.f32 s14, s14, #1\n\t"
            "vcvt.u16.f32 s15, s15, #1\n\t"
            "vmov %0, %1, s14, s15"
            : "=r"(mag0), "=r"(mag1)
            : "r"(sum0), "r"(sum1)
            : "s14", "s15");
#else
    mag0 = mag16_from_sum(sum0);
    mag1 = mag16_from_sum(sum1);
#endif
}

}  // namespace batdeck::m4

namespace batdeck {

/// Description of the Cortex-M4F profile (see profile.hpp for the one in use).
struct profile_cortex_m4 {
    static constexpr const char* name = "cortex-m4f";
    static constexpr bool dsp_instructions = m4::uses_dsp_instructions;
    static constexpr bool single_precision_fpu = m4::uses_vfp_instructions;
    static constexpr bool firmware = true;
};

}  // namespace batdeck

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

/// SMUAD: signed 16x16 products of the low and of the high halves, summed. The only sum that
/// leaves the int32 range is 2^31 (both halves of both operands -32768); as an unsigned value
/// it is exact, so the result is returned unsigned.
[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline std::uint32_t smuad(std::uint32_t a,
                                                                  std::uint32_t b) noexcept {
#if defined(BATDECK_M4_ASM)
    std::uint32_t r;
    __asm__("smuad %0, %1, %2" : "=r"(r) : "r"(a), "r"(b));
    return r;
#else
    const auto lo = static_cast<std::uint32_t>(detail::lo16(a) * detail::lo16(b));
    const auto hi = static_cast<std::uint32_t>(detail::hi16(a) * detail::hi16(b));
    return lo + hi;
#endif
}

/// q² + i² of an I/Q pair read as one little-endian 32-bit word (q in the low half, SonicLib's
/// order): one SMUAD, as CMSIS-DSP's arm_cmplx_mag_q15. Equals `squared_magnitude`.
[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline std::uint32_t
iq_square_sum(std::uint32_t word) noexcept {
    return smuad(word, word);
}

/// SMMULR: the rounded high word of the signed 64-bit product, (a * b + 2^31) >> 32.
[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline std::int32_t smmulr(std::int32_t a,
                                                                  std::int32_t b) noexcept {
#if defined(BATDECK_M4_ASM)
    std::int32_t r;
    __asm__("smmulr %0, %1, %2" : "=r"(r) : "r"(a), "r"(b));
    return r;
#else
    return static_cast<std::int32_t>((std::int64_t{a} * b + (std::int64_t{1} << 31)) >> 32);
#endif
}

/// SMMLAR: acc + smmulr(a, b) (modulo 2^32), one instruction.
[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline std::int32_t smmlar(std::int32_t a, std::int32_t b,
                                                                  std::int32_t acc) noexcept {
#if defined(BATDECK_M4_ASM)
    std::int32_t r;
    __asm__("smmlar %0, %1, %2, %3" : "=r"(r) : "r"(a), "r"(b), "r"(acc));
    return r;
#else
    return static_cast<std::int32_t>(static_cast<std::uint32_t>(acc) +
                                     static_cast<std::uint32_t>(smmulr(a, b)));
#endif
}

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

/// UQSUB16: per 16-bit half, max(a - b, 0). Non-zero exactly when some half of a exceeds the
/// same half of b: one instruction tests two Mag16 values against a threshold.
[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline std::uint32_t uqsub16(std::uint32_t a,
                                                                    std::uint32_t b) noexcept {
#if defined(BATDECK_M4_ASM)
    std::uint32_t r;
    __asm__("uqsub16 %0, %1, %2" : "=r"(r) : "r"(a), "r"(b));
    return r;
#else
    const std::uint32_t alo = a & 0xFFFFU;
    const std::uint32_t blo = b & 0xFFFFU;
    const std::uint32_t ahi = a >> 16U;
    const std::uint32_t bhi = b >> 16U;
    return (alo > blo ? alo - blo : 0U) | ((ahi > bhi ? ahi - bhi : 0U) << 16U);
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

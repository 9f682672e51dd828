// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// The few machine-level primitives whose exact result must not depend on compiler flags.
///
/// Firmware and host run the same code and must agree bit for bit, so the float primitives
/// here are the IEEE-754 single-precision operations themselves (correctly rounded), issued
/// so that neither `-fmath-errno` nor FMA contraction can change them.

#include <cmath>
#include <cstdint>

#include "batdeck/profile/user.hpp"

#if defined(__SSE2__) && !defined(BATDECK_NO_SIMD)
#include <emmintrin.h>
#define BATDECK_ARCH_SSE2 1
#endif

#if defined(__arm__) && defined(__ARM_FP) && ((__ARM_FP & 4) != 0)
#define BATDECK_ARCH_ARM_VFP_SP 1  // single-precision VFP: Cortex-M4F, Cortex-M7
#endif

#if defined(__ARM_FEATURE_DSP) && (__ARM_FEATURE_DSP == 1)
#define BATDECK_ARCH_ARM_DSP 1  // SMUAD, SMMULR, USAT: Cortex-M4, M7, M33 with DSP
#endif

namespace batdeck::arch {

/// Correctly rounded single-precision square root (IEEE-754 requires it), without errno
/// handling: the argument is never negative where batdeck calls it.
[[nodiscard]] inline float sqrt_f32(float x) noexcept {
#if defined(BATDECK_ARCH_ARM_VFP_SP) && (defined(__GNUC__) || defined(__clang__))
    float r;
    __asm__("vsqrt.f32 %0, %1" : "=t"(r) : "t"(x));
    return r;
#elif defined(BATDECK_ARCH_SSE2)
    return _mm_cvtss_f32(_mm_sqrt_ss(_mm_set_ss(x)));
#else
    return std::sqrt(x);
#endif
}

/// Makes the compiler materialise (round) a float product before it is added to anything.
/// GNU mode and the Crazyflie's flags allow FMA contraction on the M4 (VFMA), which rounds
/// once instead of twice and would make firmware and host disagree.
[[nodiscard]] inline float rounded(float x) noexcept {
#if (defined(__GNUC__) || defined(__clang__)) && defined(BATDECK_ARCH_ARM_VFP_SP)
    __asm__("" : "+t"(x));
#elif (defined(__GNUC__) || defined(__clang__)) && (defined(__FMA__) || defined(__aarch64__))
#if defined(__aarch64__)
    __asm__("" : "+w"(x));
#else
    __asm__("" : "+x"(x));
#endif
#endif
    return x;
}

/// i² + q² of a pair stored as one 32-bit word (q in the low half), as SMUAD computes it.
/// The sum is at most 2^31 and always fits the unsigned result.
[[nodiscard]] inline std::uint32_t dual_square_sum(std::int16_t q, std::int16_t i) noexcept {
    const auto qq = static_cast<std::uint32_t>(std::int32_t{q} * std::int32_t{q});
    const auto ii = static_cast<std::uint32_t>(std::int32_t{i} * std::int32_t{i});
    return qq + ii;
}

}  // namespace batdeck::arch

// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Host profile (x86-64, AArch64 Linux/macOS/Windows tools, tests, benchmarks): the portable
/// code paths plus the SIMD kernels chosen by profile/arch.hpp (SSE2, AVX2 at run time). It has
/// nothing the Cortex-M4 profile lacks in results: both compute identical bits.

#include "batdeck/profile/arch.hpp"

namespace batdeck {

/// Description of the host profile (see profile.hpp for the one in use).
struct profile_host {
    static constexpr const char* name = "host";
#if defined(BATDECK_ARCH_SSE2)
    static constexpr bool sse2 = true;
#else
    static constexpr bool sse2 = false;
#endif
    static constexpr bool dsp_instructions = false;
    static constexpr bool single_precision_fpu = false;
    static constexpr bool firmware = false;
};

}  // namespace batdeck

// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Chooses the machine profile: `batdeck::active_profile` is `profile_cortex_m4` on an ARMv7E-M
/// target with the DSP extension (Cortex-M4F on the Crazyflie), `profile_host` everywhere else.
///
/// `BATDECK_PROFILE_HOST` forces the host profile. Settings go in `batdeck_user_profile.hpp`
/// (profile/user.hpp), which every configurable header includes.

#include "batdeck/profile/arch.hpp"
#include "batdeck/profile/assert.hpp"

#if defined(BATDECK_ARCH_ARM_DSP) && !defined(BATDECK_PROFILE_HOST)
#include "batdeck/profile/cortex_m4.hpp"
#define BATDECK_PROFILE_CORTEX_M4 1
#else
#include "batdeck/profile/host.hpp"
#endif

namespace batdeck {

/// \typedef active_profile
/// The machine profile of this build: profile_cortex_m4 on ARMv7E-M with DSP, else
/// profile_host.
#if defined(BATDECK_PROFILE_CORTEX_M4)
using active_profile = profile_cortex_m4;
#else
using active_profile = profile_host;
#endif

}  // namespace batdeck

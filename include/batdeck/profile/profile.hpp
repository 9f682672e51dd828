// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Chooses the machine profile: `batdeck::active_profile` is `profile_cortex_m4` on an ARMv7E-M
/// target with the DSP extension (Cortex-M4F on the Crazyflie), `profile_host` everywhere else.
///
/// A project can put its settings (e.g. `#define BATDECK_ASSERT_POLICY ...`) in a header named
/// `batdeck_user_profile.hpp` on its include path; it is included first when it exists (as ETL
/// does with etl_profile.h). `BATDECK_PROFILE_HOST` forces the host profile.

#if defined(__has_include)
#if __has_include(<batdeck_user_profile.hpp>)
#include <batdeck_user_profile.hpp>
#endif
#endif

#include "batdeck/profile/arch.hpp"
#include "batdeck/profile/assert.hpp"

#if defined(BATDECK_ARCH_ARM_DSP) && !defined(BATDECK_PROFILE_HOST)
#include "batdeck/profile/cortex_m4.hpp"
#define BATDECK_PROFILE_CORTEX_M4 1
#else
#include "batdeck/profile/host.hpp"
#endif

namespace batdeck {

#if defined(BATDECK_PROFILE_CORTEX_M4)
using active_profile = profile_cortex_m4;
#else
using active_profile = profile_host;
#endif

}  // namespace batdeck

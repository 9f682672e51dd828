// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// The user-profile hook: a project puts its settings (`BATDECK_NO_SIMD`, `BATDECK_NO_ASM`,
/// `BATDECK_ASSERT_POLICY`, ...) in a header named `batdeck_user_profile.hpp` on its include
/// path (as ETL does with etl_profile.h). Every header that reads one of these macros includes
/// this one first (profile/arch.hpp, profile/assert.hpp), so the settings reach all of them.

#if defined(__has_include)
#if __has_include(<batdeck_user_profile.hpp>)
#include <batdeck_user_profile.hpp>
#endif
#endif

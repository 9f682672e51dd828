// A project's user profile (tests/compile_fail/user_profile_reaches_the_library.cpp).
#pragma once
#define BATDECK_NO_SIMD 1
#define BATDECK_NO_ASM 1
#define BATDECK_TEST_USER_PROFILE_SEEN 1

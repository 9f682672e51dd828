// expect: the user profile reached the library
// Built with tests/compile_fail/user_profile on the include path: the pipeline's headers
// include batdeck_user_profile.hpp, so its BATDECK_NO_SIMD turns the SSE2 kernels off.
#include "batdeck/dsp/pipeline.hpp"

#if defined(BATDECK_TEST_USER_PROFILE_SEEN) && !defined(BATDECK_ARCH_SSE2)
#error "the user profile reached the library"
#endif

int main() { return 0; }

# CMake toolchain file: bare-metal arm-none-eabi for the STM32F405 (Cortex-M4F) of the Crazyflie 2.1.
#
#   cmake --preset m4                       (or)
#   cmake -S . -B build/m4 -DCMAKE_TOOLCHAIN_FILE=cmake/toolchain-arm-none-eabi-cortex-m4.cmake
#
# Debian 12: gcc-arm-none-eabi (GCC 12.2), libnewlib-arm-none-eabi, libstdc++-arm-none-eabi-newlib.
# The flags are the Crazyflie firmware's (-Os -Wall -Wdouble-promotion -Werror, the M4F FPU in
# hard-float ABI, section GC) plus what every batdeck image needs: no exceptions, no RTTI, no errno
# from sqrtf. Configuring the project with this file builds the bare-metal images under
# examples/stm32f405/ and bench/m4/ and skips everything host-only.
include_guard(GLOBAL)

set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(BATDECK_ARM_TRIPLE arm-none-eabi CACHE STRING "Cross toolchain prefix (arm-none-eabi)")
find_program(BATDECK_ARM_GCC NAMES ${BATDECK_ARM_TRIPLE}-gcc REQUIRED)
find_program(BATDECK_ARM_GXX NAMES ${BATDECK_ARM_TRIPLE}-g++ REQUIRED)
set(CMAKE_C_COMPILER "${BATDECK_ARM_GCC}")
set(CMAKE_CXX_COMPILER "${BATDECK_ARM_GXX}")
set(CMAKE_ASM_COMPILER "${BATDECK_ARM_GCC}")
find_program(CMAKE_OBJCOPY NAMES ${BATDECK_ARM_TRIPLE}-objcopy)
find_program(CMAKE_OBJDUMP NAMES ${BATDECK_ARM_TRIPLE}-objdump)
find_program(CMAKE_NM NAMES ${BATDECK_ARM_TRIPLE}-nm)
find_program(CMAKE_SIZE NAMES ${BATDECK_ARM_TRIPLE}-size)

# No executable can be linked without a linker script and startup code: test the compiler by
# building a static library instead.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

# Target and code generation (also used when linking, so that the right multilib is chosen).
set(BATDECK_M4_ARCH_FLAGS "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
# The Crazyflie's flags, then batdeck's requirements.
set(BATDECK_M4_COMMON_FLAGS
    "${BATDECK_M4_ARCH_FLAGS} -Wall -Wdouble-promotion -Werror -ffunction-sections -fdata-sections -fno-math-errno")

set(CMAKE_C_FLAGS_INIT "${BATDECK_M4_COMMON_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT "${BATDECK_M4_COMMON_FLAGS} -fno-exceptions -fno-rtti")
set(CMAKE_ASM_FLAGS_INIT "${BATDECK_M4_ARCH_FLAGS}")

# -Os for every build type (the Crazyflie builds with -Os and without NDEBUG); Debug and
# RelWithDebInfo add -g. Set as cache entries: CMake would otherwise append its own -O3/-O2/-O0 to
# *_INIT, and the last -O on the command line wins.
set(CMAKE_C_FLAGS_DEBUG "-Os -g" CACHE STRING "C flags, Debug (Cortex-M4)")
set(CMAKE_CXX_FLAGS_DEBUG "-Os -g" CACHE STRING "C++ flags, Debug (Cortex-M4)")
set(CMAKE_C_FLAGS_RELEASE "-Os" CACHE STRING "C flags, Release (Cortex-M4)")
set(CMAKE_CXX_FLAGS_RELEASE "-Os" CACHE STRING "C++ flags, Release (Cortex-M4)")
set(CMAKE_C_FLAGS_MINSIZEREL "-Os" CACHE STRING "C flags, MinSizeRel (Cortex-M4)")
set(CMAKE_CXX_FLAGS_MINSIZEREL "-Os" CACHE STRING "C++ flags, MinSizeRel (Cortex-M4)")
set(CMAKE_C_FLAGS_RELWITHDEBINFO "-Os -g" CACHE STRING "C flags, RelWithDebInfo (Cortex-M4)")
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-Os -g" CACHE STRING "C++ flags, RelWithDebInfo (Cortex-M4)")

# Linking (images only): newlib nano, no OS (nosys stubs), dead-section removal. Each image brings
# its own startup code and linker script (examples/stm32f405/), so no crt0.
set(CMAKE_EXE_LINKER_FLAGS_INIT
    "--specs=nano.specs --specs=nosys.specs -nostartfiles -Wl,--gc-sections")

# Find libraries and headers only in the cross environment, programs on the host.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)


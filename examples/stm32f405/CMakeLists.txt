# Bare-metal STM32F405 (Cortex-M4F) images, cross builds only (cmake --preset m4, see
# cmake/toolchain-arm-none-eabi-cortex-m4.cmake). Each image has its own startup code
# (startup.cpp: FPU on, .data/.bss, no global constructors) and linker script (stm32f405.ld), and
# talks to the emulator through semihosting (output, exit code).
#
#   batdeck_m4_golden       reference pipeline + OaController + SensingLoop over the golden
#                           vectors (tests/golden), every output checked bit for bit; the adaptive
#                           pipeline + controller over the adaptive sequence (outputs and state
#                           hash), and its kernels against its portable loops on generated frames
#   batdeck_m4_bad_selftest a deliberately bad image (heap, new, exceptions, RTTI, double) that the
#                           symbol check must flag
#
# ctest (preset m4):
#   m4.golden                      batdeck_m4_golden under qemu-system-arm -M netduinoplus2
#   m4.symbols.<image>             no heap, new/delete, __cxa_*, _Unwind_*, RTTI, double helpers
#   m4.symbols.selftest.flags_bad  the check flags every category in the bad image
#   m4.headers.self_contained      every firmware-safe header compiles alone for the M4

set(BATDECK_M4_DIR "${CMAKE_CURRENT_SOURCE_DIR}" CACHE INTERNAL "")
set(BATDECK_M4_LINKER_SCRIPT "${CMAKE_CURRENT_SOURCE_DIR}/stm32f405.ld" CACHE INTERNAL "")
set(BATDECK_M4_SYMBOL_CHECK "${CMAKE_CURRENT_SOURCE_DIR}/check_image_symbols.cmake"
    CACHE INTERNAL "")

find_program(BATDECK_QEMU_SYSTEM_ARM qemu-system-arm)
if(NOT CMAKE_NM)
    find_program(CMAKE_NM arm-none-eabi-nm REQUIRED)
endif()

add_library(batdeck_m4_startup OBJECT startup.cpp)
target_compile_features(batdeck_m4_startup PRIVATE cxx_std_20)
target_include_directories(batdeck_m4_startup PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")

# batdeck_add_m4_image(<name> SOURCES <src>... [LINK_OPTIONS <opt>...] [NO_SYMBOL_CHECK])
#   A bare-metal image <name>.elf linked with startup.cpp and stm32f405.ld, its size printed after
#   the build, a map file next to it, and (unless NO_SYMBOL_CHECK) the ctest m4.symbols.<name>.
function(batdeck_add_m4_image name)
    cmake_parse_arguments(PARSE_ARGV 1 arg "NO_SYMBOL_CHECK" "" "SOURCES;LINK_OPTIONS")
    add_executable(${name} ${arg_SOURCES} $<TARGET_OBJECTS:batdeck_m4_startup>)
    set_target_properties(${name} PROPERTIES SUFFIX ".elf" LINK_DEPENDS "${BATDECK_M4_LINKER_SCRIPT}")
    target_link_libraries(${name} PRIVATE batdeck::batdeck)
    # -g for objdump -l (scripts/m4-cost.sh names the source line of every division); it does not
    # change the generated code.
    target_compile_options(${name} PRIVATE -g)
    target_include_directories(${name} PRIVATE "${BATDECK_M4_DIR}" "${PROJECT_SOURCE_DIR}/tests")
    target_link_options(${name} PRIVATE "-T${BATDECK_M4_LINKER_SCRIPT}"
                        "-Wl,-Map=$<TARGET_FILE:${name}>.map" ${arg_LINK_OPTIONS})
    if(CMAKE_SIZE)
        add_custom_command(TARGET ${name} POST_BUILD
            COMMAND "${CMAKE_SIZE}" "$<TARGET_FILE:${name}>" VERBATIM)
    endif()
    if(NOT arg_NO_SYMBOL_CHECK)
        add_test(NAME m4.symbols.${name}
            COMMAND "${CMAKE_COMMAND}" "-DNM=${CMAKE_NM}" "-DIMAGE=$<TARGET_FILE:${name}>"
                    -P "${BATDECK_M4_SYMBOL_CHECK}")
        set_tests_properties(m4.symbols.${name} PROPERTIES LABELS "m4;symbols" TIMEOUT 60)
    endif()
endfunction()

# batdeck_add_qemu_test(<test name> <image target> [TIMEOUT <s>])
#   Runs the image under QEMU's STM32F405 board; the image's exit code is the test's result.
function(batdeck_add_qemu_test test image)
    cmake_parse_arguments(PARSE_ARGV 2 arg "" "TIMEOUT" "")
    if(NOT arg_TIMEOUT)
        set(arg_TIMEOUT 120)
    endif()
    if(BATDECK_QEMU_SYSTEM_ARM)
        add_test(NAME ${test}
            COMMAND "${BATDECK_QEMU_SYSTEM_ARM}" -M netduinoplus2 -nographic -monitor none
                    -semihosting-config enable=on,target=native -kernel "$<TARGET_FILE:${image}>")
    else()
        # no silent skip: the test fails and says why
        add_test(NAME ${test}
            COMMAND "${CMAKE_COMMAND}" -E echo
                    "qemu-system-arm not found: install it (scripts/setup-debian.sh)")
        set_tests_properties(${test} PROPERTIES WILL_FAIL OFF PASS_REGULAR_EXPRESSION "^$")
    endif()
    set_tests_properties(${test} PROPERTIES LABELS "m4;qemu" TIMEOUT ${arg_TIMEOUT})
endfunction()

# --- the golden image -----------------------------------------------------------------------
batdeck_add_m4_image(batdeck_m4_golden SOURCES golden_main.cpp)
batdeck_add_qemu_test(m4.golden batdeck_m4_golden TIMEOUT 300)

# --- the symbol check must be able to fail --------------------------------------------------
# Heap, operator new (with the exception runtime and RTTI it drags in) and double arithmetic.
# `end` (the heap start newlib's _sbrk needs) is defined for this image only: the real images
# have no heap and would not even link with malloc. Its exception runtime also brings a static
# constructor, which stm32f405.ld refuses unless __batdeck_allow_ctors is set (this image only).
batdeck_add_m4_image(batdeck_m4_bad_selftest SOURCES bad_image.cpp NO_SYMBOL_CHECK
                     LINK_OPTIONS "-Wl,--defsym=end=__bss_end" "-Wl,--defsym=__dso_handle=0"
                                  "-Wl,--defsym=__batdeck_allow_ctors=1")
set_source_files_properties(bad_image.cpp PROPERTIES COMPILE_OPTIONS "-fexceptions;-frtti")
add_test(NAME m4.symbols.selftest.flags_bad
    COMMAND "${CMAKE_COMMAND}" "-DNM=${CMAKE_NM}" "-DIMAGE=$<TARGET_FILE:batdeck_m4_bad_selftest>"
            "-DEXPECT_CATEGORIES=heap;new_delete;cxa;unwind;rtti;double" -P "${BATDECK_M4_SYMBOL_CHECK}")
set_tests_properties(m4.symbols.selftest.flags_bad PROPERTIES LABELS "m4;symbols" TIMEOUT 60)

# --- every firmware-safe header compiles alone for the M4 (the Crazyflie's flags) ------------
file(GLOB_RECURSE _m4_headers CONFIGURE_DEPENDS RELATIVE "${PROJECT_SOURCE_DIR}/include"
    "${PROJECT_SOURCE_DIR}/include/batdeck/*.hpp")
list(FILTER _m4_headers EXCLUDE REGEX "^batdeck/(host|sim)/")
list(SORT _m4_headers)
set(_m4_header_sources "")
foreach(header IN LISTS _m4_headers)
    set(source "${CMAKE_CURRENT_BINARY_DIR}/header_check/${header}.cpp")
    file(CONFIGURE OUTPUT "${source}" CONTENT
"// Generated by examples/stm32f405/CMakeLists.txt: <@header@> must compile alone for the M4.
#include <@header@>
#include <@header@>
" @ONLY)
    list(APPEND _m4_header_sources "${source}")
endforeach()
if(_m4_header_sources)
    add_library(batdeck_m4_header_check OBJECT ${_m4_header_sources})
    target_link_libraries(batdeck_m4_header_check PRIVATE batdeck::batdeck)
    target_compile_options(batdeck_m4_header_check PRIVATE -Wextra)
    add_test(NAME m4.headers.self_contained
        COMMAND "${CMAKE_COMMAND}" --build "${CMAKE_BINARY_DIR}" --target batdeck_m4_header_check)
    set_tests_properties(m4.headers.self_contained PROPERTIES LABELS "m4;headers" TIMEOUT 600)
endif()

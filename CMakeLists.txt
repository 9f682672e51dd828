cmake_minimum_required(VERSION 3.25)

# The version's single source is include/batdeck/version.hpp (firmware builds without CMake see
# it too); docs/compatibility.md says what each number means.
file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/include/batdeck/version.hpp" _batdeck_version_lines
     REGEX "^#define BATDECK_VERSION_(MAJOR|MINOR|PATCH|STRING) ")
foreach(_part IN ITEMS MAJOR MINOR PATCH)
    string(REGEX MATCH "BATDECK_VERSION_${_part} ([0-9]+)" _m "${_batdeck_version_lines}")
    if(NOT _m)
        message(FATAL_ERROR "include/batdeck/version.hpp: no BATDECK_VERSION_${_part}")
    endif()
    set(_batdeck_version_${_part} "${CMAKE_MATCH_1}")
endforeach()
set(_batdeck_version "${_batdeck_version_MAJOR}.${_batdeck_version_MINOR}.${_batdeck_version_PATCH}")
if(NOT _batdeck_version_lines MATCHES "BATDECK_VERSION_STRING \"${_batdeck_version}\"")
    message(FATAL_ERROR "include/batdeck/version.hpp: BATDECK_VERSION_STRING is not ${_batdeck_version}")
endif()

project(batdeck
    VERSION ${_batdeck_version}
    DESCRIPTION "Header-only ultrasonic echo processing for the Crazyflie (TDK ICU-30201)"
    LANGUAGES CXX)

# As a subdirectory, the including project sees batdeck_VERSION as with find_package.
if(NOT PROJECT_IS_TOP_LEVEL)
    set(batdeck_VERSION "${PROJECT_VERSION}" PARENT_SCOPE)
endif()

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(BatdeckWarnings)

# ---------------------------------------------------------------------------------------------
# Build type: Release by default for a top-level single-config build.
# ---------------------------------------------------------------------------------------------
get_property(_batdeck_multi_config GLOBAL PROPERTY GENERATOR_IS_MULTI_CONFIG)
if(PROJECT_IS_TOP_LEVEL AND NOT _batdeck_multi_config AND NOT CMAKE_BUILD_TYPE)
    message(STATUS "batdeck: no CMAKE_BUILD_TYPE given, using Release")
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
    set_property(CACHE CMAKE_BUILD_TYPE PROPERTY STRINGS Debug Release RelWithDebInfo MinSizeRel)
endif()

# ---------------------------------------------------------------------------------------------
# Options. Everything beyond the library target is on only when batdeck is the top-level project
# (a consumer doing add_subdirectory/FetchContent gets just the target).
# ---------------------------------------------------------------------------------------------
option(BATDECK_BUILD_TESTS "Build the unit tests and register the ctest checks" ${PROJECT_IS_TOP_LEVEL})
option(BATDECK_BUILD_BENCHMARKS "Build the Google Benchmark microbenchmarks" ${PROJECT_IS_TOP_LEVEL})
option(BATDECK_BUILD_EXAMPLES "Build the examples (batdeck-demo, ...)" ${PROJECT_IS_TOP_LEVEL})
option(BATDECK_BUILD_TOOLS "Build the host tools (batdeck-replay, batdeck-sim, ...)" ${PROJECT_IS_TOP_LEVEL})
option(BATDECK_INSTALL "Generate install and package-export rules" ${PROJECT_IS_TOP_LEVEL})
option(BATDECK_SANITIZE "Build tests and examples with AddressSanitizer + UBSan" OFF)
option(BATDECK_WARNINGS_AS_ERRORS "Add -Werror to the project's own targets" ON)
option(BATDECK_BUILD_DOCS "Add the batdeck_docs target (API reference, Doxygen)" ${PROJECT_IS_TOP_LEVEL})
option(BATDECK_BUILD_FUZZERS "Build the libFuzzer targets for the host readers (Clang only)" OFF)

# ---------------------------------------------------------------------------------------------
# Host vs. cross (firmware) builds.
# ---------------------------------------------------------------------------------------------
if(CMAKE_CROSSCOMPILING)
    # Cross build (e.g. arm-none-eabi for the STM32F405 / Cortex-M4F): googletest, Google
    # Benchmark and the host examples cannot run on the target, so they are skipped.
    # Firmware-side targets (bare-metal image, emulator runs, instruction-count harness) are
    # added here once the toolchain file exists.
    set(BATDECK_HOST_BUILD OFF)
    message(STATUS "batdeck: cross-compiling for ${CMAKE_SYSTEM_NAME}/${CMAKE_SYSTEM_PROCESSOR}; "
                   "host-only tests, benchmarks and examples are skipped")
    # Bare-metal STM32F405 / Cortex-M4F images (cmake/toolchain-arm-none-eabi-cortex-m4.cmake,
    # preset m4): golden vectors under QEMU, symbol checks, instruction-count harness. They link
    # batdeck::batdeck, which is defined below (target names resolve at generate time).
    if(PROJECT_IS_TOP_LEVEL AND CMAKE_SYSTEM_PROCESSOR MATCHES "^arm" AND
       CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
        option(BATDECK_BUILD_M4_IMAGES "Build the bare-metal Cortex-M4 images and their tests" ON)
        if(BATDECK_BUILD_M4_IMAGES)
            enable_testing()
            add_subdirectory(examples/stm32f405)
            add_subdirectory(bench/m4)
        endif()
    endif()
else()
    set(BATDECK_HOST_BUILD ON)
endif()

# ---------------------------------------------------------------------------------------------
# The library: one INTERFACE target, C++20, no compile options forced on consumers.
# ---------------------------------------------------------------------------------------------
include(GNUInstallDirs)

add_library(batdeck INTERFACE)
add_library(batdeck::batdeck ALIAS batdeck)
target_compile_features(batdeck INTERFACE cxx_std_20)
target_include_directories(batdeck INTERFACE
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

# The three wings. Each has its own include root, so a firmware header cannot reach host code
# (tests/CMakeLists.txt compiles every firmware header against include/ alone):
#   batdeck::batdeck  include/        firmware library: header-only, allocation-free
#   batdeck::host     host/include/   recording formats, replay port, runtime-shaped pipeline,
#                                     synthetic echoes (standard library only)
#   batdeck::sim      sim/include/    echo, ToF and flight simulator (Eigen 3.4)
add_library(batdeck_host INTERFACE)
add_library(batdeck::host ALIAS batdeck_host)
set_target_properties(batdeck_host PROPERTIES EXPORT_NAME host)
target_link_libraries(batdeck_host INTERFACE batdeck)
target_include_directories(batdeck_host INTERFACE
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/host/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

if(NOT TARGET Eigen3::Eigen)
    find_package(Eigen3 3.4 QUIET CONFIG)
endif()
if(TARGET Eigen3::Eigen)
    add_library(batdeck_sim INTERFACE)
    add_library(batdeck::sim ALIAS batdeck_sim)
    set_target_properties(batdeck_sim PROPERTIES EXPORT_NAME sim)
    target_link_libraries(batdeck_sim INTERFACE batdeck_host Eigen3::Eigen)
    target_include_directories(batdeck_sim INTERFACE
        $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/sim/include>
        $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
endif()

# ---------------------------------------------------------------------------------------------
# Host-only parts.
# ---------------------------------------------------------------------------------------------
if(BATDECK_HOST_BUILD)
    # The Python module (python/): on by default when Debian's Python headers, numpy and
    # pybind11 are found (off under the sanitizers: an instrumented module cannot be imported
    # by an uninstrumented interpreter).
    if(PROJECT_IS_TOP_LEVEL AND NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
        set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python of the batdeck module")
    endif()
    find_package(Python3 COMPONENTS Interpreter Development.Module NumPy QUIET)
    if(Python3_FOUND)
        find_package(pybind11 CONFIG QUIET)
    endif()
    set(_batdeck_python_default OFF)
    if(PROJECT_IS_TOP_LEVEL AND Python3_FOUND AND pybind11_FOUND AND NOT BATDECK_SANITIZE)
        set(_batdeck_python_default ON)
    endif()
    option(BATDECK_BUILD_PYTHON "Build the Python module batdeck (pybind11, numpy)"
           ${_batdeck_python_default})
    if(BATDECK_BUILD_PYTHON AND (NOT Python3_FOUND OR NOT pybind11_FOUND))
        message(FATAL_ERROR "BATDECK_BUILD_PYTHON needs the Python headers, numpy and "
                            "pybind11 (Debian: python3-dev python3-numpy pybind11-dev)")
    endif()
    if(BATDECK_BUILD_TESTS)
        enable_testing()
        add_subdirectory(tests)
        # golden-vector generator (tests/golden/generate_golden.cpp) and its regenerate target
        if(EXISTS "${PROJECT_SOURCE_DIR}/tests/golden/CMakeLists.txt")
            add_subdirectory(tests/golden)
        endif()
    endif()
    if(BATDECK_BUILD_BENCHMARKS)
        add_subdirectory(bench)
    endif()
    if(BATDECK_BUILD_TOOLS)
        add_subdirectory(tools)
    endif()
    if(BATDECK_BUILD_EXAMPLES)
        add_subdirectory(examples)
    endif()
    if(BATDECK_BUILD_PYTHON)
        add_subdirectory(python)
    endif()
    # the API reference (Doxygen): target batdeck_docs, ctest docs.api_reference
    if(BATDECK_BUILD_TESTS OR BATDECK_BUILD_DOCS)
        add_subdirectory(docs)
    endif()
    # libFuzzer targets of the recording readers (scripts/fuzz.sh); independent of the tests
    if(BATDECK_BUILD_FUZZERS)
        add_subdirectory(tests/fuzz)
    endif()
endif()

# ---------------------------------------------------------------------------------------------
# Install + package export (find_package(batdeck CONFIG)).
# ---------------------------------------------------------------------------------------------
if(BATDECK_INSTALL)
    include(CMakePackageConfigHelpers)
    set(BATDECK_CMAKE_INSTALL_DIR "${CMAKE_INSTALL_DATADIR}/cmake/batdeck"
        CACHE STRING "Install directory of the batdeck CMake package files")
    mark_as_advanced(BATDECK_CMAKE_INSTALL_DIR)

    foreach(wing_root IN ITEMS include host/include sim/include)
        install(DIRECTORY "${PROJECT_SOURCE_DIR}/${wing_root}/"
            DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}"
            FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h" PATTERN "*.inc")
    endforeach()

    install(TARGETS batdeck EXPORT batdeck-targets)
    install(EXPORT batdeck-targets
        FILE batdeck-targets.cmake
        NAMESPACE batdeck::
        DESTINATION "${BATDECK_CMAKE_INSTALL_DIR}")

    install(TARGETS batdeck_host EXPORT batdeck-host-targets)
    install(EXPORT batdeck-host-targets
        FILE batdeck-host-targets.cmake
        NAMESPACE batdeck::
        DESTINATION "${BATDECK_CMAKE_INSTALL_DIR}")

    if(TARGET batdeck_sim)
        install(TARGETS batdeck_sim EXPORT batdeck-sim-targets)
        install(EXPORT batdeck-sim-targets
            FILE batdeck-sim-targets.cmake
            NAMESPACE batdeck::
            DESTINATION "${BATDECK_CMAKE_INSTALL_DIR}")
    endif()

    configure_package_config_file(
        "${PROJECT_SOURCE_DIR}/cmake/batdeck-config.cmake.in"
        "${PROJECT_BINARY_DIR}/batdeck-config.cmake"
        INSTALL_DESTINATION "${BATDECK_CMAKE_INSTALL_DIR}")
    # docs/compatibility.md: before 1.0 a minor release may break the API, so 0.x packages
    # satisfy only requests for the same minor version; from 1.0 on, the same major version.
    if(PROJECT_VERSION_MAJOR EQUAL 0)
        set(_batdeck_compatibility SameMinorVersion)
    else()
        set(_batdeck_compatibility SameMajorVersion)
    endif()
    write_basic_package_version_file(
        "${PROJECT_BINARY_DIR}/batdeck-config-version.cmake"
        VERSION "${PROJECT_VERSION}"
        COMPATIBILITY ${_batdeck_compatibility}
        ARCH_INDEPENDENT)
    install(FILES
        "${PROJECT_BINARY_DIR}/batdeck-config.cmake"
        "${PROJECT_BINARY_DIR}/batdeck-config-version.cmake"
        DESTINATION "${BATDECK_CMAKE_INSTALL_DIR}")

    install(FILES "${PROJECT_SOURCE_DIR}/LICENSE" DESTINATION "${CMAKE_INSTALL_DOCDIR}")
endif()

# batdeck tests: unit tests (googletest) and the library-level checks, all under ctest.
#
#   batdeck_tests              every tests/<area>/**/*_test.cpp, one executable, one ctest test
#                              per gtest case (gtest_discover_tests)
#   headers.self_contained     every header compiles on its own (and twice); firmware-safe headers
#                              also with -fno-exceptions -fno-rtti; all of it is also part of `all`
#   headers.firmware_safe      cmake/check_firmware_headers.cmake over include/batdeck
#                              (+ .selftest.* cases proving the scan can fail)
#   compile_fail.<stem>        tests/compile_fail/<stem>.cpp must not compile; its first line is
#                              `// expect: <regex>`
#   consumer.*                 install + find_package, and add_subdirectory, of a tiny project

include(GoogleTest)
include(BatdeckCompileFail)

option(BATDECK_TEST_HEADERS "Header self-containment and firmware-safety checks" ON)
option(BATDECK_TEST_CONSUMER "Consumer (install/find_package/add_subdirectory) tests" ON)

set(BATDECK_INCLUDE_DIR "${PROJECT_SOURCE_DIR}/include")

# The three wings' headers, each relative to its own include root. Firmware headers are compiled
# against include/ alone, so one that reached host or simulator code would fail to compile.
function(batdeck_glob_headers out root)
    file(GLOB_RECURSE found CONFIGURE_DEPENDS RELATIVE "${root}" "${root}/batdeck/*.hpp")
    list(SORT found)
    set(${out} "${found}" PARENT_SCOPE)
endfunction()
batdeck_glob_headers(BATDECK_FIRMWARE_HEADERS "${BATDECK_INCLUDE_DIR}")
batdeck_glob_headers(BATDECK_HOST_HEADERS "${PROJECT_SOURCE_DIR}/host/include")
batdeck_glob_headers(BATDECK_SIM_HEADERS "${PROJECT_SOURCE_DIR}/sim/include")
set(BATDECK_HEADERS ${BATDECK_FIRMWARE_HEADERS} ${BATDECK_HOST_HEADERS})
if(BATDECK_SIM_HEADERS)
    if(NOT TARGET batdeck_sim)
        message(FATAL_ERROR "sim/include/batdeck/sim/ needs Eigen 3.4 (Debian: libeigen3-dev; "
                            "run scripts/setup-debian.sh)")
    endif()
    list(APPEND BATDECK_HEADERS ${BATDECK_SIM_HEADERS})
endif()

# Host-side code (tests, header checks) links every wing.
set(BATDECK_HOST_LIBRARY batdeck_host)
if(TARGET batdeck_sim)
    set(BATDECK_HOST_LIBRARY batdeck_sim)
endif()

# ---------------------------------------------------------------------------------------------
# Unit tests
# ---------------------------------------------------------------------------------------------
file(GLOB_RECURSE BATDECK_TEST_SOURCES CONFIGURE_DEPENDS RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}"
    "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
list(FILTER BATDECK_TEST_SOURCES EXCLUDE REGEX "^(consumer|compile|compile_fail)/")
list(SORT BATDECK_TEST_SOURCES)

if(BATDECK_TEST_SOURCES)
    find_package(GTest REQUIRED)
    add_executable(batdeck_tests ${BATDECK_TEST_SOURCES})
    target_link_libraries(batdeck_tests PRIVATE GTest::gtest_main ${BATDECK_HOST_LIBRARY})
    # tests may include shared helpers as "support/..." and find data next to their sources
    target_include_directories(batdeck_tests PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
    target_compile_definitions(batdeck_tests PRIVATE
        "BATDECK_TEST_SOURCE_DIR=\"${CMAKE_CURRENT_SOURCE_DIR}\"")
    batdeck_set_warnings(batdeck_tests)
    batdeck_set_sanitizers(batdeck_tests)
    # 900 s: the 20-seed rate tests take 10-20 s in Release and ~40x that under ASan + UBSan
    # (Debug); a hang still ends at the limit
    gtest_discover_tests(batdeck_tests
        DISCOVERY_TIMEOUT 60
        PROPERTIES LABELS unit TIMEOUT 900)
    # docs/results.md and the README hold the figures these seeded tests print (detector rates,
    # real-sensor profile, cross-talk: scripts/results.sh detectors writes them); the dev build
    # checks that they are current
    if(Python3_EXECUTABLE AND NOT BATDECK_SANITIZE)
        add_test(NAME results.tests_current
            COMMAND "${Python3_EXECUTABLE}" "${PROJECT_SOURCE_DIR}/scripts/results_tests.py"
                    --tests $<TARGET_FILE:batdeck_tests> --root "${PROJECT_SOURCE_DIR}" --check)
        set_tests_properties(results.tests_current PROPERTIES LABELS docs TIMEOUT 300)
        # the README's in-flight line holds the figures of docs/results.md's Table I section
        add_test(NAME results.flight_current
            COMMAND "${Python3_EXECUTABLE}" "${PROJECT_SOURCE_DIR}/scripts/results_flight.py"
                    --results "${PROJECT_SOURCE_DIR}/docs/results.md"
                    --readme "${PROJECT_SOURCE_DIR}/README.md" --check)
        set_tests_properties(results.flight_current PROPERTIES LABELS docs TIMEOUT 60)
    endif()
else()
    message(STATUS "batdeck: no tests/**/*_test.cpp yet, batdeck_tests skipped")
endif()

# ---------------------------------------------------------------------------------------------
# Header checks
# ---------------------------------------------------------------------------------------------
if(BATDECK_TEST_HEADERS AND BATDECK_HEADERS)
    set(check_flags -Wall -Wextra -Wconversion -Wdouble-promotion -Werror)
    set(host_sources "")
    set(firmware_sources "")
    foreach(header IN LISTS BATDECK_HEADERS)
        set(source "${CMAKE_CURRENT_BINARY_DIR}/header_check/${header}.cpp")
        # included twice: the header must also have an include guard / #pragma once
        file(CONFIGURE OUTPUT "${source}" CONTENT
"// Generated by tests/CMakeLists.txt: <@header@> must compile on its own.
#include <@header@>
#include <@header@>
" @ONLY)
        list(APPEND host_sources "${source}")
        list(FIND BATDECK_FIRMWARE_HEADERS "${header}" at)
        if(at GREATER -1)
            list(APPEND firmware_sources "${source}")
        endif()
    endforeach()
    # a TU that includes every header, linked with all others: catches non-inline definitions
    set(link_main "${CMAKE_CURRENT_BINARY_DIR}/header_check/all_headers_main.cpp")
    list(TRANSFORM BATDECK_HEADERS PREPEND "#include <" OUTPUT_VARIABLE all_includes)
    list(TRANSFORM all_includes APPEND ">")
    list(JOIN all_includes "\n" all_includes)
    file(CONFIGURE OUTPUT "${link_main}" CONTENT
"// Generated by tests/CMakeLists.txt: every header in one TU, linked with the per-header TUs.
@all_includes@

int main() { return 0; }
" @ONLY)

    if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
        set(no_exceptions -fno-exceptions -fno-rtti)
    else()
        set(check_flags /W4 /WX)
        set(no_exceptions /EHs-c- /GR-)
    endif()

    add_library(batdeck_header_check OBJECT ${host_sources})
    target_link_libraries(batdeck_header_check PRIVATE ${BATDECK_HOST_LIBRARY})
    target_compile_options(batdeck_header_check PRIVATE ${check_flags})

    add_executable(batdeck_header_link_check "${link_main}")
    target_link_libraries(batdeck_header_link_check PRIVATE batdeck_header_check
                                                            ${BATDECK_HOST_LIBRARY})
    target_compile_options(batdeck_header_link_check PRIVATE ${check_flags})

    set(build_targets batdeck_header_check batdeck_header_link_check)
    if(firmware_sources)
        add_library(batdeck_header_check_firmware OBJECT ${firmware_sources})
        target_link_libraries(batdeck_header_check_firmware PRIVATE batdeck)
        target_compile_options(batdeck_header_check_firmware PRIVATE ${check_flags} ${no_exceptions})
        add_dependencies(batdeck_header_check batdeck_header_check_firmware)
    endif()

    add_test(NAME headers.self_contained
        COMMAND "${CMAKE_COMMAND}" --build "${CMAKE_BINARY_DIR}" --config $<CONFIG>
                --target ${build_targets})
    set_tests_properties(headers.self_contained PROPERTIES LABELS headers TIMEOUT 900)
endif()

if(BATDECK_TEST_HEADERS AND BATDECK_FIRMWARE_HEADERS)
    set(checker "${PROJECT_SOURCE_DIR}/cmake/check_firmware_headers.cmake")
    add_test(NAME headers.firmware_safe
        COMMAND "${CMAKE_COMMAND}" "-DINCLUDE_DIR=${BATDECK_INCLUDE_DIR}" -P "${checker}")
    set_tests_properties(headers.firmware_safe PROPERTIES LABELS headers TIMEOUT 300)
    add_test(NAME headers.kernel_layer
        COMMAND "${CMAKE_COMMAND}" "-DINCLUDE_DIR=${BATDECK_INCLUDE_DIR}"
                -P "${PROJECT_SOURCE_DIR}/cmake/check_kernel_layer.cmake")
    set_tests_properties(headers.kernel_layer PROPERTIES LABELS headers TIMEOUT 120)
    # its self-test: a pipeline header with an #if and one that names m4:: must fail it
    set(_kl "${CMAKE_CURRENT_BINARY_DIR}/kernel_layer_selftest")
    file(CONFIGURE OUTPUT "${_kl}/batdeck/dsp/picks.hpp"
         CONTENT "#pragma once\n#if defined(__ARM_ARCH)\ninline int f() { return 1\; }\n#endif\n")
    file(CONFIGURE OUTPUT "${_kl}/batdeck/dsp/names.hpp"
         CONTENT "#pragma once\ninline unsigned g(unsigned a) { return m4::uqsub16(a, a)\; }\n")
    add_test(NAME headers.kernel_layer.selftest.flags_bad
        COMMAND "${CMAKE_COMMAND}" "-DINCLUDE_DIR=${_kl}"
                -P "${PROJECT_SOURCE_DIR}/cmake/check_kernel_layer.cmake")
    set_tests_properties(headers.kernel_layer.selftest.flags_bad PROPERTIES LABELS headers
        TIMEOUT 120 PASS_REGULAR_EXPRESSION "names.hpp:2: names the M4 layer.*picks.hpp:2: a preprocessor choice")

    # Self-test of the scanner on generated headers: each bad one must be flagged; the good one
    # (forbidden words only in comments, strings and host/sim headers) must pass.
    set(selftest "${CMAKE_CURRENT_BINARY_DIR}/firmware_check_selftest")
    # (";" is written <SC> so that the cases can live in a CMake list)
    set(bad_cases
        "host_include|#include <batdeck/host/log.hpp>"
        "sim_include|#include \"batdeck/sim/scene.hpp\""
        "iostream|#include <iostream>"
        "vector|#include <vector>"
        "string|#include <string>"
        "memory|#include <memory>"
        "functional|#include <functional>"
        "double|inline double twice(float x) { return 2.0 * x<SC> }"
        "throw|inline void fail() { throw 1<SC> }"
        "try|inline void f() { try { } catch (...) { } }"
        "new|inline int* make() { return new int(3)<SC> }"
        "delete|inline void drop(int* p) { delete p<SC> }"
        "delete_array|inline void drop(int* p) { delete[] p<SC> }"
        "malloc|inline void* get() { return malloc(4)<SC> }"
        "typeid|struct S { virtual ~S() = default<SC> }<SC> inline bool same(S& s) { return typeid(s) == typeid(S)<SC> }"
        "dynamic_cast|struct B { virtual ~B() = default<SC> }<SC> struct D : B {}<SC> inline D* down(B* b) { return dynamic_cast<D*>(b)<SC> }"
        "std_function|inline void call(std::function<void()> const& f) { f()<SC> }")
    foreach(case IN LISTS bad_cases)
        string(FIND "${case}" "|" bar)
        string(SUBSTRING "${case}" 0 ${bar} case_name)
        math(EXPR bar "${bar} + 1")
        string(SUBSTRING "${case}" ${bar} -1 case_code)
        string(REPLACE "<SC>" ";" case_code "${case_code}")
        file(CONFIGURE OUTPUT "${selftest}/bad/batdeck/${case_name}.hpp" CONTENT
"// self-test fixture: must be flagged
#pragma once
@case_code@
" @ONLY)
    endforeach()
    file(CONFIGURE OUTPUT "${selftest}/good/batdeck/clean.hpp" CONTENT [=[
// self-test fixture: must pass. double, throw, new int, malloc(, typeid, #include <vector>
#pragma once
#include <array>
#include <cstdint>
#include <string_view>
/* block comment: dynamic_cast, try { }, std::vector<int>, delete p;
   #include <iostream> */
namespace fixture {
inline constexpr std::string_view text = "double throw new int malloc( // not a comment";
inline constexpr char quote = '"';
inline constexpr const char* raw = R"x(throw new double "quoted" )x";
inline constexpr std::int32_t big = 1'000'000; // digit separators are not char literals
inline constexpr float doubled(float x) { return 2.0F * x; } /* double */
struct no_copy {
    no_copy() = default;
    no_copy(const no_copy&) = delete;
    no_copy& operator=(const no_copy&) = delete;
    std::array<std::int16_t, 4> newest{};  // identifiers containing new/double/free are fine
    int free_slots = 0;
    int renewed = 0;
};
static_assert(sizeof(double) == 8); // firmware-ok: the escape marker
} // namespace fixture
]=] @ONLY)
    file(CONFIGURE OUTPUT "${selftest}/good/batdeck/host/uses_heap.hpp" CONTENT
"// host-only headers are not scanned\n#pragma once\n#include <vector>\ninline std::vector<double> v;\n")
    add_test(NAME headers.firmware_safe.selftest.flags_bad
        COMMAND "${CMAKE_COMMAND}" "-DINCLUDE_DIR=${selftest}/bad" -DEXPECT_VIOLATIONS=ON
                -P "${checker}")
    add_test(NAME headers.firmware_safe.selftest.passes_good
        COMMAND "${CMAKE_COMMAND}" "-DINCLUDE_DIR=${selftest}/good" -P "${checker}")
    set_tests_properties(headers.firmware_safe.selftest.flags_bad
                         headers.firmware_safe.selftest.passes_good
        PROPERTIES LABELS headers TIMEOUT 120)
endif()

# ---------------------------------------------------------------------------------------------
# Compile-fail tests: tests/compile_fail/<stem>.cpp, first line `// expect: <regex>`
# ---------------------------------------------------------------------------------------------
file(GLOB BATDECK_COMPILE_FAIL_SOURCES CONFIGURE_DEPENDS
    "${CMAKE_CURRENT_SOURCE_DIR}/compile_fail/*.cpp")
list(SORT BATDECK_COMPILE_FAIL_SOURCES)
foreach(source IN LISTS BATDECK_COMPILE_FAIL_SOURCES)
    file(READ "${source}" head LIMIT 4096)
    if(NOT head MATCHES "^//[ \t]*expect:[ \t]*([^\r\n]*)")
        message(FATAL_ERROR "${source}: the first line must be `// expect: <regex>`")
    endif()
    string(STRIP "${CMAKE_MATCH_1}" regex)
    if(regex STREQUAL "")
        message(FATAL_ERROR "${source}: empty `// expect:` regex")
    endif()
    get_filename_component(stem "${source}" NAME_WE)
    set(extra_includes "")
    if(TARGET batdeck_sim)
        get_target_property(eigen_includes Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
        list(APPEND extra_includes ${eigen_includes})
    endif()
    if(stem MATCHES "^user_profile_")  # a project's batdeck_user_profile.hpp on the path
        list(APPEND extra_includes "${CMAKE_CURRENT_SOURCE_DIR}/compile_fail/user_profile")
    endif()
    batdeck_add_compile_fail_test("compile_fail.${stem}" "${source}" "${regex}"
        INCLUDE_DIRECTORIES ${extra_includes})
endforeach()

# ---------------------------------------------------------------------------------------------
# Consumer tests
# ---------------------------------------------------------------------------------------------
if(BATDECK_TEST_CONSUMER AND BATDECK_INSTALL AND EXISTS "${BATDECK_INCLUDE_DIR}/batdeck/batdeck.hpp")
    set(driver "${PROJECT_SOURCE_DIR}/cmake/run_consumer_test.cmake")
    set(prefix "${CMAKE_BINARY_DIR}/consumer-prefix")
    set(common
        "-DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer"
        "-DGENERATOR=${CMAKE_GENERATOR}"
        "-DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}"
        "-DCXX_COMPILER=${CMAKE_CXX_COMPILER}"
        "-DCONFIG=$<CONFIG>")

    add_test(NAME consumer.install
        COMMAND "${CMAKE_COMMAND}" -DMODE=install "-DBUILD_DIR=${CMAKE_BINARY_DIR}"
                "-DPREFIX=${prefix}" "-DCONFIG=$<CONFIG>" "-DTOOLS=${BATDECK_BUILD_TOOLS}"
                "-DPYTHON=${BATDECK_BUILD_PYTHON}" -P "${driver}")
    set(_installed_checks consumer.find_package)
    if(BATDECK_BUILD_TOOLS)
        # the installed batdeck-replay on the installed example recording
        add_test(NAME consumer.installed_replay
            COMMAND "${CMAKE_COMMAND}" -DMODE=replay "-DPREFIX=${prefix}" -P "${driver}")
        list(APPEND _installed_checks consumer.installed_replay)
    endif()
    if(BATDECK_BUILD_PYTHON)
        # the installed Python module, imported from the prefix, on the installed example
        add_test(NAME consumer.installed_python
            COMMAND "${CMAKE_COMMAND}" -DMODE=python "-DPREFIX=${prefix}"
                    "-DPYTHON_EXECUTABLE=${Python3_EXECUTABLE}" -P "${driver}")
        list(APPEND _installed_checks consumer.installed_python)
    endif()
    add_test(NAME consumer.find_package
        COMMAND "${CMAKE_COMMAND}" -DMODE=consume -DCONSUMER_MODE=find_package ${common}
                "-DBINARY_DIR=${CMAKE_BINARY_DIR}/consumer-find_package" "-DPREFIX=${prefix}"
                -P "${driver}")
    add_test(NAME consumer.add_subdirectory
        COMMAND "${CMAKE_COMMAND}" -DMODE=consume -DCONSUMER_MODE=add_subdirectory ${common}
                "-DBINARY_DIR=${CMAKE_BINARY_DIR}/consumer-add_subdirectory"
                "-DBATDECK_SOURCE_DIR=${PROJECT_SOURCE_DIR}" -P "${driver}")

    set_tests_properties(consumer.install PROPERTIES FIXTURES_SETUP batdeck_installed)
    set_tests_properties(${_installed_checks} PROPERTIES FIXTURES_REQUIRED batdeck_installed)
    set_tests_properties(consumer.install consumer.add_subdirectory ${_installed_checks}
        PROPERTIES LABELS consumer TIMEOUT 600)
endif()

# ---------------------------------------------------------------------------------------------
# Runnable documentation: every block after a <!-- docs-example: NAME TARGET --> marker in
# README.md, docs/*.md and examples/crazyflie/README.md is a ctest docs.<file>.<NAME>
# (cmake/BatdeckDocsExamples.cmake); docs.blocks_marked fails on a block that is neither an
# example nor marked <!-- docs-not-run: REASON -->. The call is deferred to the end of the top-level directory, when the tools and the Python module
# exist.
# ---------------------------------------------------------------------------------------------
include(BatdeckDocsExamples)
file(GLOB BATDECK_DOCS_PAGES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/docs/*.md")
list(SORT BATDECK_DOCS_PAGES)
set(BATDECK_DOCS_PAGES "${PROJECT_SOURCE_DIR}/README.md" ${BATDECK_DOCS_PAGES}
    "${PROJECT_SOURCE_DIR}/examples/crazyflie/README.md")
cmake_language(EVAL CODE "cmake_language(DEFER DIRECTORY [[${PROJECT_SOURCE_DIR}]]
    CALL batdeck_docs_examples [[${BATDECK_DOCS_PAGES}]])")

# ---------------------------------------------------------------------------------------------
# batdeck-sim explore with both detectors (issue 7): the same flights with the fixed and the
# adaptive detector, the comparison on stdout and in report.md, results.csv with issue 6's
# six columns, results-adaptive.csv and detections.csv. batdeck-sim is defined later
# (tools/), the generator expression resolves it at generate time.
# ---------------------------------------------------------------------------------------------
if(TARGET batdeck_sim AND BATDECK_BUILD_TOOLS
   AND EXISTS "${PROJECT_SOURCE_DIR}/tools/sim/main.cpp")
    set(_sim_det_out "${CMAKE_CURRENT_BINARY_DIR}/sim-detector-out")
    # docs/results.md's cross-talk and paths tables as the seeded runs give them
    if(Python3_EXECUTABLE AND NOT BATDECK_SANITIZE)
        add_test(NAME results.spatial_current
            COMMAND "${Python3_EXECUTABLE}" "${PROJECT_SOURCE_DIR}/scripts/results_spatial.py"
                    current --sim $<TARGET_FILE:batdeck-sim>)
        set_tests_properties(results.spatial_current PROPERTIES LABELS docs TIMEOUT 300)
    endif()
    set(_sim_det_expect "${PROJECT_SOURCE_DIR}/cmake/run_and_expect.cmake")
    add_test(NAME sim.explore_detector_both
        COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-sim>
                "-DARGS=explore;--flights;2;--sensor;both;--detector;both;--seed;4;--max-time;12;--no-pictures;--out;${_sim_det_out}"
                -DEXPECT_EXIT=0
                "-DEXPECT_STDOUT=fixed \\(paper, 6000 LSB\\) detector.*adaptive \\(self-calibrating\\) detector.*Fixed vs adaptive, same flights.*phantom detections"
                "-DEXPECT_STDERR=\\[us-adaptive\\] flight.*wrote .*results.csv"
                -P "${_sim_det_expect}")
    # an output file of that run must match `regex`
    function(batdeck_sim_output_test name file regex)
        add_test(NAME ${name}
            COMMAND ${CMAKE_COMMAND} -DCOMMAND=${CMAKE_COMMAND}
                    "-DARGS=-E;cat;${_sim_det_out}/${file}" -DEXPECT_EXIT=0
                    "-DEXPECT_STDOUT=${regex}" -P "${_sim_det_expect}")
    endfunction()
    # results.csv keeps issue 6's six columns (fixed detector and ToF) plus issue 13's sensor
    # configuration; the adaptive flights have their own file with the same columns, the
    # detection scores theirs
    batdeck_sim_output_test(sim.results_csv_has_the_six_columns results.csv
        "^flight,sensor,time_s,distance_m,end,cause,configuration\n1,us,[^,\n]*,[^,\n]*,(crash|battery|time),[^,\n]*,us-front\n2,us,.*\n1,tof,[^,\n]*,[^,\n]*,(crash|battery|time),[^,\n]*,tof-front\n2,tof,")
    batdeck_sim_output_test(sim.results_adaptive_csv results-adaptive.csv
        "^flight,sensor,time_s,distance_m,end,cause,configuration\n1,us,[^\n]*,us-front\n2,us,[^\n]*,us-front\n$")
    batdeck_sim_output_test(sim.detections_csv_has_both_detectors detections.csv
        "^flight,sensor,detector,measurements,[^\n]*\n1,us,fixed,[0-9]+,.*\n1,us,adaptive,[0-9]+,")
    batdeck_sim_output_test(sim.report_compares_detectors report.md
        "### Fixed vs adaptive detector on the same flights.*\\| same flights \\| fixed \\(paper\\) \\| adaptive \\|")
    set_tests_properties(sim.explore_detector_both PROPERTIES FIXTURES_SETUP sim_detector_run)
    set(_sim_det_checks sim.results_csv_has_the_six_columns sim.results_adaptive_csv
        sim.detections_csv_has_both_detectors sim.report_compares_detectors)
    set_tests_properties(${_sim_det_checks} PROPERTIES FIXTURES_REQUIRED sim_detector_run)
    set_tests_properties(sim.explore_detector_both ${_sim_det_checks}
                         PROPERTIES LABELS sim TIMEOUT 300)

    # explore --sensors (issue 13): configurations on the same seeds, the comparison table, the
    # configuration column, an unknown configuration named
    set(_sim_sens_out "${CMAKE_CURRENT_BINARY_DIR}/sim-sensors-out")
    add_test(NAME sim.explore_sensors
        COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-sim>
                "-DARGS=explore;--flights;2;--sensors;us-front;us-front+multiranger;us-x4:all;--seed;2;--max-time;8;--out;${_sim_sens_out}"
                -DEXPECT_EXIT=0
                "-DEXPECT_STDOUT=Sensor configurations.*\\| us-front \\| 1 \\|.*\\| us-front\\+multiranger \\|.*\\| us-x4:all \\| 1 \\|"
                "-DEXPECT_STDERR=\\[us-x4:all\\] flight.*wrote results.csv and sensors.md"
                -P "${_sim_det_expect}")
    add_test(NAME sim.explore_sensors_csv
        COMMAND ${CMAKE_COMMAND} -DCOMMAND=${CMAKE_COMMAND}
                "-DARGS=-E;cat;${_sim_sens_out}/results.csv" -DEXPECT_EXIT=0
                "-DEXPECT_STDOUT=^flight,sensor,time_s,distance_m,end,cause,configuration\n1,us,[^\n]*,us-front\n2,us,[^\n]*,us-front\n1,us,[^\n]*,us-front\\+multiranger\n.*,us-x4:all\n$"
                -P "${_sim_det_expect}")
    set_tests_properties(sim.explore_sensors PROPERTIES FIXTURES_SETUP sim_sensors_run)
    set_tests_properties(sim.explore_sensors_csv PROPERTIES FIXTURES_REQUIRED sim_sensors_run)
    add_test(NAME sim.explore_sensors_unknown
        COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-sim>
                "-DARGS=explore;--sensors;us-x9;--out;${_sim_sens_out}-bad"
                -DEXPECT_EXIT=nonzero "-DEXPECT_STDERR=--sensors us-x9: unknown sensor configuration"
                -P "${_sim_det_expect}")
    set_tests_properties(sim.explore_sensors sim.explore_sensors_csv sim.explore_sensors_unknown
                         PROPERTIES LABELS sim TIMEOUT 300)
endif()

# libFuzzer targets for the host-side recording readers (host/include/batdeck/host/).
#
#   batdeck_fuzz_amplitude_csv   AmplitudeCsvReader  (+ write_amplitude_csv_row round trip)
#   batdeck_fuzz_iq_csv          IqCsvReader         (+ write_iq_csv_row round trip)
#   batdeck_fuzz_batdeck_log     BatdeckLogReader    (+ BatdeckLogWriter round trip)
#   batdeck_fuzz_truth_csv       TruthCsvReader      (the ground truth beside a CSV)
#   batdeck_fuzzers              builds all four
#
# Built only with Clang and BATDECK_BUILD_FUZZERS=ON (-fsanitize=fuzzer,address,undefined).
# Seed corpora: corpus/<reader>/, dictionaries: <reader>.dict. scripts/fuzz.sh configures
# build/fuzz, builds these targets and runs each for a bounded time.

if(NOT DEFINED BATDECK_BUILD_FUZZERS)
    option(BATDECK_BUILD_FUZZERS "Build the libFuzzer targets of the recording readers (Clang only)" OFF)
endif()

if(NOT BATDECK_BUILD_FUZZERS)
    return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(WARNING "batdeck: BATDECK_BUILD_FUZZERS needs Clang (libFuzzer); have "
                    "${CMAKE_CXX_COMPILER_ID}, fuzz targets skipped (configure with CXX=clang++)")
    return()
endif()

set(BATDECK_FUZZ_FLAGS
    -fsanitize=fuzzer,address,undefined
    -fno-sanitize-recover=all
    -fno-omit-frame-pointer
    -g)

set(BATDECK_FUZZ_READERS amplitude_csv iq_csv batdeck_log truth_csv)
add_custom_target(batdeck_fuzzers)
foreach(reader IN LISTS BATDECK_FUZZ_READERS)
    set(target batdeck_fuzz_${reader})
    add_executable(${target} "${CMAKE_CURRENT_SOURCE_DIR}/${reader}_fuzz.cpp")
    target_link_libraries(${target} PRIVATE batdeck_host)
    target_compile_features(${target} PRIVATE cxx_std_20)
    target_compile_options(${target} PRIVATE ${BATDECK_FUZZ_FLAGS})
    target_link_options(${target} PRIVATE ${BATDECK_FUZZ_FLAGS})
    if(COMMAND batdeck_set_warnings)
        batdeck_set_warnings(${target})
    endif()
    add_dependencies(batdeck_fuzzers ${target})
endforeach()

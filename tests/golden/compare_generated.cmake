# Runs the golden generator into the build tree and compares its output with the committed file.
#   cmake -DGENERATOR=<exe> -DOUTPUT=<file> -DCOMMITTED=<file> -P compare_generated.cmake
cmake_minimum_required(VERSION 3.25)
execute_process(COMMAND "${GENERATOR}" "${OUTPUT}" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
    message(FATAL_ERROR "golden generator failed (${rc})")
endif()
execute_process(COMMAND "${CMAKE_COMMAND}" -E compare_files "${OUTPUT}" "${COMMITTED}"
                RESULT_VARIABLE same)
if(NOT same EQUAL 0)
    message(FATAL_ERROR "${COMMITTED} is stale: it differs from what the generator produces now "
                        "(${OUTPUT}). Regenerate: cmake --build --preset dev --target "
                        "batdeck_golden_regenerate, and review the diff.")
endif()
message(STATUS "golden vectors: the committed file is current")

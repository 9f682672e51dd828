# Driver of the consumer.* ctest tests (cmake -P). Always starts from an empty directory.
#
#   MODE=install   BUILD_DIR PREFIX [CONFIG] [TOOLS] [PYTHON]
#       cmake --install <BUILD_DIR> --prefix <PREFIX>; with TOOLS the tools must be in bin/ and
#       the example data in share/batdeck, with PYTHON the module in the Python site directory
#   MODE=replay    PREFIX
#       the installed batdeck-replay on the installed example recording
#   MODE=python    PREFIX PYTHON_EXECUTABLE
#       the installed module, imported from the prefix, reads and runs the installed example
#   MODE=consume   SOURCE_DIR BINARY_DIR GENERATOR CXX_COMPILER CONSUMER_MODE [MAKE_PROGRAM]
#                  [CONFIG] [PREFIX (find_package)] [BATDECK_SOURCE_DIR (add_subdirectory)]
#       configures and builds the consumer project in SOURCE_DIR, then runs its executable.
cmake_minimum_required(VERSION 3.25)

include("${CMAKE_CURRENT_LIST_DIR}/batdeck_consumer_steps.cmake")
macro(run)
    batdeck_run(consumer ${ARGN})
endmacro()

if(NOT CONFIG)
    set(CONFIG Release)
endif()

if(MODE STREQUAL "install")
    file(REMOVE_RECURSE "${PREFIX}")
    run("${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${PREFIX}" --config "${CONFIG}")
    foreach(f include/batdeck/batdeck.hpp share/cmake/batdeck/batdeck-config.cmake
              share/cmake/batdeck/batdeck-config-version.cmake
              share/cmake/batdeck/batdeck-targets.cmake)
        if(NOT EXISTS "${PREFIX}/${f}")
            message(FATAL_ERROR "consumer: ${PREFIX}/${f} was not installed")
        endif()
    endforeach()
    if(TOOLS)
        foreach(f bin/batdeck-replay bin/batdeck-make-recording share/batdeck/synthetic-flight.log
                  share/batdeck/scenes/office.json)
            if(NOT EXISTS "${PREFIX}/${f}")
                message(FATAL_ERROR "consumer: ${PREFIX}/${f} was not installed")
            endif()
        endforeach()
    endif()
    if(PYTHON)
        file(GLOB module "${PREFIX}/lib/python3*/*-packages/batdeck/__init__.py")
        file(GLOB extension "${PREFIX}/lib/python3*/*-packages/batdeck/_batdeck*")
        if(NOT module OR NOT extension)
            message(FATAL_ERROR "consumer: the Python module was not installed under ${PREFIX}/lib")
        endif()
        message(STATUS "consumer: Python module ${module}")
    endif()
    return()
endif()

if(MODE STREQUAL "replay")
    set(exe "${PREFIX}/bin/batdeck-replay")
    set(recording "${PREFIX}/share/batdeck/synthetic-flight.log")
    message(STATUS "consumer: ${exe} ${recording}")
    execute_process(COMMAND "${exe}" "${recording}" RESULT_VARIABLE rc OUTPUT_VARIABLE out
                    ERROR_VARIABLE err)
    if(NOT rc EQUAL 0)
        message(FATAL_ERROR "consumer: the installed batdeck-replay failed (${rc}):\n${err}")
    endif()
    if(NOT out MATCHES "^frame,t_s,index,distance_m,amplitude,v_mps,yaw_dps,status,mode,detector\n0,0.000,224,"
       OR NOT err MATCHES "frames 200 over 5.97 s: target 161")
        message(FATAL_ERROR "consumer: unexpected output of the installed batdeck-replay:\n${err}")
    endif()
    message(STATUS "consumer: ${err}")
    return()
endif()

if(MODE STREQUAL "python")
    file(GLOB site "${PREFIX}/lib/python3*/*-packages")
    file(REAL_PATH "${PREFIX}" real_prefix)
    set(script [=[
import os, sys
import batdeck
prefix = os.path.realpath(sys.argv[1])
assert os.path.realpath(batdeck.__file__).startswith(prefix + os.sep), batdeck.__file__
rec = batdeck.read_recording(os.path.join(prefix, "share", "batdeck", "synthetic-flight.log"))
out = batdeck.ReferencePipeline().process_recording(rec.frames)
assert len(rec) == 200 and out.target.sum() == 162, (len(rec), out.target.sum())
print("batdeck from", batdeck.__file__, ":", int(out.target.sum()), "detections in", len(rec))
]=])
    execute_process(COMMAND "${CMAKE_COMMAND}" -E env "PYTHONPATH=${site}" PYTHONDONTWRITEBYTECODE=1
                            "${PYTHON_EXECUTABLE}" -c "${script}" "${real_prefix}"
                    RESULT_VARIABLE rc)
    if(NOT rc EQUAL 0)
        message(FATAL_ERROR "consumer: the installed Python module failed (${rc})")
    endif()
    return()
endif()

if(NOT MODE STREQUAL "consume")
    message(FATAL_ERROR "consumer: MODE must be install or consume (got '${MODE}')")
endif()

set(find_prefix "")
set(extra "-DBATDECK_CONSUMER_MODE=${CONSUMER_MODE}")
if(CONSUMER_MODE STREQUAL "find_package")
    set(find_prefix "${PREFIX}")  # only the fresh prefix: no registry, no system-wide batdeck
else()
    list(APPEND extra "-DBATDECK_SOURCE_DIR=${BATDECK_SOURCE_DIR}")
endif()
batdeck_configure_consumer(consumer "${SOURCE_DIR}" "${BINARY_DIR}" "${find_prefix}" ${extra})

if(CONSUMER_MODE STREQUAL "find_package")
    file(STRINGS "${BINARY_DIR}/CMakeCache.txt" found_dir REGEX "^batdeck_DIR:")
    string(REGEX REPLACE "^[^=]*=" "" found_dir "${found_dir}")
    file(REAL_PATH "${PREFIX}" real_prefix)
    file(REAL_PATH "${found_dir}" real_found)
    string(FIND "${real_found}/" "${real_prefix}/" at)
    if(NOT at EQUAL 0)
        message(FATAL_ERROR "consumer: batdeck was found in '${found_dir}', not under ${PREFIX}")
    endif()
    message(STATUS "consumer: batdeck_DIR = ${found_dir}")
endif()

batdeck_build_and_run(consumer "${BINARY_DIR}" batdeck_consumer)

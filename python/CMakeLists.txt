# The Python module `batdeck` (pybind11 + numpy, Debian's /usr/bin/python3): the pipelines, the
# controller, the recording formats and the simulator's record and explore, on the very C++ the
# firmware and the tools run. Built into ${CMAKE_BINARY_DIR}/python/batdeck/ so that
#   PYTHONPATH=build/dev/python /usr/bin/python3 -c "import batdeck"
# works from the build tree; `cmake --install` puts it into the Python site directory under the
# install prefix (BATDECK_PYTHON_INSTALL_DIR). Found by the top-level CMakeLists.txt.

set(BATDECK_PYTHON_PACKAGE_DIR "${CMAKE_BINARY_DIR}/python/batdeck")

file(GLOB BATDECK_PYTHON_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
list(SORT BATDECK_PYTHON_SOURCES)
pybind11_add_module(batdeck_python MODULE NO_EXTRAS ${BATDECK_PYTHON_SOURCES})
set_target_properties(batdeck_python PROPERTIES
    OUTPUT_NAME _batdeck
    LIBRARY_OUTPUT_DIRECTORY "${BATDECK_PYTHON_PACKAGE_DIR}")
set(_batdeck_python_library batdeck_host)
if(TARGET batdeck_sim)
    find_package(nlohmann_json 3.10 CONFIG REQUIRED)
    find_package(Threads REQUIRED)
    set(_batdeck_python_library batdeck_sim nlohmann_json::nlohmann_json Threads::Threads)
    target_compile_definitions(batdeck_python PRIVATE BATDECK_PYTHON_SIM=1)
endif()
target_link_libraries(batdeck_python PRIVATE ${_batdeck_python_library})
target_include_directories(batdeck_python PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
batdeck_set_warnings(batdeck_python)

# the pure-Python part of the package, next to the extension
file(GLOB BATDECK_PYTHON_FILES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/batdeck/*.py")
set(_copied)
foreach(f IN LISTS BATDECK_PYTHON_FILES)
    get_filename_component(n "${f}" NAME)
    add_custom_command(OUTPUT "${BATDECK_PYTHON_PACKAGE_DIR}/${n}"
        COMMAND ${CMAKE_COMMAND} -E copy_if_different "${f}" "${BATDECK_PYTHON_PACKAGE_DIR}/${n}"
        DEPENDS "${f}" VERBATIM)
    list(APPEND _copied "${BATDECK_PYTHON_PACKAGE_DIR}/${n}")
endforeach()
add_custom_target(batdeck_python_files ALL DEPENDS ${_copied})
add_dependencies(batdeck_python batdeck_python_files)

if(BATDECK_INSTALL)
    if(NOT DEFINED BATDECK_PYTHON_INSTALL_DIR)
        # Debian's interpreter searches <prefix>/lib/python3.X/dist-packages for /usr/local;
        # other interpreters their platlib relative to the prefix
        execute_process(
            COMMAND "${Python3_EXECUTABLE}" -c
                    "import sysconfig; s = 'posix_local' if 'posix_local' in sysconfig.get_scheme_names() else 'posix_prefix'; p = sysconfig.get_path('platlib', s, vars={'base': '@', 'platbase': '@'}); print(p.split('@/', 1)[1].replace('local/', '', 1) if s == 'posix_local' else p.split('@/', 1)[1])"
            OUTPUT_VARIABLE _site OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _rc)
        if(NOT _rc EQUAL 0 OR _site STREQUAL "")
            set(_site "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages")
        endif()
        set(BATDECK_PYTHON_INSTALL_DIR "${_site}" CACHE STRING
            "Install directory of the Python module, relative to the prefix")
    endif()
    install(TARGETS batdeck_python LIBRARY DESTINATION "${BATDECK_PYTHON_INSTALL_DIR}/batdeck")
    install(FILES ${BATDECK_PYTHON_FILES} DESTINATION "${BATDECK_PYTHON_INSTALL_DIR}/batdeck")
endif()

if(BATDECK_BUILD_TESTS)
    # test-only: the golden vectors (tests/golden/golden_vectors.hpp) as numpy arrays
    pybind11_add_module(batdeck_python_golden MODULE NO_EXTRAS
        "${CMAKE_CURRENT_SOURCE_DIR}/golden/golden_module.cpp")
    set_target_properties(batdeck_python_golden PROPERTIES
        OUTPUT_NAME _batdeck_golden
        LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/python")
    target_include_directories(batdeck_python_golden PRIVATE "${PROJECT_SOURCE_DIR}/tests")
    target_link_libraries(batdeck_python_golden PRIVATE batdeck)
    batdeck_set_warnings(batdeck_python_golden)

    # pytest under ctest: exit 5 (no test collected) is a non-zero exit, so it fails like any
    # other failure; -p no:cacheprovider keeps the source tree clean
    set(_env "PYTHONPATH=${CMAKE_BINARY_DIR}/python"
             "BATDECK_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
             "PYTHONDONTWRITEBYTECODE=1")
    if(TARGET batdeck-sim)
        list(APPEND _env "BATDECK_SIM_EXE=$<TARGET_FILE:batdeck-sim>")
    endif()
    if(TARGET batdeck-replay)
        list(APPEND _env "BATDECK_REPLAY_EXE=$<TARGET_FILE:batdeck-replay>")
    endif()
    add_test(NAME python.pytest
        COMMAND "${Python3_EXECUTABLE}" -m pytest -q -p no:cacheprovider
                "${CMAKE_CURRENT_SOURCE_DIR}/tests"
        WORKING_DIRECTORY "${CMAKE_BINARY_DIR}/python")
    set_tests_properties(python.pytest PROPERTIES ENVIRONMENT "${_env}" LABELS python
                                                  TIMEOUT 600)

    # the plotting example (examples/python/plot_recording.py) on the bundled recording
    set(_png "${CMAKE_BINARY_DIR}/python/plot_recording.png")
    add_test(NAME python.plot_recording_example
        COMMAND ${CMAKE_COMMAND} -DCOMMAND=${Python3_EXECUTABLE}
                "-DARGS=${PROJECT_SOURCE_DIR}/examples/python/plot_recording.py;${PROJECT_SOURCE_DIR}/examples/data/synthetic-flight.log;--out;${_png}"
                -DEXPECT_EXIT=0 "-DEXPECT_STDOUT=wrote .*: 200 measurements \\(1 stale\\), 161 detections"
                -DEXPECT_PNG=${_png} -P "${PROJECT_SOURCE_DIR}/cmake/run_and_expect.cmake")
    set_tests_properties(python.plot_recording_example PROPERTIES ENVIRONMENT "${_env}"
                                                                  LABELS python TIMEOUT 300)
    # the scoring example (examples/python/score_detectors.py) on batdeck-sim's real-sensor CSV
    # and its FILE.truth.csv (the sim_real_amp fixture of tools/), and without truth
    if(TARGET batdeck-sim)
        add_test(NAME python.score_detectors_example
            COMMAND ${CMAKE_COMMAND} -DCOMMAND=${Python3_EXECUTABLE}
                    "-DARGS=${PROJECT_SOURCE_DIR}/examples/python/score_detectors.py;${CMAKE_BINARY_DIR}/tools/real-stand.csv"
                    -DEXPECT_EXIT=0
                    "-DEXPECT_STDOUT=25 frames, against the recording's truth \\(truth for 25 of 25 frames\\)\n.*\nfixed +[0-9]+ of 25 +[0-9]+ +[0-9]+\nadaptive +[0-9]+ of 25 .*\| +[0-9]+ of 15 .*\nadaptive-static +[0-9]+ of 25 "
                    -P "${PROJECT_SOURCE_DIR}/cmake/run_and_expect.cmake")
        add_test(NAME python.score_detectors_needs_truth
            COMMAND ${CMAKE_COMMAND} -DCOMMAND=${Python3_EXECUTABLE}
                    "-DARGS=${PROJECT_SOURCE_DIR}/examples/python/score_detectors.py;${PROJECT_SOURCE_DIR}/examples/data/synthetic-flight.log"
                    -DEXPECT_EXIT=nonzero "-DEXPECT_STDERR=no ground truth .*--truth-distance M"
                    -P "${PROJECT_SOURCE_DIR}/cmake/run_and_expect.cmake")
        set_tests_properties(python.score_detectors_example python.score_detectors_needs_truth
                             PROPERTIES ENVIRONMENT "${_env}" LABELS python TIMEOUT 300)
        set_tests_properties(python.score_detectors_example
                             PROPERTIES FIXTURES_REQUIRED sim_real_amp)
    endif()
endif()

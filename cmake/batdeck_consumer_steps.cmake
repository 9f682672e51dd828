# The steps that the consumer tests (run_consumer_test.cmake) and the guides' CMake snippets
# (run_docs_cmake.cmake) share: run a command or fail the test, configure a fresh consumer
# project as a user would, and run the executable it built.

# batdeck_run(TAG COMMAND...): runs COMMAND, shown with TAG; a non-zero exit fails the script
function(batdeck_run tag)
    string(REPLACE ";" " " shown "${ARGN}")
    message(STATUS "${tag}: ${shown}")
    execute_process(COMMAND ${ARGN} RESULT_VARIABLE result)
    if(NOT result EQUAL 0)
        message(FATAL_ERROR "${tag}: command failed (${result}): ${shown}")
    endif()
endfunction()

# batdeck_configure_consumer(TAG SOURCE BINARY FIND_PREFIX [-D... ...]): configures SOURCE into a
# fresh BINARY with GENERATOR, CXX_COMPILER, CONFIG and MAKE_PROGRAM of the calling script; with
# a FIND_PREFIX ("" for none) find_package() sees only that prefix (no package registries)
function(batdeck_configure_consumer tag source binary find_prefix)
    file(REMOVE_RECURSE "${binary}")
    set(args -S "${source}" -B "${binary}" -G "${GENERATOR}" "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}"
        "-DCMAKE_BUILD_TYPE=${CONFIG}" ${ARGN})
    if(MAKE_PROGRAM)
        list(APPEND args "-DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM}")
    endif()
    if(NOT find_prefix STREQUAL "")
        list(APPEND args "-DCMAKE_PREFIX_PATH=${find_prefix}" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
             -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF)
    endif()
    batdeck_run(${tag} "${CMAKE_COMMAND}" ${args})
endfunction()

# batdeck_build_and_run(TAG BINARY NAME): builds BINARY (CONFIG) and runs its executable NAME,
# wherever the generator put it
function(batdeck_build_and_run tag binary name)
    batdeck_run(${tag} "${CMAKE_COMMAND}" --build "${binary}" --config "${CONFIG}")
    foreach(candidate "${binary}/${name}" "${binary}/${CONFIG}/${name}" "${binary}/${name}.exe"
                      "${binary}/${CONFIG}/${name}.exe")
        if(EXISTS "${candidate}")
            batdeck_run(${tag} "${candidate}")
            return()
        endif()
    endforeach()
    message(FATAL_ERROR "${tag}: no ${name} executable in ${binary}")
endfunction()

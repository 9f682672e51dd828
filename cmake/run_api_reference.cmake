# cmake -DDOXYGEN=<exe> -DDOXYFILE=<file> -DOUT=<dir> [-DPYTHON=<exe> -DPYTHON_API=<script>
#       -DPYTHON_PATH=<dir> -DPYTHON_PAGE=<md>] [-DALLOW_WARNINGS=ON] -P run_api_reference.cmake
# Builds the API reference (docs/CMakeLists.txt): first the Python module's page from its
# docstrings (fails when a public name has none), then Doxygen with WARN_AS_ERROR (fails on any
# warning: an undocumented public name, a broken reference). The warnings are printed; with
# ALLOW_WARNINGS (the batdeck_docs target) they do not fail the build, the ctest they do.
file(REMOVE_RECURSE "${OUT}/html")
file(MAKE_DIRECTORY "${OUT}")
if(PYTHON)
    set(ENV{PYTHONPATH} "${PYTHON_PATH}")
    execute_process(COMMAND "${PYTHON}" "${PYTHON_API}" "${PYTHON_PAGE}" RESULT_VARIABLE rc)
    if(NOT rc EQUAL 0 AND NOT ALLOW_WARNINGS)
        message(FATAL_ERROR "the Python module's page: public names without a docstring (above)")
    endif()
endif()
execute_process(COMMAND "${DOXYGEN}" "${DOXYFILE}" RESULT_VARIABLE rc)
if(EXISTS "${OUT}/warnings.txt")
    file(READ "${OUT}/warnings.txt" warnings)
    if(NOT warnings STREQUAL "")
        string(REGEX MATCHALL "\n" lines "${warnings}")
        list(LENGTH lines n)
        message("${warnings}")
        if(ALLOW_WARNINGS)
            message(WARNING "doxygen: ${n} warnings (every public name needs a /// comment)")
            message(STATUS "API reference: ${OUT}/html/index.html")
            return()
        endif()
        message(FATAL_ERROR "doxygen: ${n} warnings (every public name needs a /// comment)")
    endif()
endif()
if(NOT rc EQUAL 0)
    message(FATAL_ERROR "doxygen failed (exit ${rc})")
endif()
message(STATUS "API reference: ${OUT}/html/index.html")

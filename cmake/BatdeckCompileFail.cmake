# Compile-fail tests: a source that must NOT compile, with a diagnostic matching a regex.
include_guard(GLOBAL)

set(_BATDECK_COMPILE_FAIL_DRIVER "${CMAKE_CURRENT_LIST_DIR}/run_compile_fail.cmake")

# batdeck_add_compile_fail_test(<name> <source> <regex> [INCLUDE_DIRECTORIES <dir>...]
#                               [FLAGS <flag>...])
#   Adds the ctest test <name>. It runs the project's C++ compiler as
#     <CXX> -std=c++20 -I<batdeck include dir> [-I<dir>...] [<flag>...] -fsyntax-only <source>
#   and passes only if the compiler FAILS and its output (stdout + stderr, LC_ALL=C, no colour)
#   matches <regex> (CMake regex syntax, see string(REGEX)).
function(batdeck_add_compile_fail_test name source regex)
    cmake_parse_arguments(PARSE_ARGV 3 arg "" "" "INCLUDE_DIRECTORIES;FLAGS")
    get_filename_component(source "${source}" ABSOLUTE)
    if(NOT EXISTS "${source}")
        message(FATAL_ERROR "batdeck_add_compile_fail_test(${name}): no such source ${source}")
    endif()

    set(flags -std=c++20 "-I${PROJECT_SOURCE_DIR}/include")
    foreach(dir IN LISTS arg_INCLUDE_DIRECTORIES)
        list(APPEND flags "-I${dir}")
    endforeach()
    list(APPEND flags ${arg_FLAGS} -fsyntax-only)

    # The parameters go through a generated file: regexes may hold ';', quotes or backslashes.
    set(eq "=")
    while(regex MATCHES "\\]${eq}\\]" OR source MATCHES "\\]${eq}\\]")
        string(APPEND eq "=")
    endwhile()
    string(MAKE_C_IDENTIFIER "${name}" file_stem)
    set(params "${CMAKE_CURRENT_BINARY_DIR}/compile_fail/${file_stem}.cmake")
    set(text "set(COMPILER [${eq}[${CMAKE_CXX_COMPILER}]${eq}])\n")
    string(APPEND text "set(SOURCE [${eq}[${source}]${eq}])\n")
    string(APPEND text "set(REGEX [${eq}[${regex}]${eq}])\n")
    string(APPEND text "set(FLAGS \"\")\n")
    foreach(flag IN LISTS flags)
        string(APPEND text "list(APPEND FLAGS [${eq}[${flag}]${eq}])\n")
    endforeach()
    file(WRITE "${params}" "${text}")

    add_test(NAME "${name}"
        COMMAND "${CMAKE_COMMAND}" "-DPARAMS=${params}" -P "${_BATDECK_COMPILE_FAIL_DRIVER}")
    set_tests_properties("${name}" PROPERTIES LABELS compile_fail TIMEOUT 120)
endfunction()

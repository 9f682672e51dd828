# Driver of a compile-fail test (see BatdeckCompileFail.cmake): cmake -DPARAMS=<file> -P this.
# PARAMS sets COMPILER, SOURCE, REGEX and FLAGS.
cmake_minimum_required(VERSION 3.25)
if(NOT DEFINED PARAMS OR NOT EXISTS "${PARAMS}")
    message(FATAL_ERROR "usage: cmake -DPARAMS=<parameter file> -P ${CMAKE_CURRENT_LIST_FILE}")
endif()
include("${PARAMS}")

# Plain ASCII diagnostics, independent of the caller's locale and terminal.
set(ENV{LC_ALL} C)
set(ENV{LANG} C)
list(APPEND FLAGS -fdiagnostics-color=never)

list(JOIN FLAGS " " shown)
message(STATUS "compile-fail: ${COMPILER} ${shown} ${SOURCE}")
execute_process(
    COMMAND "${COMPILER}" ${FLAGS} "${SOURCE}"
    RESULT_VARIABLE result
    OUTPUT_VARIABLE output
    ERROR_VARIABLE output)

if(result EQUAL 0)
    message(FATAL_ERROR "compile-fail: ${SOURCE} compiled, but it must not.\n${output}")
endif()
if(NOT output MATCHES "${REGEX}")
    message(FATAL_ERROR "compile-fail: ${SOURCE} failed to compile as expected, but no diagnostic "
                        "matches the expected regex\n  ${REGEX}\ncompiler output:\n${output}")
endif()
message(STATUS "compile-fail: rejected as expected (matched: ${CMAKE_MATCH_0})")

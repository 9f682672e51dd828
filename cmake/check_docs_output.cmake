# cmake -DEXPECTED=<block> -DACTUAL=<file> -P check_docs_output.cmake
# A guide's block of program output (cmake/BatdeckDocsExamples.cmake, target `output`): every
# line of it other than `...` must be a line of ACTUAL, the file the guide's previous shell
# example wrote, in the same order (`...` stands for lines left out).
cmake_minimum_required(VERSION 3.25)
include("${CMAKE_CURRENT_LIST_DIR}/batdeck_lines.cmake")

if(NOT EXISTS "${ACTUAL}")
    message(FATAL_ERROR "${ACTUAL} does not exist: the example that writes it did not run")
endif()
file(READ "${EXPECTED}" expected)
file(READ "${ACTUAL}" actual)
set(actual "\n${actual}")
set(checked 0)
while(NOT expected STREQUAL "")
    batdeck_pop_line(expected line)
    if(line STREQUAL "..." OR line STREQUAL "")
        continue()
    endif()
    string(FIND "${actual}" "\n${line}\n" at)
    if(at LESS 0)
        message(FATAL_ERROR "${EXPECTED}: the line\n  ${line}\nis not in ${ACTUAL} "
                            "(after the lines matched before it)")
    endif()
    string(LENGTH "${line}" len)
    math(EXPR at "${at} + ${len} + 1")
    string(SUBSTRING "${actual}" ${at} -1 actual)
    math(EXPR checked "${checked} + 1")
endwhile()
if(checked EQUAL 0)
    message(FATAL_ERROR "${EXPECTED}: no line to check")
endif()
message(STATUS "${checked} lines of ${EXPECTED} found in ${ACTUAL}")

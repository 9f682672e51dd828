# cmake -DSCRIPT=<block> -DSOURCE_DIR=<repo> -DTARGETS_FILE=<file> [-DTOOLS_DIR=<dir>]
#       [-DTESTS_EXE=<batdeck_tests>] -P check_docs_commands.cmake
# A documentation block of commands that no test can run as written (it builds or installs the
# tree the tests run in, flies for hours, needs the Crazyflie firmware, ...) is checked
# instead (cmake/BatdeckDocsExamples.cmake, target `commands`):
#   - every `--target NAME...` of cmake names a target of this build (TARGETS_FILE),
#   - every `--preset NAME` names a preset of CMakePresets.json,
#   - every path into the repository (scripts/..., examples/..., bench/..., ...) exists,
#   - every option of batdeck-replay, batdeck-sim (with its subcommand) and
#     batdeck-make-recording is one the tool's --help lists (TOOLS_DIR: where they are built),
#   - every pattern of a `batdeck_tests --gtest_filter=...` selects at least one test.
# `<...>`, `$VAR`, `*` and `...` words are placeholders and are not checked.
cmake_minimum_required(VERSION 3.25)
include("${CMAKE_CURRENT_LIST_DIR}/batdeck_lines.cmake")

file(READ "${SCRIPT}" text)
file(READ "${TARGETS_FILE}" targets)
string(REPLACE "\n" ";" targets "${targets}")
file(READ "${SOURCE_DIR}/CMakePresets.json" presets_json)
string(REGEX MATCHALL "\"name\": *\"[^\"]+\"" presets "${presets_json}")
list(TRANSFORM presets REPLACE "\"name\": *\"([^\"]+)\"" "\\1")

string(REPLACE "\\\n" " " text "${text}")  # continuation lines
# [optional] parts: brackets out, or CMake's list splitting would keep "[a;b]" together
string(REPLACE "[" " " text "${text}")
string(REPLACE "]" " " text "${text}")
set(problems "")
set(checked 0)
set(help_cache "")
while(NOT text STREQUAL "")
    batdeck_pop_line(text line)
    string(REGEX REPLACE "(^|[ \t])#.*$" "" line "${line}")  # comments
    # one command per `&&`, `||`, `|`, `;`
    string(REGEX REPLACE "&&|\\|\\||\\||;" "\n" line "${line}")
    string(REPLACE "\n" ";" commands "${line}")
    foreach(command IN LISTS commands)
        string(REGEX MATCHALL "[^ \t]+" words "${command}")
        list(TRANSFORM words REPLACE "[\"'`]" "")  # shell quoting
        list(TRANSFORM words REPLACE "^[(]+|[),.:]+$" "")
        # the program: skip VAR=value, sudo, env, nice -n N
        set(program "")
        set(args "")
        set(skip_next FALSE)
        foreach(w IN LISTS words)
            if(program STREQUAL "")
                if(skip_next)
                    set(skip_next FALSE)
                elseif(w MATCHES "^[A-Za-z_]+=" OR w MATCHES "^(sudo|env|nice|export)$")
                elseif(w STREQUAL "-n")
                    set(skip_next TRUE)
                else()
                    set(program "${w}")
                endif()
            else()
                list(APPEND args "${w}")
            endif()
        endforeach()
        if(program STREQUAL "")
            continue()
        endif()
        set(all ${program} ${args})
        # repository paths
        foreach(w IN LISTS all)
            string(REGEX REPLACE "^[A-Za-z_]+=" "" w "${w}")
            if(w MATCHES "[<>*$]|\\.\\.\\.")
                continue()
            endif()
            if(w MATCHES "^(\\./)?(scripts|bench|examples|tools|tests|docs|cmake|python|include|host|sim)/")
                string(REGEX REPLACE "^\\./" "" rel "${w}")
                if(rel MATCHES "^examples/crazyflie/(build|soniclib)/")
                    continue()  # what the firmware build writes, the user's SonicLib
                endif()
                math(EXPR checked "${checked} + 1")
                if(NOT EXISTS "${SOURCE_DIR}/${rel}")
                    string(APPEND problems "\n  `${w}`: no such file or folder in the repository")
                endif()
            endif()
        endforeach()
        # cmake --target, --preset
        set(mode "")
        foreach(w IN LISTS args)
            if(w MATCHES "^--preset=(.+)$")
                set(w "${CMAKE_MATCH_1}")
                set(mode preset)
            elseif(w STREQUAL "--target" OR w STREQUAL "-t")
                set(mode target)
                continue()
            elseif(w STREQUAL "--preset")
                set(mode preset)
                continue()
            elseif(w MATCHES "^-")
                set(mode "")
                continue()
            endif()
            if(mode STREQUAL "target" AND program MATCHES "(^|/)cmake$")
                math(EXPR checked "${checked} + 1")
                if(NOT w IN_LIST targets)
                    string(APPEND problems "\n  `--target ${w}`: no such target in this build")
                endif()
            elseif(mode STREQUAL "preset" AND program MATCHES "(^|/)c(make|test)$")
                math(EXPR checked "${checked} + 1")
                if(NOT w IN_LIST presets)
                    string(APPEND problems "\n  `--preset ${w}`: not in CMakePresets.json")
                endif()
                set(mode "")
            else()
                set(mode "")
            endif()
        endforeach()
        # the unit tests' filter: every pattern selects a test
        if(TESTS_EXE AND program MATCHES "(^|/)batdeck_tests$")
            foreach(w IN LISTS args)
                if(w MATCHES "^--gtest_filter=(.+)$")
                    string(REGEX REPLACE "-.*$" "" positive "${CMAKE_MATCH_1}")
                    string(REPLACE ":" ";" patterns "${positive}")
                    foreach(pattern IN LISTS patterns)
                        math(EXPR checked "${checked} + 1")
                        execute_process(COMMAND "${TESTS_EXE}" --gtest_list_tests
                                                "--gtest_filter=${pattern}"
                            RESULT_VARIABLE rc OUTPUT_VARIABLE listed ERROR_QUIET)
                        if(NOT rc EQUAL 0 OR NOT listed MATCHES "\n  [A-Za-z_]")
                            string(APPEND problems
                                   "\n  `--gtest_filter` pattern `${pattern}`: selects no test")
                        endif()
                    endforeach()
                endif()
            endforeach()
        endif()
        # the tools' options
        get_filename_component(tool "${program}" NAME)
        if(TOOLS_DIR AND tool MATCHES "^batdeck-(replay|sim|make-recording)$")
            set(help_args "")
            if(tool STREQUAL "batdeck-sim")
                foreach(w IN LISTS args)
                    if(NOT w MATCHES "^-")
                        set(help_args "${w}")  # the subcommand
                        break()
                    endif()
                endforeach()
            endif()
            execute_process(COMMAND "${TOOLS_DIR}/${tool}" ${help_args} --help
                RESULT_VARIABLE rc OUTPUT_VARIABLE help ERROR_VARIABLE help_err)
            if(NOT rc EQUAL 0)
                string(APPEND problems "\n  `${tool} ${help_args}`: --help failed (${rc}): "
                       "${help_err}")
                continue()
            endif()
            foreach(w IN LISTS args)
                if(w MATCHES "^(--[A-Za-z0-9][A-Za-z0-9-]*)")
                    set(option "${CMAKE_MATCH_1}")
                    math(EXPR checked "${checked} + 1")
                    string(REGEX MATCH "[ ,]${option}[ =\n]" found "${help}")
                    if(NOT found AND NOT option STREQUAL "--help")
                        string(APPEND problems
                               "\n  `${tool} ${help_args} ${option}`: not an option of the tool")
                    endif()
                endif()
            endforeach()
        endif()
    endforeach()
endwhile()

if(problems)
    message(FATAL_ERROR "${SCRIPT}:${problems}")
endif()
if(checked EQUAL 0)
    message(FATAL_ERROR "${SCRIPT}: nothing to check (no target, preset, path or tool option): "
                        "mark the block <!-- docs-not-run: REASON --> instead")
endif()
message(STATUS "${SCRIPT}: ${checked} targets, presets, paths and options checked")

# Runnable documentation: every fenced block after a marker
#
#   <!-- docs-example: NAME TARGET [compile] -->
#
# in a Markdown file becomes the ctest `docs.<file>.<NAME>` (<file>: the file's name without
# `.md`, in lower case). TARGET says what the block is and what it needs:
#
#   batdeck | batdeck_host | batdeck_sim   a ```cpp block: compiled with the project's warnings
#                                          (-Werror) against that target and run from the
#                                          repository root (exit 0 = pass);
#                                          `compile` after the target: compiled only
#   tools                                  a ```sh block: run with `bash -eu -o pipefail` in a
#                                          scratch folder of the build tree that holds a link
#                                          `examples` to the source tree's examples/, with the
#                                          tools (batdeck-replay, batdeck-sim, ...) on PATH
#   python                                 a ```python block: run by Python3_EXECUTABLE with the
#                                          build tree's batdeck module importable
#   commands                               a ```sh (or bare ```) block of commands no test can run
#                                          as written (it builds the tree the tests run in, flies
#                                          for hours, needs the Crazyflie firmware): its targets,
#                                          presets, repository paths and tool options are checked
#                                          (cmake/check_docs_commands.cmake)
#   cmake_installed | cmake_subdirectory   a ```cmake consumer snippet: a fresh project with the
#                                          executable `my_app` and the snippet, configured against
#                                          the package consumer.install installs, or with the
#                                          source tree at third_party/batdeck; built and run
#                                          (cmake/run_docs_cmake.cmake)
#   output FILE                            a ```text block of program output: each of its lines
#                                          but `...` must be a line of FILE, written by the page's
#                                          previous `tools` example, in order
#                                          (cmake/check_docs_output.cmake)
#
# A block that no test can run or check (program output, a file for the user's SonicLib) has
#
#   <!-- docs-not-run: REASON -->
#
# on the line before it instead; docs.blocks_marked fails on a block with neither marker.
#
# A block whose target is not built here (no Eigen, no tools, no Python module) is skipped at
# configure time with a message, never registered as a passing test.
include_guard(GLOBAL)

# every target of the build, for the `commands` checks
function(_batdeck_docs_collect_targets dir out)
    get_property(targets DIRECTORY "${dir}" PROPERTY BUILDSYSTEM_TARGETS)
    get_property(subdirs DIRECTORY "${dir}" PROPERTY SUBDIRECTORIES)
    foreach(sub IN LISTS subdirs)
        _batdeck_docs_collect_targets("${sub}" sub_targets)
        list(APPEND targets ${sub_targets})
    endforeach()
    set(${out} "${targets}" PARENT_SCOPE)
endfunction()

function(_batdeck_docs_write_targets file)
    _batdeck_docs_collect_targets("${PROJECT_SOURCE_DIR}" targets)
    list(APPEND targets all clean install test)
    # Targets of the guides that this configuration switches off and the dev preset builds
    # (the asan preset has no benchmarks, no Python module): a guide's command still names
    # them rightly; the dev build checks that they exist.
    if(NOT BATDECK_BUILD_BENCHMARKS)
        list(APPEND targets batdeck_bench)
    endif()
    if(NOT BATDECK_BUILD_PYTHON)
        list(APPEND targets batdeck_python)
    endif()
    if(NOT BATDECK_BUILD_DOCS)
        list(APPEND targets batdeck_docs)
    endif()
    if(NOT BATDECK_BUILD_TOOLS)
        list(APPEND targets batdeck-replay batdeck-sim batdeck-make-recording)
    endif()
    string(REPLACE ";" "\n" targets "${targets}")
    file(WRITE "${file}" "${targets}\n")
endfunction()

# batdeck_docs_examples(<markdown files...>)
function(batdeck_docs_examples)
    # written by a call deferred after every call queued so far (docs/ adds batdeck_docs in one)
    set(BATDECK_DOCS_TARGETS_FILE "${CMAKE_CURRENT_BINARY_DIR}/docs_examples/targets.txt")
    cmake_language(EVAL CODE "cmake_language(DEFER DIRECTORY [[${PROJECT_SOURCE_DIR}]]
        CALL _batdeck_docs_write_targets [[${BATDECK_DOCS_TARGETS_FILE}]])")
    foreach(md IN LISTS ARGN)
        set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${md}")
        file(READ "${md}" text)
        get_filename_component(stem "${md}" NAME_WE)
        string(TOLOWER "${stem}" stem)
        # a page outside the top level and docs/ (examples/crazyflie/README.md): crazyflie_readme
        get_filename_component(md_dir "${md}" DIRECTORY)
        if(NOT md_dir STREQUAL PROJECT_SOURCE_DIR AND NOT md_dir STREQUAL "${PROJECT_SOURCE_DIR}/docs")
            get_filename_component(parent "${md_dir}" NAME)
            set(stem "${parent}_${stem}")
        endif()
        set(rest "${text}")
        set(seen "")
        set(last_shell "")
        while(TRUE)
            string(FIND "${rest}" "<!-- docs-example:" at)
            if(at LESS 0)
                break()
            endif()
            string(SUBSTRING "${rest}" ${at} -1 rest)
            string(FIND "${rest}" "-->" close)
            if(close LESS 0)
                message(FATAL_ERROR "${md}: unterminated <!-- docs-example: ... --> marker")
            endif()
            math(EXPR head_len "${close} - 18")
            string(SUBSTRING "${rest}" 18 ${head_len} head)
            string(STRIP "${head}" head)
            string(REGEX REPLACE "[ \t]+" ";" words "${head}")
            list(LENGTH words nwords)
            if(nwords LESS 2)
                message(FATAL_ERROR "${md}: marker `${head}` needs a NAME and a TARGET")
            endif()
            list(GET words 0 name)
            list(GET words 1 target)
            set(mode run)
            if(nwords GREATER 2)
                list(GET words 2 mode)
            endif()
            if(NOT name MATCHES "^[A-Za-z0-9_]+$")
                message(FATAL_ERROR "${md}: example name `${name}` must be [A-Za-z0-9_]+")
            endif()
            if(name IN_LIST seen)
                message(FATAL_ERROR "${md}: two examples named `${name}`")
            endif()
            list(APPEND seen "${name}")
            if(target MATCHES "^batdeck(_host|_sim)?$")
                set(fence "```cpp\n")
                set(ext cpp)
            elseif(target STREQUAL "tools")
                set(fence "```sh\n")
                set(ext sh)
            elseif(target STREQUAL "python")
                set(fence "```python\n")
                set(ext py)
            elseif(target STREQUAL "commands")
                set(fence "```")  # ```sh or a bare ```: checked below
                set(ext commands)
            elseif(target STREQUAL "output")
                set(fence "```text\n")
                set(ext output)
            elseif(target MATCHES "^cmake_(installed|subdirectory)$")
                set(fence "```cmake\n")
                set(ext cmake)
            else()
                message(FATAL_ERROR "${md}: example `${name}`: unknown target `${target}`")
            endif()
            string(FIND "${rest}" "${fence}" open)
            string(SUBSTRING "${rest}" 1 -1 after_marker)
            string(FIND "${after_marker}" "<!-- docs-example:" next_marker)
            if(next_marker GREATER -1)
                math(EXPR next_marker "${next_marker} + 1")
            endif()
            if(open LESS 0 OR (next_marker GREATER -1 AND open GREATER next_marker))
                message(FATAL_ERROR "${md}: example `${name}`: no ${fence} block after its marker")
            endif()
            if(ext STREQUAL "commands")
                # the first fence after the marker is the block's: ```sh or ```
                string(SUBSTRING "${rest}" ${open} 8 info)
                if(NOT info MATCHES "^```(sh)?\n")
                    message(FATAL_ERROR "${md}: example `${name}`: a `commands` marker needs a "
                                        "```sh or ``` block right after it")
                endif()
                string(FIND "${info}" "\n" fence_len)
                math(EXPR fence_len "${fence_len} + 1")
            else()
                string(LENGTH "${fence}" fence_len)
            endif()
            math(EXPR open "${open} + ${fence_len}")
            string(SUBSTRING "${rest}" ${open} -1 rest)
            string(FIND "${rest}" "```" close)
            if(close LESS 0)
                message(FATAL_ERROR "${md}: example `${name}`: unterminated block")
            endif()
            string(SUBSTRING "${rest}" 0 ${close} code)
            string(SUBSTRING "${rest}" ${close} -1 rest)
            _batdeck_docs_example("${md}" "${stem}" "${name}" "${target}" "${mode}" "${ext}"
                                  "${code}")
            if(ext STREQUAL "sh")
                set(last_shell "${name}")  # what an `output` block after it checks
            endif()
        endwhile()
    endforeach()
    # every block of these pages is tested or says why not; the README stays short (issue 15)
    add_test(NAME docs.blocks_marked
        COMMAND "${CMAKE_COMMAND}" "-DFILES=${ARGN}" "-DREADME=${PROJECT_SOURCE_DIR}/README.md"
                -DREADME_MAX_LINES=150 -P "${PROJECT_SOURCE_DIR}/cmake/check_docs_blocks.cmake")
    set_tests_properties(docs.blocks_marked PROPERTIES LABELS docs TIMEOUT 60)
endfunction()

function(_batdeck_docs_example md stem name target mode ext code)
    set(test "docs.${stem}.${name}")
    set(dir "${CMAKE_CURRENT_BINARY_DIR}/docs_examples")
    set(source "${dir}/${stem}_${name}.${ext}")
    file(CONFIGURE OUTPUT "${source}" CONTENT "${code}" @ONLY)
    if(ext STREQUAL "cpp")
        if(NOT TARGET ${target})
            message(STATUS "batdeck: ${test} skipped (target ${target} is not built here)")
            return()
        endif()
        set(exe "batdeck_docs_${stem}_${name}")
        add_executable(${exe} "${source}")
        target_link_libraries(${exe} PRIVATE ${target})
        batdeck_set_warnings(${exe})
        batdeck_set_sanitizers(${exe})
        if(mode STREQUAL "compile")
            # the build of the test's executable is the test
            add_test(NAME ${test}
                COMMAND "${CMAKE_COMMAND}" --build "${CMAKE_BINARY_DIR}" --config $<CONFIG>
                        --target ${exe})
        else()
            # run from the repository root, as the guides say (examples/data/...)
            add_test(NAME ${test} COMMAND ${exe} WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
        endif()
        set_tests_properties(${test} PROPERTIES LABELS docs TIMEOUT 120)
    elseif(ext STREQUAL "sh")
        if(NOT TARGET batdeck-replay OR (code MATCHES "batdeck-sim" AND NOT TARGET batdeck-sim))
            message(STATUS "batdeck: ${test} skipped (the tools are not built here)")
            return()
        endif()
        set(path_dirs "$<TARGET_FILE_DIR:batdeck-replay>")
        set(work "${dir}/${stem}_${name}.work")
        add_test(NAME ${test}
            COMMAND "${CMAKE_COMMAND}" "-DSCRIPT=${source}" "-DWORK=${work}"
                    "-DEXAMPLES=${PROJECT_SOURCE_DIR}/examples" "-DPATH_DIRS=${path_dirs}"
                    -P "${PROJECT_SOURCE_DIR}/cmake/run_docs_shell.cmake")
        set_tests_properties(${test} PROPERTIES LABELS docs TIMEOUT 600)
    elseif(ext STREQUAL "output")
        if(last_shell STREQUAL "" OR mode STREQUAL "run")
            message(FATAL_ERROR "${md}: example `${name}`: an `output FILE` block needs a `tools` "
                                "example before it on the page and a FILE")
        endif()
        if(NOT TEST "docs.${stem}.${last_shell}")
            message(STATUS "batdeck: ${test} skipped (docs.${stem}.${last_shell} is not run here)")
            return()
        endif()
        add_test(NAME ${test}
            COMMAND "${CMAKE_COMMAND}" "-DEXPECTED=${source}"
                    "-DACTUAL=${dir}/${stem}_${last_shell}.work/${mode}"
                    -P "${PROJECT_SOURCE_DIR}/cmake/check_docs_output.cmake")
        set_tests_properties("docs.${stem}.${last_shell}" PROPERTIES
            FIXTURES_SETUP "docs_${stem}_${last_shell}")
        set_tests_properties(${test} PROPERTIES LABELS docs TIMEOUT 60
            FIXTURES_REQUIRED "docs_${stem}_${last_shell}")
    elseif(ext STREQUAL "commands")
        set(tools_dir "")
        if(TARGET batdeck-replay AND TARGET batdeck-sim)
            set(tools_dir "$<TARGET_FILE_DIR:batdeck-replay>")
        endif()
        add_test(NAME ${test}
            COMMAND "${CMAKE_COMMAND}" "-DSCRIPT=${source}" "-DSOURCE_DIR=${PROJECT_SOURCE_DIR}"
                    "-DTARGETS_FILE=${BATDECK_DOCS_TARGETS_FILE}" "-DTOOLS_DIR=${tools_dir}"
                    "-DTESTS_EXE=$<$<TARGET_EXISTS:batdeck_tests>:$<TARGET_FILE:batdeck_tests>>"
                    -P "${PROJECT_SOURCE_DIR}/cmake/check_docs_commands.cmake")
        set_tests_properties(${test} PROPERTIES LABELS docs TIMEOUT 120)
    elseif(ext STREQUAL "cmake")
        set(common "-DSNIPPET=${source}" "-DWORK=${dir}/${stem}_${name}.work"
            "-DGENERATOR=${CMAKE_GENERATOR}" "-DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}"
            "-DCXX_COMPILER=${CMAKE_CXX_COMPILER}" "-DCONFIG=$<CONFIG>")
        # consumer tests, like tests/consumer: off where BATDECK_TEST_CONSUMER is (asan)
        if(NOT BATDECK_TEST_CONSUMER OR (target STREQUAL "cmake_installed" AND NOT BATDECK_INSTALL))
            message(STATUS "batdeck: ${test} skipped (no consumer tests here)")
            return()
        endif()
        if(target STREQUAL "cmake_installed")
            add_test(NAME ${test} COMMAND "${CMAKE_COMMAND}" -DMODE=installed ${common}
                "-DPREFIX=${CMAKE_BINARY_DIR}/consumer-prefix"
                -P "${PROJECT_SOURCE_DIR}/cmake/run_docs_cmake.cmake")
            # consumer.install (tests/CMakeLists.txt) installs the package into that prefix
            set_tests_properties(${test} PROPERTIES FIXTURES_REQUIRED batdeck_installed)
        else()
            add_test(NAME ${test} COMMAND "${CMAKE_COMMAND}" -DMODE=subdirectory ${common}
                "-DBATDECK_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
                -P "${PROJECT_SOURCE_DIR}/cmake/run_docs_cmake.cmake")
        endif()
        set_tests_properties(${test} PROPERTIES LABELS docs TIMEOUT 600)
    elseif(ext STREQUAL "py")
        if(NOT TARGET batdeck_python OR NOT Python3_EXECUTABLE)
            message(STATUS "batdeck: ${test} skipped (the Python module is not built here)")
            return()
        endif()
        add_test(NAME ${test} COMMAND "${Python3_EXECUTABLE}" "${source}"
                 WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
        set_tests_properties(${test} PROPERTIES LABELS docs TIMEOUT 300
            ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:batdeck_python>/..;MPLBACKEND=Agg")
    endif()
endfunction()

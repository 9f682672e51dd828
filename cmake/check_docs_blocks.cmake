# cmake -DFILES=<a.md;b.md;...> -DREADME=<README.md> -DREADME_MAX_LINES=<n>
#       -P check_docs_blocks.cmake
# The ctest docs.blocks_marked (cmake/BatdeckDocsExamples.cmake): every fenced block of the
# guides is either an example a test compiles, runs or checks (a `<!-- docs-example: NAME
# TARGET -->` marker on the last non-blank line before it) or says why no test runs it (a
# `<!-- docs-not-run: REASON -->` marker, REASON of at least three words). A block with neither
# fails the test, so a new block cannot slip in untested. The README must also stay within
# README_MAX_LINES lines (issue 15).
cmake_minimum_required(VERSION 3.25)
include("${CMAKE_CURRENT_LIST_DIR}/batdeck_lines.cmake")

set(problems "")
set(counted 0)
foreach(md IN LISTS FILES)
    set(in_block FALSE)
    set(previous "")
    set(number 0)
    file(READ "${md}" rest)
    # line by line with string(FIND): a CMake list would split "[...;...]" wrongly
    while(NOT rest STREQUAL "")
        batdeck_pop_line(rest line)
        math(EXPR number "${number} + 1")
        if(line MATCHES "^[ \t]*```")
            if(in_block)
                set(in_block FALSE)
            else()
                set(in_block TRUE)
                math(EXPR counted "${counted} + 1")
                if(previous MATCHES "^[ \t]*<!-- docs-example: [A-Za-z0-9_]+ [a-z_]+( [A-Za-z0-9_.-]+)? -->$")
                    # registered by batdeck_docs_examples()
                elseif(previous MATCHES "^[ \t]*<!-- docs-not-run: ([^ ]+ [^ ]+ [^ ]+.*) -->$")
                    # says why
                else()
                    string(APPEND problems "\n  ${md}:${number}: a block with neither "
                           "<!-- docs-example: NAME TARGET --> nor <!-- docs-not-run: REASON --> "
                           "on the line before it")
                endif()
            endif()
            set(previous "")
            continue()
        endif()
        if(NOT in_block AND NOT line MATCHES "^[ \t]*$")
            set(previous "${line}")
        endif()
    endwhile()
    if(in_block)
        string(APPEND problems "\n  ${md}: unterminated block")
    endif()
endforeach()

if(README)
    file(READ "${README}" text)
    string(REGEX MATCHALL "\n" newlines "${text}")
    list(LENGTH newlines readme_lines)
    if(readme_lines GREATER README_MAX_LINES)
        string(APPEND problems "\n  ${README}: ${readme_lines} lines, at most ${README_MAX_LINES}")
    endif()
endif()

if(problems)
    message(FATAL_ERROR "documentation blocks:${problems}")
endif()
list(LENGTH FILES nfiles)
message(STATUS "${counted} blocks in ${nfiles} files, each tested or marked not-run with a reason")

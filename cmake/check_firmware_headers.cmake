# Firmware-safety scan of batdeck's headers (run as a script: cmake -P).
#
#   cmake -DINCLUDE_DIR=<dir containing batdeck/> [-DEXPECT_VIOLATIONS=ON] -P check_firmware_headers.cmake
#
# Every header under <INCLUDE_DIR>/batdeck/ except batdeck/host/ and batdeck/sim/ is
# "firmware-safe": it must build for the STM32F405 without heap, exceptions, RTTI, double
# arithmetic or iostreams. After stripping comments (// and /* */) and the contents of string and
# character literals, such a header must not
#   - include batdeck/host/ or batdeck/sim/ headers,
#   - include heap/exception/iostream/threading standard headers (<vector>, <string>, <memory>,
#     <functional>, <iostream>, ...),
#   - use `double`, `throw`, `try {`, `catch (`, new-expressions, delete-expressions,
#     malloc/calloc/realloc/free, `typeid`, `dynamic_cast`, or std::vector/string/function/... .
# A line that must keep such a construct on purpose (e.g. a static_assert rejecting double) can
# carry the marker comment `firmware-ok` on the same line.
#
# With EXPECT_VIOLATIONS=ON the result is inverted per file: every scanned header must have at
# least one violation (used by the self-test that proves the scan can fail).

cmake_minimum_required(VERSION 3.25)
include("${CMAKE_CURRENT_LIST_DIR}/batdeck_lines.cmake")

if(NOT DEFINED INCLUDE_DIR)
    message(FATAL_ERROR "usage: cmake -DINCLUDE_DIR=<include dir> [-DEXPECT_VIOLATIONS=ON] -P ${CMAKE_CURRENT_LIST_FILE}")
endif()
get_filename_component(INCLUDE_DIR "${INCLUDE_DIR}" ABSOLUTE)

# --- the rules -------------------------------------------------------------------------------
set(_W "[^A-Za-z0-9_]")  # a non-identifier character (lines are padded with spaces)

# checked on the code with comments removed but string literals kept (include paths are strings)
set(_include_rules host_or_sim_include forbidden_std_include)
set(_re_host_or_sim_include "^[ \t]*#[ \t]*include[ \t]*[<\"]([^>\"]*/)?(host|sim)/")
set(_re_forbidden_std_include
    "^[ \t]*#[ \t]*include[ \t]*<(iostream|istream|ostream|fstream|sstream|iomanip|vector|string|memory|thread|mutex|shared_mutex|condition_variable|future|functional|map|unordered_map|set|unordered_set|list|forward_list|deque|regex|stdexcept|any|filesystem|locale)>")

# checked on the code with comments and literal contents removed
set(_code_rules double throw try catch new delete malloc typeid dynamic_cast std_heap_type)
set(_re_double "${_W}double${_W}")
set(_re_throw "${_W}throw${_W}")
set(_re_try "${_W}try[ \t]*({|$)")
set(_re_catch "${_W}catch[ \t]*\\(")
set(_re_new "${_W}new[ \t]+[A-Za-z_:(]")
set(_re_delete "${_W}delete[ \t]*(\\[|[A-Za-z_(])")
set(_re_malloc "${_W}(malloc|calloc|realloc|aligned_alloc|free)[ \t]*\\(")
set(_re_typeid "${_W}typeid${_W}")
set(_re_dynamic_cast "${_W}dynamic_cast${_W}")
set(_re_std_heap_type
    "${_W}std::(vector|string|wstring|map|unordered_map|set|unordered_set|list|deque|function|shared_ptr|unique_ptr|make_unique|make_shared|cout|cerr|clog|ostream|istream|stringstream)${_W}")

# --- comment / literal stripping ----------------------------------------------------------------
# Sets <out_code> (comments removed, literal contents removed) and <out_keep> (comments removed,
# literals kept). Newlines are preserved so that line numbers stay valid.
function(_batdeck_strip content out_code out_keep)
    set(code "")
    set(keep "")
    set(rest "${content}")
    while(NOT rest STREQUAL "")
        string(REGEX MATCH "^[^/\"']+" plain "${rest}")
        string(LENGTH "${plain}" n)
        if(n GREATER 0)
            string(APPEND code "${plain}")
            string(APPEND keep "${plain}")
            string(SUBSTRING "${rest}" ${n} -1 rest)
            if(rest STREQUAL "")
                break()
            endif()
        endif()

        string(SUBSTRING "${rest}" 0 1 c)
        string(SUBSTRING "${rest}" 0 2 two)
        if(two STREQUAL "//")
            string(FIND "${rest}" "\n" pos)
            if(pos EQUAL -1)
                set(rest "")
            else()
                string(SUBSTRING "${rest}" ${pos} -1 rest)
            endif()
        elseif(two STREQUAL "/*")
            string(SUBSTRING "${rest}" 2 -1 after)
            string(FIND "${after}" "*/" pos)
            if(pos EQUAL -1)
                set(comment "${after}")
                set(rest "")
            else()
                string(SUBSTRING "${after}" 0 ${pos} comment)
                math(EXPR pos "${pos} + 2")
                string(SUBSTRING "${after}" ${pos} -1 rest)
            endif()
            string(REGEX REPLACE "[^\n]" "" newlines "${comment}")
            string(APPEND code " ${newlines}")
            string(APPEND keep " ${newlines}")
        elseif(c STREQUAL "/")
            string(APPEND code "/")
            string(APPEND keep "/")
            string(SUBSTRING "${rest}" 1 -1 rest)
        else()
            # a quote: what precedes it decides between raw string, digit separator and literal
            string(LENGTH "${code}" len)
            set(tail "")
            if(len GREATER 0)
                set(start 0)
                if(len GREATER 16)
                    math(EXPR start "${len} - 16")
                endif()
                string(SUBSTRING "${code}" ${start} -1 tail)
            endif()
            string(REGEX MATCH "[A-Za-z0-9_.']+$" word "${tail}")
            set(literal "")
            if(c STREQUAL "\"" AND word MATCHES "^(u8|u|U|L)?R$")
                # raw string literal R"delim( ... )delim"
                if(rest MATCHES "^\"([^ ()\\\\\t\n]*)\\(")
                    set(close ")${CMAKE_MATCH_1}\"")
                    string(LENGTH "${CMAKE_MATCH_0}" open_len)
                    string(SUBSTRING "${rest}" ${open_len} -1 after)
                    string(FIND "${after}" "${close}" pos)
                    if(pos EQUAL -1)
                        set(literal "${rest}")
                    else()
                        string(LENGTH "${close}" close_len)
                        math(EXPR total "${open_len} + ${pos} + ${close_len}")
                        string(SUBSTRING "${rest}" 0 ${total} literal)
                    endif()
                endif()
            elseif(c STREQUAL "'" AND word MATCHES "^\\.?[0-9]")
                # digit separator inside a number (1'000'000): plain code
                set(literal "")
                string(APPEND code "'")
                string(APPEND keep "'")
                string(SUBSTRING "${rest}" 1 -1 rest)
                continue()
            elseif(c STREQUAL "\"")
                string(REGEX MATCH "^\"([^\"\\\\\n]|\\\\.)*\"" literal "${rest}")
            else()
                string(REGEX MATCH "^'([^'\\\\\n]|\\\\.)*'" literal "${rest}")
            endif()

            string(LENGTH "${literal}" lit_len)
            if(lit_len EQUAL 0)
                # unterminated or stray quote: keep the character and move on
                string(APPEND code "${c}")
                string(APPEND keep "${c}")
                string(SUBSTRING "${rest}" 1 -1 rest)
            else()
                string(REGEX REPLACE "[^\n]" "" newlines "${literal}")
                string(APPEND code "${c}${c}${newlines}")
                string(APPEND keep "${literal}")
                string(SUBSTRING "${rest}" ${lit_len} -1 rest)
            endif()
        endif()
    endwhile()
    set(${out_code} "${code}" PARENT_SCOPE)
    set(${out_keep} "${keep}" PARENT_SCOPE)
endfunction()

# Appends to the list <hits_var> the name of every rule of the list <rules_var> whose regex
# _re_<rule> matches <text>.
function(_batdeck_match_rules text rules_var hits_var)
    set(hits ${${hits_var}})
    foreach(rule IN LISTS ${rules_var})
        if(text MATCHES "${_re_${rule}}")
            list(APPEND hits ${rule})
        endif()
    endforeach()
    set(${hits_var} "${hits}" PARENT_SCOPE)
endfunction()

# Prints every offending line of <file>; sets <out_count> to their number.
function(_batdeck_check_file file out_count)
    file(READ "${file}" raw)
    _batdeck_strip("${raw}" code keep)
    # the three texts hold the same lines (stripping keeps every newline): read in step, line by
    # line as strings (batdeck_pop_line), so that ";", "[" and backslashes stay what they are
    foreach(text raw code keep)
        string(REPLACE "\r" "" ${text} "${${text}}")
    endforeach()
    set(count 0)
    set(lineno 0)
    while(NOT raw STREQUAL "" OR NOT code STREQUAL "" OR NOT keep STREQUAL "")
        batdeck_pop_line(raw raw_line)
        batdeck_pop_line(code code_line)
        batdeck_pop_line(keep keep_line)
        math(EXPR lineno "${lineno} + 1")
        if(raw_line MATCHES "firmware-ok")
            continue()
        endif()
        set(hits "")
        _batdeck_match_rules("${keep_line}" _include_rules hits)
        _batdeck_match_rules(" ${code_line} " _code_rules hits)
        if(NOT hits STREQUAL "")
            math(EXPR count "${count} + 1")
            string(STRIP "${raw_line}" shown)
            string(REPLACE ";" "," hits "${hits}")
            message("${file}:${lineno}: [${hits}] ${shown}")
        endif()
    endwhile()
    set(${out_count} ${count} PARENT_SCOPE)
endfunction()

# --- scan ------------------------------------------------------------------------------------
file(GLOB_RECURSE _headers RELATIVE "${INCLUDE_DIR}"
    "${INCLUDE_DIR}/batdeck/*.hpp" "${INCLUDE_DIR}/batdeck/*.h" "${INCLUDE_DIR}/batdeck/*.inc")
list(SORT _headers)
set(_firmware_headers "")
foreach(h IN LISTS _headers)
    if(NOT h MATCHES "^batdeck/(host|sim)/")
        list(APPEND _firmware_headers "${h}")
    endif()
endforeach()

list(LENGTH _firmware_headers _n_headers)
if(_n_headers EQUAL 0)
    message(FATAL_ERROR "no firmware-safe headers found under ${INCLUDE_DIR}/batdeck")
endif()

set(_total 0)
set(_clean_files "")
foreach(h IN LISTS _firmware_headers)
    _batdeck_check_file("${INCLUDE_DIR}/${h}" _count)
    math(EXPR _total "${_total} + ${_count}")
    if(_count EQUAL 0)
        list(APPEND _clean_files "${h}")
    endif()
endforeach()

if(EXPECT_VIOLATIONS)
    if(_clean_files)
        string(REPLACE ";" ", " _clean_files "${_clean_files}")
        message(FATAL_ERROR "self-test: expected violations but found none in: ${_clean_files}")
    endif()
    message(STATUS "self-test: all ${_n_headers} bad headers were flagged (${_total} lines)")
elseif(_total GREATER 0)
    message(FATAL_ERROR "${_total} firmware-safety violation(s) in ${_n_headers} firmware-safe headers "
                        "(headers outside batdeck/host/ and batdeck/sim/ must not use heap, "
                        "exceptions, RTTI, double or iostreams)")
else()
    message(STATUS "firmware-safe: ${_n_headers} headers checked, no violations")
endif()

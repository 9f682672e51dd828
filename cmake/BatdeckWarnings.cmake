# Compiler-flag helpers for batdeck's own targets (tests, benchmarks, examples, checks).
# Never applied to the INTERFACE target `batdeck`: consumers choose their own flags.
include_guard(GLOBAL)

# batdeck_set_warnings(<target>)
#   Strict warnings; -Werror unless BATDECK_WARNINGS_AS_ERRORS is OFF.
function(batdeck_set_warnings target)
    if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
        target_compile_options(${target} PRIVATE
            -Wall -Wextra -Wconversion -Wsign-conversion -Wdouble-promotion -Wshadow)
        if(BATDECK_WARNINGS_AS_ERRORS OR NOT DEFINED BATDECK_WARNINGS_AS_ERRORS)
            target_compile_options(${target} PRIVATE -Werror)
        endif()
    elseif(MSVC)
        target_compile_options(${target} PRIVATE /W4 /permissive-)
        if(BATDECK_WARNINGS_AS_ERRORS OR NOT DEFINED BATDECK_WARNINGS_AS_ERRORS)
            target_compile_options(${target} PRIVATE /WX)
        endif()
    endif()
endfunction()

# batdeck_set_sanitizers(<target>)
#   AddressSanitizer + UndefinedBehaviorSanitizer (abort on the first report) when
#   BATDECK_SANITIZE is ON; no-op otherwise.
function(batdeck_set_sanitizers target)
    if(NOT BATDECK_SANITIZE)
        return()
    endif()
    if(NOT CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
        message(FATAL_ERROR "BATDECK_SANITIZE needs GCC or Clang (have ${CMAKE_CXX_COMPILER_ID})")
    endif()
    set(_flags -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
    target_compile_options(${target} PRIVATE ${_flags})
    target_link_options(${target} PRIVATE ${_flags})
endfunction()

# Forbidden-symbol check of a linked bare-metal image (run as a script: cmake -P).
#
#   cmake -DNM=<arm-none-eabi-nm> -DIMAGE=<image.elf> [-DEXPECT_CATEGORIES=<cat;...>] -P this
#
# A batdeck firmware image must not contain any symbol of these categories:
#   heap        malloc, free, calloc, realloc, memalign, _sbrk and their newlib _r variants
#   new_delete  operator new / new[] / delete / delete[] (_Znw*, _Zna*, _Zdl*, _Zda*)
#   cxa         the C++ ABI runtime: __cxa_* (guards of local statics, throw, atexit, pure virtual)
#   unwind      the exception unwinder: _Unwind_*, __gxx_personality_*, __aeabi_unwind_cpp_pr*
#   rtti        type information: _ZTI* (typeinfo), _ZTS* (typeinfo names)
#   double      double-precision soft-float helpers: __aeabi_d*, __aeabi_*2d (f2d, i2d, ui2d, l2d,
#               ul2d), __aeabi_cd*, and libgcc's __*df* (__adddf3, __extendsfdf2, __fixdfsi ...)
# Without EXPECT_CATEGORIES the check passes only if none is found. With it (the self-test on a
# deliberately bad image) it passes only if every listed category is found.
cmake_minimum_required(VERSION 3.25)

if(NOT DEFINED NM OR NOT DEFINED IMAGE)
    message(FATAL_ERROR "usage: cmake -DNM=<nm> -DIMAGE=<elf> [-DEXPECT_CATEGORIES=...] -P ${CMAKE_CURRENT_LIST_FILE}")
endif()
if(NOT EXISTS "${IMAGE}")
    message(FATAL_ERROR "no such image: ${IMAGE}")
endif()

set(_categories heap new_delete cxa unwind rtti double)
set(_re_heap "^_?(malloc|free|calloc|realloc|memalign|valloc|pvalloc|aligned_alloc|_malloc_r|_free_r|_calloc_r|_realloc_r|_memalign_r|_sbrk|_sbrk_r|sbrk|__malloc_av_|__malloc_lock|_malloc_usable_size_r)$")
set(_re_new_delete "^_Z(nw|na|dl|da)")
set(_re_cxa "^__cxa_")
set(_re_unwind "^(_Unwind_|__gxx_personality_|__aeabi_unwind_cpp_pr|__cxa_end_cleanup|__gnu_unwind_)")
set(_re_rtti "^_ZT[IS]")
set(_re_double "^(__aeabi_(d[a-z0-9]*|[a-z0-9]*2d|cd[a-z0-9]*)|__[a-z]*df[a-z0-9]*)$")

execute_process(COMMAND "${NM}" "${IMAGE}" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${NM} ${IMAGE} failed: ${err}")
endif()
string(REPLACE "\n" ";" lines "${out}")

set(_found "")
set(_report "")
foreach(line IN LISTS lines)
    # "<address> <type> <name>" or "         U <name>"
    if(NOT line MATCHES "^[0-9a-fA-F ]+ [A-Za-z] (.+)$")
        continue()
    endif()
    set(name "${CMAKE_MATCH_1}")
    foreach(cat IN LISTS _categories)
        if(name MATCHES "${_re_${cat}}")
            list(APPEND _found ${cat})
            string(APPEND _report "  [${cat}] ${name}\n")
        endif()
    endforeach()
endforeach()
list(REMOVE_DUPLICATES _found)
get_filename_component(_image_name "${IMAGE}" NAME)

if(DEFINED EXPECT_CATEGORIES)
    set(_missing "")
    foreach(cat IN LISTS EXPECT_CATEGORIES)
        if(NOT cat IN_LIST _found)
            list(APPEND _missing ${cat})
        endif()
    endforeach()
    if(_missing)
        message(FATAL_ERROR "self-test: ${_image_name} should have been flagged for: ${_missing}\n"
                            "found:\n${_report}")
    endif()
    message(STATUS "self-test: ${_image_name} flagged for ${EXPECT_CATEGORIES} as expected:\n${_report}")
    return()
endif()

if(_found)
    message(FATAL_ERROR "${_image_name} links forbidden symbols (no heap, exceptions, RTTI or "
                        "double on the Crazyflie):\n${_report}")
endif()
message(STATUS "${_image_name}: no heap, new/delete, __cxa_*, _Unwind_*, RTTI or double helpers")

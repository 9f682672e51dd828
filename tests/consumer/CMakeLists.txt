# A minimal downstream project: proves that batdeck can be consumed both as an installed package
# and as a subdirectory. Driven by the consumer.* ctest tests (cmake/run_consumer_test.cmake).
cmake_minimum_required(VERSION 3.25)
project(batdeck_consumer LANGUAGES CXX)

set(BATDECK_CONSUMER_MODE "find_package" CACHE STRING "How to get batdeck: find_package or add_subdirectory")
set_property(CACHE BATDECK_CONSUMER_MODE PROPERTY STRINGS find_package add_subdirectory)
set(BATDECK_SOURCE_DIR "" CACHE PATH "batdeck source tree (add_subdirectory mode)")

if(BATDECK_CONSUMER_MODE STREQUAL "find_package")
    find_package(batdeck 0.2 REQUIRED CONFIG)
    message(STATUS "batdeck ${batdeck_VERSION} from ${batdeck_DIR}")
    # 0.x: a package of another minor version must not satisfy the request (compatibility.md)
    math(EXPR _other_minor "${batdeck_VERSION_MINOR} + 1")
    find_package(batdeck "${batdeck_VERSION_MAJOR}.${_other_minor}" QUIET CONFIG)
    if(batdeck_FOUND)
        message(FATAL_ERROR "batdeck ${batdeck_VERSION} accepted a request for "
                            "${batdeck_VERSION_MAJOR}.${_other_minor}")
    endif()
    find_package(batdeck 0.2 REQUIRED CONFIG)
    set(BATDECK_PACKAGE_VERSION "${batdeck_VERSION}")
elseif(BATDECK_CONSUMER_MODE STREQUAL "add_subdirectory")
    if(NOT EXISTS "${BATDECK_SOURCE_DIR}/CMakeLists.txt")
        message(FATAL_ERROR "BATDECK_SOURCE_DIR must point to the batdeck source tree")
    endif()
    add_subdirectory("${BATDECK_SOURCE_DIR}" batdeck)
    set(BATDECK_PACKAGE_VERSION "${batdeck_VERSION}")
    # as a subproject, batdeck adds nothing but its targets
    foreach(unexpected batdeck_tests batdeck_bench batdeck-demo batdeck_header_check)
        if(TARGET ${unexpected})
            message(FATAL_ERROR "batdeck as a subdirectory must not define ${unexpected}")
        endif()
    endforeach()
else()
    message(FATAL_ERROR "BATDECK_CONSUMER_MODE must be find_package or add_subdirectory")
endif()

if(NOT TARGET batdeck::batdeck)
    message(FATAL_ERROR "batdeck::batdeck is not defined")
endif()

add_executable(batdeck_consumer main.cpp)
target_link_libraries(batdeck_consumer PRIVATE batdeck::batdeck)
# the package's version and the headers' must agree (main.cpp compares them)
target_compile_definitions(batdeck_consumer PRIVATE
    "BATDECK_PACKAGE_VERSION=\"${BATDECK_PACKAGE_VERSION}\"")

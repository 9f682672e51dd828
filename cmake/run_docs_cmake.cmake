# cmake -DSNIPPET=<block.cmake> -DWORK=<dir> -DMODE=installed|subdirectory -DGENERATOR=<g>
#       -DCXX_COMPILER=<c++> [-DMAKE_PROGRAM=<make>] [-DCONFIG=<cfg>]
#       [-DPREFIX=<install prefix> (installed)] [-DBATDECK_SOURCE_DIR=<repo> (subdirectory)]
#       -P run_docs_cmake.cmake
# A guide's CMake consumer snippet (cmake/BatdeckDocsExamples.cmake, targets cmake_installed and
# cmake_subdirectory), used as a user would: a fresh project whose executable `my_app`
# (a frame through batdeck::reference_pipeline) is set up by the snippet, configured against
# the package installed by consumer.install (installed) or with the source tree at
# third_party/batdeck (subdirectory), built and run.
cmake_minimum_required(VERSION 3.25)

include("${CMAKE_CURRENT_LIST_DIR}/batdeck_consumer_steps.cmake")

if(NOT CONFIG)
    set(CONFIG Release)
endif()
file(REMOVE_RECURSE "${WORK}")
set(src "${WORK}/src")
set(bin "${WORK}/build")
file(MAKE_DIRECTORY "${src}")
file(READ "${SNIPPET}" snippet)
file(WRITE "${src}/CMakeLists.txt" "cmake_minimum_required(VERSION 3.25)
project(docs_snippet LANGUAGES CXX)
add_executable(my_app main.cpp)
# the guide's snippet:
${snippet}")
file(WRITE "${src}/main.cpp" [=[
#include <batdeck/batdeck.hpp>

#include <array>

int main() {
    batdeck::reference_pipeline pipeline;
    alignas(4) std::array<batdeck::IqSample, 340> frame{};
    frame.fill({1200, -800});
    for (std::size_t k = 150; k < 158; ++k) { frame[k] = {9000, 4000}; }
    const batdeck::Detection d = pipeline.process(frame);
    return d.has_target() && d.index == 150 ? 0 : 1;
}
]=])

set(find_prefix "")
if(MODE STREQUAL "installed")
    set(find_prefix "${PREFIX}")  # the snippet's comment: CMAKE_PREFIX_PATH=<prefix>
elseif(MODE STREQUAL "subdirectory")
    file(MAKE_DIRECTORY "${src}/third_party")
    file(CREATE_LINK "${BATDECK_SOURCE_DIR}" "${src}/third_party/batdeck" SYMBOLIC)
else()
    message(FATAL_ERROR "docs: MODE must be installed or subdirectory (got '${MODE}')")
endif()
batdeck_configure_consumer(docs "${src}" "${bin}" "${find_prefix}")
batdeck_build_and_run(docs "${bin}" my_app)

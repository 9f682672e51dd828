# Google Benchmark microbenchmarks (host). Not part of ctest; run build/<preset>/bench/batdeck_bench.
# Optimisation comes from the build type (Release: -O3 -DNDEBUG); no -march flags, so the numbers
# stay comparable between machines.
file(GLOB BATDECK_BENCH_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp")
list(SORT BATDECK_BENCH_SOURCES)
if(NOT BATDECK_BENCH_SOURCES)
    message(STATUS "batdeck: no bench/*_bench.cpp yet, batdeck_bench skipped")
    return()
endif()

find_package(benchmark REQUIRED)

set(BATDECK_BENCH_LIBRARY batdeck_host)
if(TARGET batdeck_sim)
    set(BATDECK_BENCH_LIBRARY batdeck_sim)
endif()

add_executable(batdeck_bench ${BATDECK_BENCH_SOURCES})
target_link_libraries(batdeck_bench PRIVATE benchmark::benchmark_main ${BATDECK_BENCH_LIBRARY})
batdeck_set_warnings(batdeck_bench)

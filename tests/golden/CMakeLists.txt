# Golden vectors (host side). The host test (golden_test.cpp, cortex_m4_model_test.cpp) is part of
# batdeck_tests through the tests/**/*_test.cpp glob; this adds the generator and its targets:
#
#   batdeck_generate_golden      the generator program (tests/golden/generate_golden.cpp)
#   batdeck_golden_regenerate    rewrites tests/golden/golden_vectors.hpp in the source tree
#   golden.generator_matches_committed   ctest: the generator's output equals the committed file
#
# The bare-metal image that checks the same vectors on the emulated Cortex-M4 is
# examples/stm32f405 (cross builds: cmake --preset m4).

set(BATDECK_GOLDEN_LIBRARY batdeck_host)
if(TARGET batdeck_sim)
    set(BATDECK_GOLDEN_LIBRARY batdeck_sim)
endif()

add_executable(batdeck_generate_golden generate_golden.cpp)
target_link_libraries(batdeck_generate_golden PRIVATE ${BATDECK_GOLDEN_LIBRARY})
batdeck_set_warnings(batdeck_generate_golden)

add_custom_target(batdeck_golden_regenerate
    COMMAND batdeck_generate_golden "${CMAKE_CURRENT_SOURCE_DIR}/golden_vectors.hpp"
    COMMENT "Regenerating tests/golden/golden_vectors.hpp (review the diff before committing)"
    VERBATIM)

add_test(NAME golden.generator_matches_committed
    COMMAND "${CMAKE_COMMAND}"
            "-DGENERATOR=$<TARGET_FILE:batdeck_generate_golden>"
            "-DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/golden_vectors.generated.hpp"
            "-DCOMMITTED=${CMAKE_CURRENT_SOURCE_DIR}/golden_vectors.hpp"
            -P "${CMAKE_CURRENT_SOURCE_DIR}/compare_generated.cmake")
set_tests_properties(golden.generator_matches_committed PROPERTIES LABELS golden TIMEOUT 120)

# Cortex-M4 instruction-count harness (cross builds only; driven by scripts/m4-cost.sh, which is a
# benchmark command, not a test):
#
#   batdeck_m4_cost            regions of the reference chain and of the adaptive pipeline between
#                              marker stores, counted by the QEMU TCG plugin insn_count_plugin.c
#                              (built by the script with the host compiler); also a self-checking
#                              image (kernels vs portable loops)
#   batdeck_m4_footprint       reference pipeline + OaController in static storage
#   batdeck_m4_footprint_adaptive  adaptive pipeline + OaController in static storage
#   batdeck_m4_footprint_base  the same image without them: the size difference is their cost
#
# ctest runs the cost image once without the plugin (m4.cost_image) so that it cannot rot, and the
# symbol check on all three images.

batdeck_add_m4_image(batdeck_m4_cost SOURCES cost_main.cpp pitch_catch_cost.cpp)
batdeck_add_qemu_test(m4.cost_image batdeck_m4_cost TIMEOUT 300)

batdeck_add_m4_image(batdeck_m4_footprint SOURCES footprint.cpp)
batdeck_add_m4_image(batdeck_m4_footprint_adaptive SOURCES footprint.cpp)
target_compile_definitions(batdeck_m4_footprint_adaptive PRIVATE BATDECK_FOOTPRINT_ADAPTIVE)
batdeck_add_m4_image(batdeck_m4_footprint_base SOURCES footprint.cpp)
target_compile_definitions(batdeck_m4_footprint_base PRIVATE BATDECK_FOOTPRINT_BASE)

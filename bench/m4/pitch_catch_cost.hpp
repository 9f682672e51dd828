// SPDX-License-Identifier: Apache-2.0
#pragma once
// The pitch-catch rows of batdeck_m4_cost (pitch_catch_cost.cpp).

#include <cstdint>

namespace batdeck_cost {

/// Runs 118 measured pitch-catch periods in region `region`; 0 when the deck started.
unsigned pitch_catch_costs(std::uint32_t region);
/// The pitch-catch deck's state: array, pipelines and listen pipelines, geometry, picture,
/// controller, the shared frame buffer.
std::uint32_t pitch_catch_state_bytes();

}  // namespace batdeck_cost

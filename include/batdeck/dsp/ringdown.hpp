// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Ringdown mask (paper: "OA Algorithm Implementation"): after transmitting, the PMUT rings
/// for the first samples of every measurement (20 at N = 4, about 0.27 m), far above any
/// echo threshold. Those samples never produce a detection, and the firmware pipelines do not
/// even filter them (no state is kept for them).

#include <cstddef>

namespace batdeck {

template <std::size_t R>
struct RingdownMask {
    /// First sample index that may produce a detection.
    static constexpr std::size_t first_eligible = R;
    [[nodiscard]] static constexpr bool eligible(std::size_t i) noexcept { return i >= R; }
};

/// The paper's mask: 20 samples at N = 4.
inline constexpr std::size_t paper_ringdown_samples = 20;

}  // namespace batdeck

// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Ringdown mask (paper: "OA Algorithm Implementation"): after transmitting, the PMUT rings
/// for the first samples of every measurement, far above any echo threshold. The pipelines
/// take the mask length R as a template parameter and keep no filter state for those
/// samples, so they can never produce a detection.

#include <cstddef>

namespace batdeck {

/// The paper's mask: 20 samples at ODR divider 4 (about 0.27 m).
inline constexpr std::size_t paper_ringdown_samples = 20;

}  // namespace batdeck

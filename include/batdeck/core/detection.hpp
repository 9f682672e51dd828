// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// What one measurement says about the closest obstacle.

#include <cstdint>

#include "batdeck/core/status.hpp"

namespace batdeck {

/// Result of one frame. `status != ok` means the frame was rejected (no fresh data);
/// otherwise `target` says whether anything crossed the threshold after the ringdown mask.
/// A missing target means free range up to the end of the frame (paper: "no obstacle
/// detected" is treated as the farthest distance), never "unknown".
struct Detection {
    /// ok, or why the frame was rejected.
    FrameStatus status = FrameStatus::ok;
    /// Something crossed the threshold after the ringdown mask.
    bool target = false;
    std::uint16_t index = 0;     ///< first sample whose filtered magnitude exceeds the threshold
    float refined_index = 0.0F;  ///< fractional index of the threshold crossing (linear)
    float distance_m = 0.0F;  ///< one-way distance of `refined_index` (or `index`), CIC-corrected
    float amplitude = 0.0F;   ///< filtered magnitude at `index`, in sensor LSB

    /// The frame was processed (not rejected): fresh data for the controller.
    [[nodiscard]] constexpr bool valid() const noexcept { return status == FrameStatus::ok; }
    /// The frame was processed and an obstacle was found.
    [[nodiscard]] constexpr bool has_target() const noexcept { return valid() && target; }

    /// The Detection of a frame rejected for `why` (no target, no distance).
    [[nodiscard]] static constexpr Detection rejected(FrameStatus why) noexcept {
        Detection d;
        d.status = why;
        return d;
    }
};

}  // namespace batdeck

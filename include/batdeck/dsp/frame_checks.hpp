// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Checks a raw frame must pass before it may touch any filter state. A frame that breaks
/// the signal model would otherwise pull the slow-time filter towards nonsense for several
/// measurements (an all-zero frame lowers it by 1/K_s, a NaN poisons it for good).
/// The I/Q checks stop at the first sample that proves the frame alive, so on real data
/// they cost a few instructions per frame.

#include <cstddef>
#include <cstdint>
#include <span>

#include "batdeck/core/iq_sample.hpp"
#include "batdeck/core/status.hpp"

namespace batdeck {

/// I/Q frame: length, all zero, every sample after the mask clipped.
[[nodiscard]] constexpr FrameStatus
check_frame(std::span<const IqSample> frame, std::size_t expected, std::size_t ringdown) noexcept {
    if (frame.size() != expected) { return FrameStatus::wrong_length; }
    bool alive = false;
    for (const IqSample& s : frame) {
        if (s.q != 0 || s.i != 0) {
            alive = true;
            break;
        }
    }
    if (!alive) { return FrameStatus::all_zero; }
    for (std::size_t i = ringdown; i < frame.size(); ++i) {
        if (!is_clipped(frame[i])) { return FrameStatus::ok; }
    }
    return FrameStatus::saturated;
}

/// On-sensor amplitude frame: length, all zero, every sample from `ringdown` on at the uint16
/// full scale (65535: the receive chain clipped, or a bus read stuck high, which an
/// amplitude frame cannot tell apart). Always inlined: on real data it stops at the first
/// sample or two, fewer instructions than a call.
[[nodiscard, gnu::always_inline]] constexpr FrameStatus
check_frame(std::span<const std::uint16_t> frame, std::size_t expected,
            std::size_t ringdown = 0) noexcept {
    if (frame.size() != expected) { return FrameStatus::wrong_length; }
    std::size_t i = 0;
    while (i < frame.size() && frame[i] == 0) { ++i; }
    if (i == frame.size()) { return FrameStatus::all_zero; }
    for (std::size_t k = ringdown; k < frame.size(); ++k) {
        if (frame[k] != 0xFFFFU) { return FrameStatus::ok; }
    }
    return FrameStatus::saturated;
}

/// Float magnitude frame: length, NaN / infinite / negative anywhere, all zero.
[[nodiscard]] constexpr FrameStatus check_frame(std::span<const float> frame, std::size_t expected,
                                                std::size_t = 0) noexcept {
    if (frame.size() != expected) { return FrameStatus::wrong_length; }
    bool any = false;
    for (const float m : frame) {
        if (!(m >= 0.0F && m <= 3.0e38F)) { return FrameStatus::non_finite; }  // NaN fails too
        any = any || m > 0.0F;
    }
    return any ? FrameStatus::ok : FrameStatus::all_zero;
}

}  // namespace batdeck

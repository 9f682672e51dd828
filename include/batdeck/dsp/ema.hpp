// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Slow-time EMA across measurements (paper: "Motor Noise", K_s = 3 halves the noise std):
/// for every sample index i, y[i]_n = (K_s - 1)/K_s * y[i]_{n-1} + x[i]_n / K_s,
/// computed as y += (x - y) / K_s. The state is one value per sample index, held in the
/// object, so `sizeof` is its RAM cost.
///
/// First frame: the state is seeded with the first frame itself (y_0 = x_0), so the filter
/// starts at the true level instead of ramping up from zero for several measurements (a ramp
/// from zero would hide obstacles at start-up). `reset()` returns to that unseeded state.
/// K_s = 1 is the identity.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "batdeck/core/fixed.hpp"
#include "batdeck/profile/arch.hpp"

namespace batdeck {

template <class T, std::size_t N, std::size_t Ks>
class SlowTimeEma;

/// Mag16 version: the update rounds (x - y) / K_s to the nearest half-LSB step without a
/// division (see `round_div`). Error against the real-valued recursion fed the same inputs:
/// each step rounds by at most (K_s - 1) / (2 K_s) steps for odd K_s (d / K_s is never a
/// tie) and 1/2 step for powers of two, and the recursion shrinks old error by
/// (K_s - 1) / K_s, so the deviation stays within (K_s - 1) / 2 half-LSB steps for odd K_s,
/// that is 0.5 LSB at K_s = 3 (the paper's value), and K_s / 4 LSB for powers of two (both
/// bounds are reached and tested).
template <std::size_t N, std::size_t Ks>
class SlowTimeEma<Mag16, N, Ks> {
    static_assert(N >= 1, "SlowTimeEma: the frame must hold at least one sample");
    static_assert(Ks >= 1, "SlowTimeEma: K_s must be at least 1 (K_s = 1 is the identity)");
    static_assert(Ks <= 1024, "SlowTimeEma: K_s above 1024 is not supported");
    static_assert(detail::is_power_of_two(static_cast<std::uint32_t>(Ks)) || (Ks % 2) == 1,
                  "SlowTimeEma<Mag16>: K_s must be odd or a power of two (exact rounding "
                  "without division)");

public:
    using value_type = Mag16;
    static constexpr std::size_t size = N;
    static constexpr std::size_t smoothing = Ks;

    constexpr void reset() noexcept {
        state_ = {};
        seeded_ = false;
    }
    [[nodiscard]] constexpr bool seeded() const noexcept { return seeded_; }
    /// Call after the last sample of a frame has been fed.
    constexpr void end_frame() noexcept { seeded_ = true; }

    /// Feed sample i of the current frame; returns the filtered value.
    [[nodiscard]] constexpr Mag16 operator()(std::size_t i, Mag16 x) noexcept {
        return seeded_ ? update(i, x) : seed(i, x);
    }
    // Always inlined: a few instructions, called per sample (out of line at -Os when several
    // loops use them).
    [[gnu::always_inline]] constexpr Mag16 seed(std::size_t i, Mag16 x) noexcept {
        return state_[i] = x;
    }
    [[gnu::always_inline]] constexpr Mag16 update(std::size_t i, Mag16 x) noexcept {
        const std::int32_t y = state_[i];
        const std::int32_t d = std::int32_t{x} - y;
        return state_[i] = static_cast<Mag16>(y + round_div<static_cast<std::uint32_t>(Ks)>(d));
    }

    /// The filtered frame (the state after the latest frame).
    [[nodiscard]] constexpr std::span<const Mag16, N> values() const noexcept { return state_; }
    [[nodiscard]] constexpr Mag16* data() noexcept { return state_.data(); }

private:
    std::array<Mag16, N> state_{};
    bool seeded_ = false;
};

/// Float version (host studies; 4 bytes per sample). The product is rounded before the add
/// (`arch::rounded`), so FMA contraction cannot make firmware and host disagree.
template <std::size_t N, std::size_t Ks>
class SlowTimeEma<float, N, Ks> {
    static_assert(N >= 1, "SlowTimeEma: the frame must hold at least one sample");
    static_assert(Ks >= 1, "SlowTimeEma: K_s must be at least 1 (K_s = 1 is the identity)");

public:
    using value_type = float;
    static constexpr std::size_t size = N;
    static constexpr std::size_t smoothing = Ks;

    constexpr void reset() noexcept {
        state_ = {};
        seeded_ = false;
    }
    [[nodiscard]] constexpr bool seeded() const noexcept { return seeded_; }
    constexpr void end_frame() noexcept { seeded_ = true; }

    [[nodiscard]] float operator()(std::size_t i, float x) noexcept {
        return seeded_ ? update(i, x) : seed(i, x);
    }
    constexpr float seed(std::size_t i, float x) noexcept { return state_[i] = x; }
    float update(std::size_t i, float x) noexcept {
        if constexpr (Ks == 1) {
            return state_[i] = x;
        } else {
            const float y = state_[i];
            return state_[i] = y + arch::rounded((x - y) * weight);
        }
    }

    [[nodiscard]] constexpr std::span<const float, N> values() const noexcept { return state_; }
    [[nodiscard]] constexpr float* data() noexcept { return state_.data(); }

private:
    static constexpr float weight = 1.0F / static_cast<float>(Ks);
    std::array<float, N> state_{};
    bool seeded_ = false;
};

}  // namespace batdeck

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

/// One Mag16 EMA update, y + round((x - y) / K_s): `divide` is `round_div<K_s>` for a
/// compile-time K_s or a RoundDivider for one chosen at run time (host tools), so both
/// pipelines run this one formula.
template <class Divide>
[[nodiscard, gnu::always_inline]] constexpr Mag16 ema_step(Mag16 y, Mag16 x,
                                                           const Divide& divide) noexcept {
    const std::int32_t old = y;
    return static_cast<Mag16>(old + divide(std::int32_t{x} - old));
}

namespace detail {

/// What both number types share: one state value per sample index and the seeded flag.
template <class T, std::size_t N>
class EmaState {
    static_assert(N >= 1, "SlowTimeEma: the frame must hold at least one sample");

public:
    using value_type = T;
    static constexpr std::size_t size = N;

    constexpr void reset() noexcept {
        state_ = {};
        seeded_ = false;
    }
    [[nodiscard]] constexpr bool seeded() const noexcept { return seeded_; }
    /// Call after the last sample of a frame has been fed.
    constexpr void end_frame() noexcept { seeded_ = true; }
    // Always inlined: called per sample (out of line at -Os when several loops use it).
    [[gnu::always_inline]] constexpr T seed(std::size_t i, T x) noexcept { return state_[i] = x; }

    /// The filtered frame (the state after the latest frame).
    [[nodiscard]] constexpr std::span<const T, N> values() const noexcept { return state_; }
    [[nodiscard]] constexpr T* data() noexcept { return state_.data(); }

protected:
    std::array<T, N> state_{};
    bool seeded_ = false;
};

}  // namespace detail

/// Mag16 version: the update rounds (x - y) / K_s to the nearest half-LSB step without a
/// division (see `round_div`). Error against the real-valued recursion fed the same inputs:
/// each step rounds by at most (K_s - 1) / (2 K_s) steps for odd K_s (d / K_s is never a
/// tie) and 1/2 step for powers of two, and the recursion shrinks old error by
/// (K_s - 1) / K_s, so the deviation stays within (K_s - 1) / 2 half-LSB steps for odd K_s,
/// that is 0.5 LSB at K_s = 3 (the paper's value), and K_s / 4 LSB for powers of two (both
/// bounds are reached and tested).
template <std::size_t N, std::size_t Ks>
class SlowTimeEma<Mag16, N, Ks> : public detail::EmaState<Mag16, N> {
    static_assert(Ks >= 1, "SlowTimeEma: K_s must be at least 1 (K_s = 1 is the identity)");
    static_assert(Ks <= 1024, "SlowTimeEma: K_s above 1024 is not supported");
    static_assert(detail::is_power_of_two(static_cast<std::uint32_t>(Ks)) || (Ks % 2) == 1,
                  "SlowTimeEma<Mag16>: K_s must be odd or a power of two (exact rounding "
                  "without division)");

    using detail::EmaState<Mag16, N>::state_;

public:
    static constexpr std::size_t smoothing = Ks;  ///< K_s

    /// Feed sample i of the current frame; returns the filtered value.
    [[nodiscard]] constexpr Mag16 operator()(std::size_t i, Mag16 x) noexcept {
        return this->seeded_ ? update(i, x) : this->seed(i, x);
    }
    /// One EMA step for sample i of a seeded filter (operator() after the first frame);
    /// returns the filtered value.
    // Always inlined: a few instructions, called per sample (out of line at -Os when several
    // loops use them).
    [[gnu::always_inline]] constexpr Mag16 update(std::size_t i, Mag16 x) noexcept {
        return state_[i] = ema_step(
                   state_[i], x, [](std::int32_t d) constexpr noexcept {
                       return round_div<static_cast<std::uint32_t>(Ks)>(d);
                   });
    }
};

/// Float version (host studies; 4 bytes per sample). The product is rounded before the add
/// (`arch::rounded`), so FMA contraction cannot make firmware and host disagree.
template <std::size_t N, std::size_t Ks>
class SlowTimeEma<float, N, Ks> : public detail::EmaState<float, N> {
    static_assert(Ks >= 1, "SlowTimeEma: K_s must be at least 1 (K_s = 1 is the identity)");
    using detail::EmaState<float, N>::state_;

public:
    static constexpr std::size_t smoothing = Ks;  ///< K_s

    /// Feed sample i of the current frame; returns the filtered value.
    [[nodiscard]] float operator()(std::size_t i, float x) noexcept {
        return this->seeded_ ? update(i, x) : this->seed(i, x);
    }
    /// One EMA step for sample i of a seeded filter; returns the filtered value.
    float update(std::size_t i, float x) noexcept {
        if constexpr (Ks == 1) {
            return state_[i] = x;
        } else {
            const float y = state_[i];
            return state_[i] = y + arch::rounded((x - y) * weight);
        }
    }

private:
    static constexpr float weight = 1.0F / static_cast<float>(Ks);
};

}  // namespace batdeck

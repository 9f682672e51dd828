// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Fast-time box filter (paper: "Motor Noise"): y[i] = sum_{j = i-K_f+1 .. i} x[j] / K_f,
/// the causal mean of the last K_f samples of one measurement. O(1) per sample with a running
/// sum and a ring of the last K_f inputs held in the object. Samples before the first one of
/// a frame count as zero; `reset()` starts a new frame. K_f = 1 (the paper's reference) is
/// the identity and costs nothing.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "batdeck/core/fixed.hpp"

namespace batdeck {

template <class T, std::size_t Kf>
class FastTimeBox;

/// One box step over a caller-held ring of the last K_f inputs (K_f = ring.size()): returns
/// the new running sum. The compile-time box and the host's runtime-shaped pipeline both run
/// it; the caller divides by K_f.
template <class T, class Sum, std::size_t Extent, class Pos>
constexpr Sum box_push(std::span<T, Extent> ring, Pos& pos, Sum& sum, T x) noexcept {
    sum += x;
    sum -= ring[pos];
    ring[pos] = x;
    pos = static_cast<std::size_t>(pos) + 1 == ring.size() ? Pos{0} : static_cast<Pos>(pos + 1);
    return sum;
}

namespace detail {

/// What both number types share for K_f > 1: the ring of the last K_f inputs and its sum.
template <class T, class Sum, std::size_t Kf>
class BoxRing {
    static_assert(Kf >= 1, "FastTimeBox: K_f must be at least 1 (K_f = 1 is the identity)");
    static_assert(Kf <= 64, "FastTimeBox: K_f above 64 is not supported");

public:
    using value_type = T;
    static constexpr std::size_t length = Kf;

    constexpr void reset() noexcept {
        ring_ = {};
        pos_ = 0;
        sum_ = Sum{};
    }

protected:
    constexpr Sum push(T x) noexcept { return box_push(std::span<T, Kf>(ring_), pos_, sum_, x); }

    std::array<T, Kf> ring_{};
    std::uint8_t pos_ = 0;
    Sum sum_{};
};

/// K_f = 1 (the paper's reference): the identity, with no state at all.
template <class T>
class IdentityBox {
public:
    using value_type = T;
    static constexpr std::size_t length = 1;
    constexpr void reset() noexcept {}
    [[nodiscard]] constexpr T operator()(T x) const noexcept { return x; }
};

}  // namespace detail

/// Mag16 version: exact integer mean, halves rounded up, with no division.
template <std::size_t Kf>
class FastTimeBox<Mag16, Kf> : public detail::BoxRing<Mag16, std::uint32_t, Kf> {
public:
    /// Pushes the next sample; returns the mean of the latest K_f (zeros before the frame).
    [[nodiscard]] constexpr Mag16 operator()(Mag16 x) noexcept {
        return static_cast<Mag16>(
            round_div_unsigned<static_cast<std::uint32_t>(Kf)>(this->push(x)));
    }
};

/// Float version: running sum times 1/K_f. The sum is exact while the inputs are integers
/// (< 2^24 in total). For fractional inputs the rounding errors of adding and removing would
/// add up like a random walk over a frame, so the sum is recomputed from the ring each time
/// the ring wraps (O(1) per sample on average): the drift then stays within a few ulp of the
/// largest input (tested).
template <std::size_t Kf>
class FastTimeBox<float, Kf> : public detail::BoxRing<float, float, Kf> {
    using detail::BoxRing<float, float, Kf>::ring_;
    using detail::BoxRing<float, float, Kf>::pos_;
    using detail::BoxRing<float, float, Kf>::sum_;

public:
    /// Pushes the next sample; returns the mean of the latest K_f (zeros before the frame).
    [[nodiscard]] constexpr float operator()(float x) noexcept {
        (void)this->push(x);
        if (pos_ == 0) {  // resynchronise: no drift carried from one ring turn to the next
            float exact = 0.0F;
            for (const float v : ring_) { exact += v; }
            sum_ = exact;
        }
        const float mean = sum_ * inverse;
        return mean > 0.0F ? mean : 0.0F;  // drift must not make a magnitude negative
    }

private:
    static constexpr float inverse = 1.0F / static_cast<float>(Kf);
};

template <>
class FastTimeBox<Mag16, 1> : public detail::IdentityBox<Mag16> {};
template <>
class FastTimeBox<float, 1> : public detail::IdentityBox<float> {};

}  // namespace batdeck

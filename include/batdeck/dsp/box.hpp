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

/// One Mag16 box step over a caller-held ring of the last K_f inputs (K_f = ring.size()):
/// returns the new running sum. The compile-time box and the host's runtime-shaped pipeline
/// both run it; the caller divides by K_f.
template <std::size_t Extent, class Pos>
constexpr std::uint32_t box_push(std::span<Mag16, Extent> ring, Pos& pos, std::uint32_t& sum,
                                 Mag16 x) noexcept {
    sum += x;
    sum -= ring[pos];
    ring[pos] = x;
    pos = static_cast<std::size_t>(pos) + 1 == ring.size() ? Pos{0} : static_cast<Pos>(pos + 1);
    return sum;
}

/// Mag16 version: exact integer mean, halves rounded up, with no division.
template <std::size_t Kf>
class FastTimeBox<Mag16, Kf> {
    static_assert(Kf >= 1, "FastTimeBox: K_f must be at least 1 (K_f = 1 is the identity)");
    static_assert(Kf <= 64, "FastTimeBox: K_f above 64 is not supported");

public:
    using value_type = Mag16;
    static constexpr std::size_t length = Kf;

    constexpr void reset() noexcept {
        if constexpr (Kf > 1) {
            ring_ = {};
            pos_ = 0;
            sum_ = 0;
        }
    }

    [[nodiscard]] constexpr Mag16 operator()(Mag16 x) noexcept {
        if constexpr (Kf == 1) {
            return x;
        } else {
            return static_cast<Mag16>(round_div_unsigned<static_cast<std::uint32_t>(Kf)>(
                box_push(std::span<Mag16, Kf>(ring_), pos_, sum_, x)));
        }
    }

private:
    struct Empty {};
    using Ring = std::conditional_t<(Kf > 1), std::array<Mag16, Kf>, Empty>;
    [[no_unique_address]] Ring ring_{};
    std::uint8_t pos_ = 0;
    std::uint32_t sum_ = 0;
};

/// Float version: running sum times 1/K_f. The sum is exact while the inputs are integers
/// (< 2^24 in total). For fractional inputs the rounding errors of adding and removing would
/// add up like a random walk over a frame (~40 ulp of full scale over 1360 samples), so the
/// sum is recomputed from the ring each time the ring wraps (O(1) per sample on average):
/// the drift then stays within a few ulp of the largest input (tested).
template <std::size_t Kf>
class FastTimeBox<float, Kf> {
    static_assert(Kf >= 1, "FastTimeBox: K_f must be at least 1 (K_f = 1 is the identity)");
    static_assert(Kf <= 64, "FastTimeBox: K_f above 64 is not supported");

public:
    using value_type = float;
    static constexpr std::size_t length = Kf;

    constexpr void reset() noexcept {
        if constexpr (Kf > 1) {
            ring_ = {};
            pos_ = 0;
            sum_ = 0.0F;
        }
    }

    [[nodiscard]] constexpr float operator()(float x) noexcept {
        if constexpr (Kf == 1) {
            return x;
        } else {
            sum_ += x;
            sum_ -= ring_[pos_];
            ring_[pos_] = x;
            pos_ = pos_ + 1 == Kf ? 0 : pos_ + 1;
            if (pos_ == 0) {  // resynchronise: no drift carried from one ring turn to the next
                float exact = 0.0F;
                for (const float v : ring_) { exact += v; }
                sum_ = exact;
            }
            const float mean = sum_ * inverse;
            return mean > 0.0F ? mean : 0.0F;  // drift must not make a magnitude negative
        }
    }

private:
    static constexpr float inverse = 1.0F / static_cast<float>(Kf);
    struct Empty {};
    using Ring = std::conditional_t<(Kf > 1), std::array<float, Kf>, Empty>;
    [[no_unique_address]] Ring ring_{};
    std::uint8_t pos_ = 0;
    float sum_ = 0.0F;
};

/// K_f = 1 (the paper's reference): the identity, with no state at all.
template <>
class FastTimeBox<Mag16, 1> {
public:
    using value_type = Mag16;
    static constexpr std::size_t length = 1;
    constexpr void reset() noexcept {}
    [[nodiscard]] constexpr Mag16 operator()(Mag16 x) const noexcept { return x; }
};

template <>
class FastTimeBox<float, 1> {
public:
    using value_type = float;
    static constexpr std::size_t length = 1;
    constexpr void reset() noexcept {}
    [[nodiscard]] constexpr float operator()(float x) const noexcept { return x; }
};

}  // namespace batdeck

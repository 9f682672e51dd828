// SPDX-License-Identifier: Apache-2.0
// check_frame: what a raw frame must pass before it may touch filter state.

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "batdeck/dsp/frame_checks.hpp"

namespace {

using batdeck::check_frame;
using batdeck::FrameStatus;
using batdeck::IqSample;

TEST(FrameChecks, IqLength) {
    const std::vector<IqSample> f(340, IqSample{100, 0});
    EXPECT_EQ(check_frame(std::span<const IqSample>(f), 340, 20), FrameStatus::ok);
    EXPECT_EQ(check_frame(std::span<const IqSample>(f), 339, 20), FrameStatus::wrong_length);
    EXPECT_EQ(check_frame(std::span<const IqSample>(f), 341, 20), FrameStatus::wrong_length);
    EXPECT_EQ(check_frame(std::span<const IqSample>(), 340, 20), FrameStatus::wrong_length);
    EXPECT_EQ(check_frame(std::span<const IqSample>(), 0, 0), FrameStatus::all_zero)
        << "an empty frame of the expected (zero) length holds no data";
}

TEST(FrameChecks, IqAllZero) {
    std::vector<IqSample> f(340, IqSample{0, 0});
    EXPECT_EQ(check_frame(std::span<const IqSample>(f), 340, 20), FrameStatus::all_zero);
    for (const std::size_t k : {0U, 19U, 20U, 339U}) {
        for (const IqSample s : {IqSample{1, 0}, IqSample{0, -1}}) {
            std::vector<IqSample> g = f;
            g[k] = s;
            EXPECT_EQ(check_frame(std::span<const IqSample>(g), 340, 20), FrameStatus::ok)
                << "one non-zero component anywhere (k = " << k << ") makes it alive";
        }
    }
}

TEST(FrameChecks, IqSaturatedOnlyAfterTheMask) {
    std::vector<IqSample> f(340, IqSample{-32768, 12});
    EXPECT_EQ(check_frame(std::span<const IqSample>(f), 340, 20), FrameStatus::saturated);
    // the mask does not count: an unclipped ringdown with everything after it clipped
    for (std::size_t k = 0; k < 20; ++k) { f[k] = IqSample{100, 100}; }
    EXPECT_EQ(check_frame(std::span<const IqSample>(f), 340, 20), FrameStatus::saturated);
    // one unclipped sample after the mask: ok
    for (const std::size_t k : {20U, 200U, 339U}) {
        std::vector<IqSample> g = f;
        g[k] = IqSample{32766, -32766};
        EXPECT_EQ(check_frame(std::span<const IqSample>(g), 340, 20), FrameStatus::ok) << k;
    }
    // every kind of clipped sample
    const std::array<IqSample, 5> clipped{
        {{32767, 0}, {0, 32767}, {-32767, 0}, {0, -32768}, {-32768, -32768}}};
    for (const IqSample c : clipped) {
        const std::vector<IqSample> g(340, c);
        EXPECT_EQ(check_frame(std::span<const IqSample>(g), 340, 20), FrameStatus::saturated);
    }
    // the ringdown parameter is honoured
    std::vector<IqSample> h(40, IqSample{32767, 32767});
    h[9] = IqSample{1, 1};
    EXPECT_EQ(check_frame(std::span<const IqSample>(h), 40, 10), FrameStatus::saturated);
    EXPECT_EQ(check_frame(std::span<const IqSample>(h), 40, 9), FrameStatus::ok);
}

TEST(FrameChecks, ZeroBeatsSaturated) {
    // all-zero is reported first (the order in which a dead sensor shows)
    const std::vector<IqSample> f(340, IqSample{0, 0});
    EXPECT_EQ(check_frame(std::span<const IqSample>(f), 340, 20), FrameStatus::all_zero);
    // mask zero, rest clipped: saturated
    std::vector<IqSample> g(340, IqSample{32767, 0});
    for (std::size_t k = 0; k < 20; ++k) { g[k] = IqSample{0, 0}; }
    EXPECT_EQ(check_frame(std::span<const IqSample>(g), 340, 20), FrameStatus::saturated);
}

TEST(FrameChecks, Amplitudes) {
    std::vector<std::uint16_t> a(340, 0);
    EXPECT_EQ(check_frame(std::span<const std::uint16_t>(a), 340), FrameStatus::all_zero);
    a[339] = 1;
    EXPECT_EQ(check_frame(std::span<const std::uint16_t>(a), 340), FrameStatus::ok);
    EXPECT_EQ(check_frame(std::span<const std::uint16_t>(a), 341), FrameStatus::wrong_length);
}

TEST(FrameChecks, AmplitudesAtFullScaleAfterTheMaskAreSaturated) {
    // Every sample at 65535: the uint16 output clipped, or a bus read stuck high (0xFFFF
    // words). Processed, it reads as an obstacle at the mask's edge and pulls the slow-time
    // filter up for several frames.
    std::vector<std::uint16_t> full(340, 65535);
    EXPECT_EQ(check_frame(std::span<const std::uint16_t>(full), 340), FrameStatus::saturated);
    EXPECT_EQ(check_frame(std::span<const std::uint16_t>(full), 340, 20), FrameStatus::saturated);
    // A close wall saturates some samples, not all: a valid frame.
    std::vector<std::uint16_t> wall(340, 1500);
    for (std::size_t k = 30; k < 60; ++k) { wall[k] = 65535; }
    EXPECT_EQ(check_frame(std::span<const std::uint16_t>(wall), 340), FrameStatus::ok);
    // Before the mask anything goes, as for I/Q frames.
    for (std::size_t k = 0; k < 20; ++k) { full[k] = 700; }
    EXPECT_EQ(check_frame(std::span<const std::uint16_t>(full), 340, 20), FrameStatus::saturated);
    EXPECT_EQ(check_frame(std::span<const std::uint16_t>(full), 340), FrameStatus::ok);
    full[339] = 65534;
    EXPECT_EQ(check_frame(std::span<const std::uint16_t>(full), 340, 20), FrameStatus::ok);
    // All zero wins over saturated (nothing at full scale), and leading zeros do not hide it.
    std::vector<std::uint16_t> late(340, 0);
    for (std::size_t k = 300; k < 340; ++k) { late[k] = 65535; }
    EXPECT_EQ(check_frame(std::span<const std::uint16_t>(late), 340, 300), FrameStatus::saturated);
    EXPECT_EQ(check_frame(std::span<const std::uint16_t>(late), 340), FrameStatus::ok);
}

TEST(FrameChecks, FloatMagnitudes) {
    std::vector<float> m(340, 0.0F);
    EXPECT_EQ(check_frame(std::span<const float>(m), 340), FrameStatus::all_zero);
    m[5] = -0.0F;
    EXPECT_EQ(check_frame(std::span<const float>(m), 340), FrameStatus::all_zero) << "-0 is zero";
    m[5] = std::numeric_limits<float>::denorm_min();
    EXPECT_EQ(check_frame(std::span<const float>(m), 340), FrameStatus::ok);
    m[5] = 46340.95F;
    EXPECT_EQ(check_frame(std::span<const float>(m), 340), FrameStatus::ok);
    m[5] = 3.0e38F;
    EXPECT_EQ(check_frame(std::span<const float>(m), 340), FrameStatus::ok);
    for (const float bad :
         {std::numeric_limits<float>::quiet_NaN(), -std::numeric_limits<float>::quiet_NaN(),
          std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
          std::numeric_limits<float>::max(), -1.0F, -std::numeric_limits<float>::denorm_min()}) {
        for (const std::size_t k : {0U, 170U, 339U}) {
            std::vector<float> g(340, 1700.0F);
            g[k] = bad;
            EXPECT_EQ(check_frame(std::span<const float>(g), 340), FrameStatus::non_finite)
                << bad << " at " << k;
        }
    }
    // a bad value in an otherwise zero frame is non-finite, not all-zero
    std::vector<float> z(340, 0.0F);
    z[300] = std::numeric_limits<float>::quiet_NaN();
    EXPECT_EQ(check_frame(std::span<const float>(z), 340), FrameStatus::non_finite);
    EXPECT_EQ(check_frame(std::span<const float>(z), 339), FrameStatus::wrong_length);
}

TEST(FrameChecks, Constexpr) {
    constexpr std::array<IqSample, 4> f{{{0, 0}, {0, 0}, {3, 4}, {0, 0}}};
    static_assert(check_frame(std::span<const IqSample>(f), 4, 1) == FrameStatus::ok);
    static_assert(check_frame(std::span<const IqSample>(f), 5, 1) == FrameStatus::wrong_length);
    constexpr std::array<IqSample, 2> c{{{32767, 0}, {-32768, 0}}};
    static_assert(check_frame(std::span<const IqSample>(c), 2, 0) == FrameStatus::saturated);
    EXPECT_TRUE(true);
}

}  // namespace

// SPDX-License-Identifier: Apache-2.0
// IqSample: SonicLib's ch_iq_sample_t layout, i² + q² without overflow, clipping test.

#include <gtest/gtest.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <random>
#include <type_traits>

#include "batdeck/core/iq_sample.hpp"

namespace {

using batdeck::IqSample;

TEST(IqSample, LayoutIsSonicLibs) {
    static_assert(sizeof(IqSample) == 4);
    static_assert(alignof(IqSample) == 2);
    static_assert(offsetof(IqSample, q) == 0);
    static_assert(offsetof(IqSample, i) == 2);
    static_assert(std::is_trivially_copyable_v<IqSample>);
    static_assert(std::is_standard_layout_v<IqSample>);
    static_assert(sizeof(std::array<IqSample, 340>) == 1360);  // the paper's 340 x 2 x 2 bytes
    EXPECT_EQ(sizeof(IqSample), 4U);
}

TEST(IqSample, BytesFromTheBusAreQThenILittleEndian) {
    // What ch_get_iq_data leaves in memory for q = 1, i = 2.
    const unsigned char bytes[4] = {0x01, 0x00, 0x02, 0x00};
    IqSample s{};
    std::memcpy(&s, bytes, sizeof s);
    EXPECT_EQ(s.q, 1);
    EXPECT_EQ(s.i, 2);

    const unsigned char neg[4] = {0x00, 0x80, 0xFF, 0x7F};  // q = -32768, i = 32767
    std::memcpy(&s, neg, sizeof s);
    EXPECT_EQ(s.q, -32768);
    EXPECT_EQ(s.i, 32767);

    // And back: a frame of samples is the byte stream, in order.
    const std::array<IqSample, 2> frame{{{3, -4}, {256, 1}}};
    unsigned char out[8] = {};
    std::memcpy(out, frame.data(), sizeof out);
    const unsigned char expected[8] = {0x03, 0x00, 0xFC, 0xFF, 0x00, 0x01, 0x01, 0x00};
    for (std::size_t k = 0; k < 8; ++k) { EXPECT_EQ(out[k], expected[k]) << "byte " << k; }
}

TEST(IqSample, Equality) {
    EXPECT_EQ((IqSample{1, 2}), (IqSample{1, 2}));
    EXPECT_NE((IqSample{1, 2}), (IqSample{2, 1}));
}

TEST(IqSample, SquaredMagnitudeCorners) {
    static_assert(batdeck::squared_magnitude(IqSample{3, 4}) == 25U);
    EXPECT_EQ(batdeck::squared_magnitude(IqSample{0, 0}), 0U);
    EXPECT_EQ(batdeck::squared_magnitude(IqSample{-3, 4}), 25U);
    EXPECT_EQ(batdeck::squared_magnitude(IqSample{3, -4}), 25U);
    EXPECT_EQ(batdeck::squared_magnitude(IqSample{-32768, 0}), 1U << 30);
    EXPECT_EQ(batdeck::squared_magnitude(IqSample{0, -32768}), 1U << 30);
    EXPECT_EQ(batdeck::squared_magnitude(IqSample{32767, 32767}), 2U * 32767U * 32767U);
    EXPECT_EQ(batdeck::squared_magnitude(IqSample{-32768, 32767}), (1U << 30) + 32767U * 32767U);
    // The only sum that does not fit int32: 2^31.
    EXPECT_EQ(batdeck::squared_magnitude(IqSample{-32768, -32768}), 2147483648U);
    static_assert(batdeck::squared_magnitude(IqSample{-32768, -32768}) == (std::uint32_t{1} << 31));
}

TEST(IqSample, SquaredMagnitudeMatchesWideArithmetic) {
    std::mt19937 rng(1234);
    std::uniform_int_distribution<int> dist(-32768, 32767);
    for (int k = 0; k < 100000; ++k) {
        const auto q = static_cast<std::int16_t>(dist(rng));
        const auto i = static_cast<std::int16_t>(dist(rng));
        const std::int64_t wide = std::int64_t{q} * q + std::int64_t{i} * i;
        ASSERT_EQ(static_cast<std::int64_t>(batdeck::squared_magnitude(IqSample{q, i})), wide)
            << "q=" << q << " i=" << i;
    }
}

TEST(IqSample, IsClippedAtTheAdcLimits) {
    EXPECT_FALSE(batdeck::is_clipped(IqSample{0, 0}));
    EXPECT_FALSE(batdeck::is_clipped(IqSample{32766, -32766}));
    EXPECT_FALSE(batdeck::is_clipped(IqSample{-32766, 32766}));
    EXPECT_TRUE(batdeck::is_clipped(IqSample{32767, 0}));
    EXPECT_TRUE(batdeck::is_clipped(IqSample{0, 32767}));
    EXPECT_TRUE(batdeck::is_clipped(IqSample{-32767, 0}));
    EXPECT_TRUE(batdeck::is_clipped(IqSample{0, -32767}));
    EXPECT_TRUE(batdeck::is_clipped(IqSample{-32768, 0}));
    EXPECT_TRUE(batdeck::is_clipped(IqSample{0, -32768}));
    EXPECT_TRUE(batdeck::is_clipped(IqSample{-32768, -32768}));
    EXPECT_TRUE(batdeck::is_clipped(IqSample{32767, 32767}));
    // Every component value: clipped exactly at |x| >= 32767.
    for (int v = -32768; v <= 32767; ++v) {
        const auto x = static_cast<std::int16_t>(v);
        const bool limit = v <= -32767 || v >= 32767;
        ASSERT_EQ(batdeck::is_clipped(IqSample{x, 0}), limit) << v;
        ASSERT_EQ(batdeck::is_clipped(IqSample{100, x}), limit) << v;
    }
}

}  // namespace

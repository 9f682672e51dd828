// SPDX-License-Identifier: Apache-2.0
// First-peak ranging (paper: "OA Algorithm Implementation") and the ringdown mask.

#include <gtest/gtest.h>

#include <array>
#include <cstddef>
#include <span>
#include <vector>

#include "batdeck/core/fixed.hpp"
#include "batdeck/dsp/first_peak.hpp"
#include "batdeck/dsp/ringdown.hpp"

namespace {

using batdeck::FirstPeakRanger;
using batdeck::Mag16;
using batdeck::no_crossing;

TEST(FirstPeak, PaperConstants) {
    EXPECT_EQ(batdeck::paper_threshold, 6000.0F);
    EXPECT_EQ(batdeck::paper_ringdown_samples, 20U);
    EXPECT_EQ(no_crossing, static_cast<std::size_t>(-1));
}

TEST(FirstPeak, FirstStrictlyAbove) {
    const FirstPeakRanger<float> r{6000.0F};
    const std::array<float, 8> v{1700.0F, 5999.9F, 6000.0F, 6000.1F,
                                 9000.0F, 100.0F,  7000.0F, 0.0F};
    EXPECT_EQ(r(v), 3U) << "equal to the threshold is not a crossing";
    const std::array<float, 3> first{6001.0F, 0.0F, 7000.0F};
    EXPECT_EQ(r(first), 0U);
    const std::array<float, 3> last{0.0F, 0.0F, 6000.5F};
    EXPECT_EQ(r(last), 2U);
}

TEST(FirstPeak, HonoursBegin) {
    const FirstPeakRanger<float> r{6000.0F};
    const std::array<float, 6> v{30000.0F, 30000.0F, 100.0F, 7000.0F, 100.0F, 8000.0F};
    EXPECT_EQ(r(v, 0), 0U);
    EXPECT_EQ(r(v, 1), 1U);
    EXPECT_EQ(r(v, 2), 3U);
    EXPECT_EQ(r(v, 3), 3U);
    EXPECT_EQ(r(v, 4), 5U);
    EXPECT_EQ(r(v, 6), no_crossing);
    EXPECT_EQ(r(v, 1000), no_crossing) << "begin past the end";
}

TEST(FirstPeak, NoCrossing) {
    const FirstPeakRanger<float> r{6000.0F};
    const std::array<float, 4> v{6000.0F, 5999.0F, 0.0F, 1700.0F};
    EXPECT_EQ(r(v), no_crossing);
    EXPECT_EQ(r(std::span<const float>{}), no_crossing);
}

TEST(FirstPeak, Mag16Values) {
    const FirstPeakRanger<Mag16> r{12000};  // 6000 LSB in half steps
    const std::array<Mag16, 5> v{3400, 12000, 12001, 65535, 0};
    EXPECT_EQ(r(v), 2U);
    EXPECT_EQ(r(v, 3), 3U);
    const FirstPeakRanger<Mag16> top{65535};
    EXPECT_EQ(top(v), no_crossing) << "nothing exceeds the largest Mag16";
}

TEST(FirstPeak, RefineInterpolatesTheCrossing) {
    const FirstPeakRanger<float> r{6000.0F};
    // 5000 -> 8000 crosses 6000 a third of the way: 9 + 1/3
    EXPECT_FLOAT_EQ(r.refine(10, 5000.0F, 8000.0F, 6000.0F), 9.0F + 1.0F / 3.0F);
    EXPECT_FLOAT_EQ(r.refine(10, 6000.0F, 8000.0F, 6000.0F), 9.0F);  // leaves at k - 1
    EXPECT_FLOAT_EQ(r.refine(10, 0.0F, 6000.5F, 6000.0F), 9.0F + 6000.0F / 6000.5F);
    EXPECT_FLOAT_EQ(r.refine(200, 1700.0F, 6100.0F, 6000.0F), 199.0F + 4300.0F / 4400.0F);
    for (float before = 0.0F; before <= 6000.0F; before += 50.0F) {
        const float k = r.refine(50, before, 9000.0F, 6000.0F);
        EXPECT_GE(k, 49.0F);
        EXPECT_LT(k, 50.0F);
    }
}

TEST(FirstPeak, RefineDegenerateCases) {
    const FirstPeakRanger<float> r{6000.0F};
    EXPECT_EQ(r.refine(0, 1000.0F, 8000.0F, 6000.0F), 0.0F) << "no sample before index 0";
    EXPECT_EQ(r.refine(7, 8000.0F, 8000.0F, 6000.0F), 7.0F) << "no rise";
    EXPECT_EQ(r.refine(7, 9000.0F, 8000.0F, 6000.0F), 7.0F) << "falling";
    // before above the threshold (caller broke the contract): clamped to k - 1
    EXPECT_EQ(r.refine(7, 7000.0F, 8000.0F, 6000.0F), 6.0F);
    // threshold above `at`: clamped to k
    EXPECT_EQ(r.refine(7, 1000.0F, 2000.0F, 6000.0F), 7.0F);
}

TEST(FirstPeak, ConstexprUse) {
    constexpr FirstPeakRanger<int> r{5};
    constexpr std::array<int, 4> v{1, 5, 6, 7};
    static_assert(r(std::span<const int>(v)) == 2U);
    static_assert(r(std::span<const int>(v), 3) == 3U);
    EXPECT_EQ(r(std::span<const int>(v)), 2U);
}

TEST(FirstPeak, CrossesIsStrictlyAbove) {
    constexpr FirstPeakRanger<int> r{5};
    static_assert(!r.crosses(5));
    static_assert(r.crosses(6));
    EXPECT_FALSE(r.crosses(4));
}

}  // namespace

// SPDX-License-Identifier: Apache-2.0
#include "batdeck/core/angles.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace {

using batdeck::heading_difference_deg;

TEST(HeadingDifference, IsTheSmallestAngleBetweenTwoHeadings) {
    EXPECT_FLOAT_EQ(heading_difference_deg(170.0F, -170.0F), 20.0F);
    EXPECT_FLOAT_EQ(heading_difference_deg(-170.0F, 170.0F), 20.0F);
    EXPECT_FLOAT_EQ(heading_difference_deg(0.0F, 180.0F), 180.0F);
    EXPECT_FLOAT_EQ(heading_difference_deg(90.0F, 90.0F), 0.0F);
    EXPECT_FLOAT_EQ(heading_difference_deg(10.0F, 350.0F), 20.0F);
    EXPECT_FLOAT_EQ(heading_difference_deg(720.0F + 45.0F, 0.0F), 45.0F);
    EXPECT_FLOAT_EQ(heading_difference_deg(-720.0F + 30.0F, 700.0F), 50.0F);
    static_assert(heading_difference_deg(350.0F, 10.0F) == 20.0F);
}

TEST(HeadingDifference, ReturnsAtOnceForValuesThatAreNoHeading) {
    const float inf = std::numeric_limits<float>::infinity();
    const float nan = std::numeric_limits<float>::quiet_NaN();
    // The schedule's former copy looped for ever on these (inf - 360 == inf, 1e30 - 360 == 1e30).
    EXPECT_GT(heading_difference_deg(inf, 0.0F), 180.0F);
    EXPECT_GT(heading_difference_deg(0.0F, 1.0e30F), 180.0F);
    EXPECT_TRUE(std::isnan(heading_difference_deg(nan, 0.0F)));
    EXPECT_FALSE(heading_difference_deg(nan, 0.0F) <= 180.0F);
}

}  // namespace

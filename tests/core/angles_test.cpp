// SPDX-License-Identifier: Apache-2.0
#include "batdeck/core/angles.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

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

// The wrap into [-180, 180] followed by |d|, as the schedule and the picture first computed it:
// the one-loop form must give the same values (the spatial golden rows depend on them).
float wrapped_then_abs(float a, float b) {
    float d = a - b;
    for (int k = 0; k < 4 && d > 180.0F; ++k) { d -= 360.0F; }
    for (int k = 0; k < 4 && d < -180.0F; ++k) { d += 360.0F; }
    return d < 0.0F ? -d : d;
}

TEST(HeadingDifference, GivesTheBitsOfTheWrapThenAbsoluteValue) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> near(-720.0F, 720.0F);
    std::uniform_real_distribution<float> far(-3000.0F, 3000.0F);
    for (int n = 0; n < 200000; ++n) {
        const float a = n % 4 == 3 ? far(rng) : near(rng);
        const float b = n % 2 == 0 ? near(rng) : static_cast<float>(n % 9) * 45.0F - 180.0F;
        // the same value (bits too, but for the sign of a zero: VABS gives +0 where the
        // wrap kept -0 - 0; the two compare equal)
        ASSERT_EQ(heading_difference_deg(a, b), wrapped_then_abs(a, b)) << a << " " << b;
        ASSERT_FALSE(std::signbit(heading_difference_deg(a, b))) << a << " " << b;
    }
    for (float a = -720.0F; a <= 720.0F; a += 0.5F) {  // every half degree against the axes
        for (const float b : {0.0F, 90.0F, -90.0F, 180.0F, -180.0F, 35.0F}) {
            ASSERT_EQ(heading_difference_deg(a, b), wrapped_then_abs(a, b)) << a << " " << b;
        }
    }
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

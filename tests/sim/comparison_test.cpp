// SPDX-License-Identifier: Apache-2.0
// The paper's comparison flight (Fig. "comp"): sideways at 0.1 m/s along a row of objects.
// Pins down the soft chair's calibration (sim/scene.hpp, "dark fabric"): the ICU-30201
// "successfully detects the soft chair" with "a much weaker reflection than from solid
// obstacles", the VL53L1 "fails to see the glass door and the first part of the chair".

#include <batdeck/sim/experiments.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <vector>

namespace {

using batdeck::sim::SweepFrame;

struct Window {
    int frames = 0;
    int us = 0;   // ultrasound first peak within the object's range window
    int tof = 0;  // ToF distance within it
    float peak = 0.0F;
};

// Frames with the drone between x0 and x1; detections between r0 and r1 metres.
Window count(const std::vector<SweepFrame>& frames, double x0, double x1, double r0, double r1) {
    Window w;
    const auto in = [&](double d) { return d >= r0 && d <= r1; };
    const double per_sample_m = 343.0 / 12500.0 / 2.0;
    for (const SweepFrame& f : frames) {
        if (f.x < x0 || f.x > x1) { continue; }
        ++w.frames;
        w.us += in(f.us_m) ? 1 : 0;
        w.tof += in(f.tof_m) ? 1 : 0;
        const auto k0 = static_cast<std::size_t>(r0 / per_sample_m);
        const auto k1 = std::min(f.filtered.size(), static_cast<std::size_t>(r1 / per_sample_m));
        for (std::size_t k = k0; k < k1; ++k) { w.peak = std::max(w.peak, f.filtered[k]); }
    }
    return w;
}

class ComparisonFlight : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        frames_ = new std::vector<SweepFrame>(batdeck::sim::sweep(
            batdeck::sim::comparison_row_scene(), batdeck::sim::SweepOptions{}));
    }
    static void TearDownTestSuite() {
        delete frames_;
        frames_ = nullptr;
    }
    static std::vector<SweepFrame>* frames_;
};

std::vector<SweepFrame>* ComparisonFlight::frames_ = nullptr;

// The chair's back (0.46 m wide, centred at x = 4.0) has its front 1.26 m ahead.
TEST_F(ComparisonFlight, UltrasoundDetectsTheSoftChairWeakerThanSolidObstacles) {
    const Window chair = count(*frames_, 3.85, 4.15, 1.10, 1.50);
    ASSERT_GT(chair.frames, 50);
    EXPECT_GE(chair.us, chair.frames * 6 / 10)
        << "detected in " << chair.us << " of " << chair.frames;
    // the cupboard (white laminate, 1 m ahead) saturates the receive chain; the chair does not
    const Window cupboard = count(*frames_, 5.3, 5.7, 0.85, 1.20);
    EXPECT_GE(cupboard.us, cupboard.frames * 9 / 10);
    EXPECT_LT(chair.peak, 0.5F * cupboard.peak);
}

TEST_F(ComparisonFlight, TofMissesTheGlassDoorAndSeesLessOfTheChair) {
    const Window chair = count(*frames_, 3.85, 4.15, 1.10, 1.50);
    EXPECT_LT(chair.tof, chair.us);
    // the glass door (x 1.9 .. 2.9, 1 m ahead): the ultrasound sees it, the ToF ranges through
    const Window glass = count(*frames_, 2.1, 2.7, 0.85, 1.20);
    ASSERT_GT(glass.frames, 100);
    EXPECT_GE(glass.us, glass.frames * 9 / 10);
    EXPECT_EQ(glass.tof, 0);
}

}  // namespace

// SPDX-License-Identifier: Apache-2.0
// The VL53L1 model: range, dark surfaces, and glass.

#include <batdeck/sim/experiments.hpp>
#include <batdeck/sim/tof_model.hpp>
#include <gtest/gtest.h>

#include <string>

namespace {

using batdeck::sim::Rng;
using batdeck::sim::Scene;
using batdeck::sim::SensorPose;
using batdeck::sim::TofModel;

// Fraction of `n` measurements with a target, and the mean distance of those.
std::pair<double, double> tof(const Scene& scene, int n = 40, double ambient_range_m = 0.0) {
    batdeck::sim::TofSettings settings;
    settings.ambient_range_m = ambient_range_m;  // 0: dark, the datasheet's figures
    TofModel model(settings);
    Rng rng(4);
    SensorPose pose;
    pose.position = {0.0, 0.0, 0.7};
    int hits = 0;
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
        const auto r = model.measure(scene, pose, rng);
        if (r.target) {
            ++hits;
            sum += r.distance_m;
        }
    }
    return {static_cast<double>(hits) / n, hits > 0 ? sum / hits : 0.0};
}

Scene with_material(double d, const std::string& name, double reflectance) {
    Scene s = batdeck::sim::wall_scene(d, 90.0, "concrete");
    s.materials[s.obstacles[0].material].optical_reflectance = reflectance;
    (void)name;
    return s;
}

TEST(TofModel, SeesAWhiteWallToAboutFourMetres) {
    auto [near_rate, near_d] = tof(with_material(3.5, "white", 0.88));
    EXPECT_GT(near_rate, 0.9);
    EXPECT_NEAR(near_d, 3.5, 0.1);
    auto [far_rate, far_d] = tof(with_material(4.5, "white", 0.88));
    EXPECT_EQ(far_rate, 0.0);
    (void)far_d;
}

TEST(TofModel, OfficeLightHalvesTheRange) {
    EXPECT_DOUBLE_EQ(batdeck::sim::TofSettings{}.ambient_range_m, 2.0);  // what flights use
    auto [near_rate, near_d] = tof(with_material(1.8, "white", 0.88), 40, 2.0);
    EXPECT_GT(near_rate, 0.9);
    EXPECT_NEAR(near_d, 1.8, 0.1);
    EXPECT_EQ(tof(with_material(2.4, "white", 0.88), 40, 2.0).first, 0.0);
    EXPECT_GT(tof(with_material(2.4, "white", 0.88)).first, 0.9);           // in the dark: seen
    EXPECT_EQ(tof(with_material(0.8, "black", 0.05), 40, 2.0).first, 0.0);  // 5 %: < 0.5 m
    EXPECT_GT(tof(with_material(0.35, "black", 0.05), 40, 2.0).first, 0.9);
}

TEST(TofModel, DarkSurfacesAreWeak) {
    EXPECT_GT(tof(with_material(0.8, "black", 0.05)).first, 0.9);  // close: seen
    EXPECT_EQ(tof(with_material(2.0, "black", 0.05)).first, 0.0);  // 2 m: lost
    EXPECT_GT(tof(with_material(2.0, "white", 0.88)).first, 0.9);
}

TEST(TofModel, GlassIsInvisibleToTheToFAndVisibleToTheUltrasound) {
    // a glass wall 1.5 m ahead, nothing behind: no target at all
    const Scene glass = batdeck::sim::wall_scene(1.5, 90.0, "glass");
    EXPECT_EQ(tof(glass).first, 0.0);
    // with a wall 2 m behind the glass: the ToF ranges through it
    Scene behind = glass;
    behind.add_box("back wall", "concrete", {2.6, 0.0}, {0.2, 10.0}, 0.0, 2.8);
    behind.finalize();
    const auto [rate, d] = tof(behind);
    EXPECT_GT(rate, 0.9);
    EXPECT_NEAR(d, 2.5, 0.1);
    // (the ultrasound side of this statement: echo_model_test GlassIsVisibleToTheUltrasound)
}

}  // namespace

// SPDX-License-Identifier: Apache-2.0
// The adaptive detector on the simulator's real-sensor profile (issue 11): on-sensor amplitudes
// with the sensor's blanking and ringdown tail, a correlated noise floor of 4.5-5.7k, a wall in
// view from frame 0, at 4.8 Hz and at 33 Hz, 20 seeds per condition; every bound applies to the
// worst seed, and each condition checks that the fixed chain fails there.

#include <gtest/gtest.h>

#include "pipeline/adaptive_real_stream.hpp"

namespace {

using batdeck::sim::RealSensorProfile;
using batdeck::sim::StandScene;
using batdeck_test::Condition;
using batdeck_test::measure_seeds;
using batdeck_test::print_rates;
using batdeck_test::SeedRates;

constexpr int seeds = 20;
constexpr int frames = 110;  // 100 measured frames from frame 10 on

// The bounds, on the worst seed, per detector: adaptive_pipeline (K_s = 3, for flight) and
// adaptive_static_pipeline (K_s = 8, a sensor on a stand or a hovering drone). Issue 11's targets
// are >= 98 % on the wall at echo/floor >= 2.5, >= 85 % at 1.9-2.0 and <= 1 % false alarms.
// K_s = 8 meets them at 3.3 and 2.5, K_s = 3 at 3.3. The rows that miss a target are pinned at
// this revision's measured figures (docs/detectors.md, with the bound that no detector of these
// frames beats: the worst seeds of the horizontal horn show no echo above the noise even
// averaged over all 110 frames), so that a regression fails.
struct Bounds {
    double min_detection;  // worst seed
    double min_mean_detection;
    double max_false_alarm;  // worst seed
};

struct Case {
    const char* name;
    RealSensorProfile (*profile)();
    float wall_m;
    Bounds flight;  // adaptive_pipeline
    Bounds stand;   // adaptive_static_pipeline
};

RealSensorProfile at_rate(RealSensorProfile p, float hz) {
    p.frame_rate_hz = hz;
    return p;
}

void expect_within(const SeedRates& r, const Bounds& b, const char* what) {
    EXPECT_GE(r.detection.worst, b.min_detection) << what;
    EXPECT_GE(r.detection.mean, b.min_mean_detection) << what;
    EXPECT_LE(r.false_alarm.worst, b.max_false_alarm) << what;
}

class AdaptiveRealProfile : public ::testing::TestWithParam<std::tuple<Case, float>> {};

TEST_P(AdaptiveRealProfile, DetectsTheWallFromFrameTenWithFewFalseAlarms) {
    const auto [cs, hz] = GetParam();
    const Condition c{at_rate(cs.profile(), hz), StandScene{cs.wall_m}};
    const SeedRates a = measure_seeds<batdeck::adaptive_pipeline>(c, seeds, frames);
    const SeedRates s = measure_seeds<batdeck::adaptive_static_pipeline>(c, seeds, frames);
    const SeedRates f = measure_seeds<batdeck::reference_pipeline>(c, seeds, frames);
    char what[96];
    std::snprintf(what, sizeof what, "%s %.1f Hz adaptive K_s=3", cs.name, static_cast<double>(hz));
    print_rates(what, a);
    expect_within(a, cs.flight, what);
    std::snprintf(what, sizeof what, "%s %.1f Hz adaptive K_s=8", cs.name, static_cast<double>(hz));
    print_rates(what, s);
    expect_within(s, cs.stand, what);
    std::snprintf(what, sizeof what, "%s %.1f Hz fixed", cs.name, static_cast<double>(hz));
    print_rates(what, f);
    // The fixed chain fails here: its first detection is a noise peak ahead of the wall.
    EXPECT_LT(f.detection.mean, 0.5) << cs.name;
    EXPECT_GT(f.false_alarm.mean, 0.5) << cs.name;
}

// clang-format off
INSTANTIATE_TEST_SUITE_P(
    Table, AdaptiveRealProfile,
    ::testing::Combine(
        ::testing::Values(
            //   row                      profile                                  wall   K_s = 3 {worst, mean, ahead}  K_s = 8
            Case{"circular 2.0 m (3.3)",   &RealSensorProfile::circular_horn_2m,     2.0F, {0.98, 0.99, 0.01}, {0.98, 0.99, 0.01}},
            Case{"circular 2.5 m (2.5)",   &RealSensorProfile::circular_horn_2_5m,   2.5F, {0.80, 0.90, 0.05}, {0.98, 0.99, 0.01}},
            Case{"horizontal 2.0 m (2.0)", &RealSensorProfile::horizontal_horn_2m,   2.0F, {0.04, 0.38, 0.06}, {0.0, 0.40, 0.01}},
            Case{"horizontal 2.5 m (1.9)", &RealSensorProfile::horizontal_horn_2_5m, 2.5F, {0.06, 0.17, 0.09}, {0.0, 0.24, 0.10}}),
        ::testing::Values(4.8F, 33.0F)));
// clang-format on

}  // namespace

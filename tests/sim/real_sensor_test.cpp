// SPDX-License-Identifier: Apache-2.0
// The real-sensor profile (sim/real_sensor.hpp) against SPEC.md "Real sensors" (issue 11):
// each preset's statistics, measured as /work/shared/tools/recording_stats.py measures them,
// over several seeds, and the paper's fixed chain failing on these streams as on real sensors.
#include <batdeck/batdeck.hpp>
#include <batdeck/sim/office.hpp>
#include <batdeck/sim/real_sensor.hpp>
#include <batdeck/sim/real_sensor_flight.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numeric>
#include <span>
#include <string>
#include <vector>

namespace {

using batdeck::sim::RealFrameTruth;
using batdeck::sim::RealSensorProfile;
using batdeck::sim::RealSensorStream;
using batdeck::sim::StandScene;
using Frames = std::vector<std::vector<std::uint16_t>>;

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}
double pct(const std::vector<double>& sorted, double p) {
    return sorted[std::min(sorted.size() - 1,
                           static_cast<std::size_t>(p * static_cast<double>(sorted.size())))];
}
double mean(const std::vector<double>& v) {
    return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}
double lag_corr(const std::vector<double>& x, std::size_t lag) {
    const double m = mean(x);
    double var = 0.0;
    for (const double v : x) { var += (v - m) * (v - m); }
    var /= static_cast<double>(x.size());
    if (var == 0.0 || x.size() <= lag) { return 0.0; }
    double s = 0.0;
    for (std::size_t i = 0; i + lag < x.size(); ++i) { s += (x[i] - m) * (x[i + lag] - m); }
    return s / (static_cast<double>(x.size() - lag) * var);
}

// The statistics of recording_stats.py (same definitions, same windows).
struct Stats {
    double blank_max = 0;  // median over frames of the max of samples 0-13
    double tail_peak = 0;  // median of the max of samples 16-29
    double tail_index = 0;
    double floor = 0;
    double p10 = 0, p90 = 0, p99 = 0, spread = 0;
    double fast1 = 0, fast2 = 0, slow1 = 0, means_sd = 0;
    double echo_p10 = 0, echo_p50 = 0, echo_p90 = 0, echo_to_floor = 0, width = 0;
    double ahead_peak = 0;  // median of the max ahead of the echo (30 .. lo - 8) after K_s = 3
};

Stats stats(const Frames& frames, std::size_t lo, std::size_t hi) {
    Stats s;
    const std::size_t width = frames[0].size();
    std::vector<std::size_t> noise_idx;
    for (std::size_t k = 30; k < width; ++k) {
        if (k + 8 < lo || k > hi + 8) { noise_idx.push_back(k); }
    }
    std::vector<double> noise;
    for (const auto& r : frames) {
        for (const std::size_t k : noise_idx) { noise.push_back(r[k]); }
    }
    std::sort(noise.begin(), noise.end());
    s.floor = noise[noise.size() / 2];
    s.p10 = pct(noise, 0.1) / s.floor;
    s.p90 = pct(noise, 0.9) / s.floor;
    s.p99 = pct(noise, 0.99) / s.floor;
    {
        const double m = mean(noise);
        double v = 0.0;
        for (const double x : noise) { v += (x - m) * (x - m); }
        s.spread = std::sqrt(v / static_cast<double>(noise.size())) / s.floor;
    }
    std::vector<double> blank, tail, tail_at, peaks, widths, f1, f2;
    for (const auto& r : frames) {
        blank.push_back(*std::max_element(r.begin(), r.begin() + 14));
        const auto t = std::max_element(r.begin() + 16, r.begin() + 30);
        tail.push_back(*t);
        tail_at.push_back(static_cast<double>(t - r.begin()));
        const auto pk = std::max_element(r.begin() + static_cast<long>(lo),
                                         r.begin() + static_cast<long>(hi) + 1);
        peaks.push_back(*pk);
        const auto k = static_cast<std::size_t>(pk - r.begin());
        const double half = *pk / 2.0;
        std::size_t b = k;
        std::size_t e = k;
        while (b > 0 && r[b - 1] > half) { --b; }
        while (e + 1 < width && r[e + 1] > half) { ++e; }
        widths.push_back(static_cast<double>(e - b + 1));
        std::vector<double> run;
        if (lo > 53) {
            for (std::size_t j = 35; j < lo - 8; ++j) { run.push_back(r[j]); }
        } else {
            for (std::size_t j = hi + 8; j < width; ++j) { run.push_back(r[j]); }
        }
        f1.push_back(lag_corr(run, 1));
        f2.push_back(lag_corr(run, 2));
    }
    s.blank_max = median(blank);
    s.tail_peak = median(tail);
    s.tail_index = median(tail_at);
    s.fast1 = mean(f1);
    s.fast2 = mean(f2);
    std::vector<double> slow, means;
    for (std::size_t j = 0; j < noise_idx.size(); ++j) {
        std::vector<double> col;
        for (const auto& r : frames) { col.push_back(r[noise_idx[j]]); }
        means.push_back(mean(col));
        if (j % 3 == 0) { slow.push_back(lag_corr(col, 1)); }
    }
    s.slow1 = mean(slow);
    {
        const double m = mean(means);
        double v = 0.0;
        for (const double x : means) { v += (x - m) * (x - m); }
        s.means_sd = std::sqrt(v / static_cast<double>(means.size()));
    }
    std::sort(peaks.begin(), peaks.end());
    s.echo_p10 = pct(peaks, 0.1);
    s.echo_p50 = pct(peaks, 0.5);
    s.echo_p90 = pct(peaks, 0.9);
    s.echo_to_floor = s.echo_p50 / s.floor;
    s.width = median(widths);
    // SPEC's "noise peak ahead of the echo after K_s = 3": the slow-time EMA y += (x - y) / 3
    std::vector<double> ema(width, 0.0);
    std::vector<double> ahead;
    for (std::size_t n = 0; n < frames.size(); ++n) {
        double m = 0.0;
        for (std::size_t k = 0; k < width; ++k) {
            ema[k] = n == 0 ? frames[n][k] : ema[k] + (frames[n][k] - ema[k]) / 3.0;
            if (k >= 30 && k + 8 < lo) { m = std::max(m, ema[k]); }
        }
        if (n >= 3) { ahead.push_back(m); }  // the EMA settles
    }
    s.ahead_peak = median(ahead);
    return s;
}

Frames generate(const RealSensorProfile& p, const StandScene& scene, std::uint64_t seed,
                std::size_t n, std::vector<RealFrameTruth>* truths = nullptr) {
    RealSensorStream stream(p, scene, seed);
    Frames frames(n, std::vector<std::uint16_t>(p.samples));
    for (auto& f : frames) {
        const RealFrameTruth t = stream.next(f);
        if (truths != nullptr) { truths->push_back(t); }
    }
    return frames;
}

// One row of the table (SPEC.md "Real sensors"): floor, raw peak p10/p50/p90, echo/floor.
struct Row {
    const char* name;
    RealSensorProfile (*make)();
    double floor, p10, p50, p90, echo_to_floor;
    bool fades;
};

const Row rows[] = {
    {"circular 2.0 m", &RealSensorProfile::circular_horn_2m, 4456, 12100, 14800, 17000, 3.3, false},
    {"circular 2.5 m", &RealSensorProfile::circular_horn_2_5m, 4508, 8800, 11300, 13900, 2.5,
     false},
    {"horizontal 2.0 m", &RealSensorProfile::horizontal_horn_2m, 5670, 8200, 11600, 13900, 2.0,
     false},
    {"horizontal 2.5 m", &RealSensorProfile::horizontal_horn_2_5m, 5081, 2600, 9700, 11500, 1.9,
     true},
};

constexpr std::uint64_t seeds[] = {1, 2, 3, 4, 5, 6};

TEST(RealSensor, EveryPresetMatchesTheTableOverSeeds) {
    for (const Row& row : rows) {
        const RealSensorProfile p = row.make();
        const StandScene wall{static_cast<float>(p.reference_distance_m)};
        for (const std::uint64_t seed : seeds) {
            std::vector<RealFrameTruth> truth;
            const Frames frames = generate(p, wall, seed, 100, &truth);
            const std::size_t lo = truth[0].peak_index - 8;
            const std::size_t hi = truth[0].peak_index + 8;
            const Stats s = stats(frames, lo, hi);
            SCOPED_TRACE(std::string(row.name) + ", seed " + std::to_string(seed));
            if (seed == 1) {  // scripts/results_tests.py reads these into docs/results.md
                std::printf("profile %s: floor %.0f echo_p10 %.0f echo_p50 %.0f echo_p90 %.0f "
                            "echo_to_floor %.2f width %.0f p10 %.2f p90 %.2f p99 %.2f spread %.2f "
                            "fast1 %.2f fast2 %.2f slow1 %.2f means_sd %.0f blank_max %.0f "
                            "tail_peak %.0f tail_index %.0f ahead_peak %.0f\n",
                            row.name, s.floor, s.echo_p10, s.echo_p50, s.echo_p90, s.echo_to_floor,
                            s.width, s.p10, s.p90, s.p99, s.spread, s.fast1, s.fast2, s.slow1,
                            s.means_sd, s.blank_max, s.tail_peak, s.tail_index, s.ahead_peak);
            }
            // table: blanking at most 800-950 LSB; ringdown tail 6.4-7.9k at sample 20-29
            EXPECT_GE(s.blank_max, 750.0);
            EXPECT_LE(s.blank_max, 950.0);
            EXPECT_GE(s.tail_peak, 6400.0);
            EXPECT_LE(s.tail_peak, 7900.0);
            EXPECT_GE(s.tail_index, 20.0);
            EXPECT_LE(s.tail_index, 29.0);
            // floor median within 5 % of the row
            EXPECT_NEAR(s.floor, row.floor, 0.05 * row.floor);
            // distribution relative to the median: p10 0.65 (0.13 for the fading row), p90 1.5,
            // p99 2.0, spread ~0.35 (wider with fades)
            if (row.fades) {
                EXPECT_LE(s.p10, 0.25);
            } else {
                EXPECT_NEAR(s.p10, 0.65, 0.05);
                EXPECT_NEAR(s.spread, 0.35, 0.05);
            }
            EXPECT_NEAR(s.p90, 1.5, 0.1);
            EXPECT_NEAR(s.p99, 2.0, 0.2);
            // correlations: fast time 0.8 / 0.5, slow time 0.01-0.09 (tolerance: 100 frames)
            EXPECT_NEAR(s.fast1, 0.8, 0.06);
            EXPECT_NEAR(s.fast2, 0.5, 0.08);
            EXPECT_GE(s.slow1, -0.04);
            EXPECT_LE(s.slow1, 0.12);
            EXPECT_GE(s.means_sd, 150.0);
            EXPECT_LE(s.means_sd, 550.0);
            // the echo: median peak within 12 %, echo/floor within 15 %, width 9-13 (+-1)
            EXPECT_NEAR(s.echo_p50, row.p50, 0.12 * row.p50);
            EXPECT_NEAR(s.echo_to_floor, row.echo_to_floor, 0.15 * row.echo_to_floor);
            // the fading row's p90 reads 10-20 % high (see docs/real-sensor-profile.md)
            EXPECT_NEAR(s.echo_p90, row.p90, (row.fades ? 0.22 : 0.15) * row.p90);
            if (row.fades) {
                EXPECT_LT(s.echo_p10, 0.45 * s.echo_p50);  // the echo sometimes fades out
            } else {
                EXPECT_NEAR(s.echo_p10, row.p10, 0.18 * row.p10);
            }
            EXPECT_GE(s.width, 8.0);
            EXPECT_LE(s.width, 14.0);
        }
    }
}

TEST(RealSensor, SlowCorrelationOption) {
    RealSensorProfile p = RealSensorProfile::circular_horn_2m();
    p.slow_correlation = 0.45;  // table: 0.3-0.5 in two recordings
    const Frames frames = generate(p, StandScene{2.0F}, 7, 100);
    const Stats s = stats(frames, 141, 157);
    EXPECT_GE(s.slow1, 0.3);
    EXPECT_LE(s.slow1, 0.5);
}

TEST(RealSensor, GenericProfileHitsItsFloorAndEchoToFloor) {
    for (const auto& [floor, e2f] :
         {std::pair{2000.0, 2.5}, std::pair{6000.0, 1.9}, std::pair{3000.0, 3.3}}) {
        const RealSensorProfile p =
            RealSensorProfile::generic(static_cast<float>(floor), static_cast<float>(e2f));
        std::vector<RealFrameTruth> truth;
        const Frames frames = generate(p, StandScene{2.0F}, 11, 100, &truth);
        const Stats s = stats(frames, truth[0].peak_index - 8, truth[0].peak_index + 8);
        EXPECT_NEAR(s.floor, floor, 0.05 * floor);
        EXPECT_NEAR(s.echo_to_floor, e2f, 0.15 * e2f) << floor;
    }
}

TEST(RealSensor, TruthGeometryAndTimestamps) {
    RealSensorProfile p = RealSensorProfile::circular_horn_2m();
    p.frame_rate_hz = 33.0F;
    RealSensorStream s(p, StandScene{2.0F}, 3);
    std::vector<std::uint16_t> f(p.samples);
    const RealFrameTruth t0 = s.next(f);
    const RealFrameTruth t1 = s.next(f);
    EXPECT_EQ(t0.timestamp_us, 0U);
    EXPECT_EQ(t1.timestamp_us, 30303U);
    // a wall at 2.00 m peaks near sample 150 (CIC delay of 4 at N = 4)
    EXPECT_GE(t0.peak_index, 148U);
    EXPECT_LE(t0.peak_index, 151U);
    EXPECT_NEAR(t0.distance_m, 2.0F, 1e-3F);
    EXPECT_LT(t0.first_index, t0.peak_index);
    EXPECT_GT(t0.last_index, t0.peak_index);
    EXPECT_TRUE(t0.echo_present);
    EXPECT_EQ(t0.material, "concrete");
    EXPECT_EQ(t0.obstacle, "concrete wall");
}

TEST(RealSensor, EchoPresentUnlessItFades) {
    for (const Row& row : rows) {
        const RealSensorProfile p = row.make();
        std::vector<RealFrameTruth> truth;
        (void)generate(p, StandScene{static_cast<float>(p.reference_distance_m)}, 2, 200, &truth);
        const auto present = static_cast<std::size_t>(std::count_if(
            truth.begin(), truth.end(), [](const RealFrameTruth& t) { return t.echo_present; }));
        SCOPED_TRACE(row.name);
        if (row.fades) {  // one fade in every 8 frames
            EXPECT_EQ(present, 200U - 25U);
        } else {  // a few frames of the widest-varying echo (horizontal 2 m) drop below
            EXPECT_GE(present, 194U);
        }
    }
}

TEST(RealSensor, FlightFramesFollowTheScene) {
    const batdeck::sim::Scene office = batdeck::sim::office_scene();
    batdeck::sim::FlightOptions o;
    o.seed = 5;
    const auto poses = batdeck::sim::flight_poses(office, o, 10.0, 60);
    ASSERT_GE(poses.size(), 30U);
    RealSensorProfile p = RealSensorProfile::circular_horn_2m();
    p.frame_rate_hz = 10.0F;
    batdeck::sim::RealFlightRecorder rec(p, office, 5);
    std::vector<std::uint16_t> f(p.samples);
    std::vector<float> distances;
    for (const auto& pose : poses) {
        const RealFrameTruth t = rec.next(f, pose);
        EXPECT_EQ(t.timestamp_us, static_cast<std::uint64_t>(t.frame) * 100000U);
        if (std::isfinite(t.distance_m)) {
            distances.push_back(t.distance_m);
            EXPECT_FALSE(t.obstacle.empty());
            // the truth's peak is where the geometry puts it
            EXPECT_NEAR(static_cast<double>(t.peak_index),
                        static_cast<double>(p.geometry().index_at(t.distance_m)), 0.51);
        }
    }
    ASSERT_GE(distances.size(), 10U);
    // the drone moves: the first echo's distance changes during the flight
    const auto [lo, hi] = std::minmax_element(distances.begin(), distances.end());
    EXPECT_GT(*hi - *lo, 0.2F);
}

// Issue 14: the I/Q flight's records carry the truth that `batdeck-sim record` logs.
TEST(RealSensor, SimulatedFlightRecordsCarryTheTruth) {
    const batdeck::sim::Scene wall = batdeck::sim::wall_scene(2.0, 90.0, "concrete");
    batdeck::sim::FlightOptions o;
    o.start = Eigen::Vector3d(0.0, 0.0, 0.0);
    o.max_time_s = 2.5;  // after the start-up hover
    o.seed = 3;
    std::size_t seen = 0;
    const auto r = batdeck::sim::fly(wall, o, [&](const batdeck::sim::MeasurementRecord& m) {
        if (m.hover) { return; }
        ++seen;
        // the wall, 2 m ahead at the start; the drone flies towards it
        EXPECT_LE(m.truth_distance_m, 2.05);
        EXPECT_GT(m.truth_distance_m, 1.0);
        EXPECT_EQ(m.truth_obstacle, 0U);
    });
    EXPECT_GT(seen, 5U);
    EXPECT_GT(r.measurements, 5U);
}

TEST(RealSensor, DeterministicForASeed) {
    const RealSensorProfile p = RealSensorProfile::horizontal_horn_2_5m();
    EXPECT_EQ(generate(p, StandScene{2.5F}, 9, 20), generate(p, StandScene{2.5F}, 9, 20));
    EXPECT_NE(generate(p, StandScene{2.5F}, 9, 20), generate(p, StandScene{2.5F}, 10, 20));
}

TEST(RealSensor, ObliqueWallIsCloserWeakerAndWider) {
    const RealSensorProfile p = RealSensorProfile::circular_horn_2m();
    const auto facing = batdeck::sim::stand_echoes(p, StandScene{1.0F, 0.0F});
    const auto turned = batdeck::sim::stand_echoes(p, StandScene{1.0F, 45.0F});
    ASSERT_FALSE(facing.empty());
    ASSERT_FALSE(turned.empty());
    const auto wall = [](const std::vector<batdeck::sim::RealEcho>& v) {
        return *std::max_element(v.begin(), v.end(), [](const auto& a, const auto& b) {
            return a.peak_lsb < b.peak_lsb;
        });
    };
    EXPECT_NEAR(wall(turned).distance_m, std::cos(std::numbers::pi / 4.0), 0.01);
    EXPECT_LT(wall(turned).peak_lsb, wall(facing).peak_lsb);
    EXPECT_GT(wall(turned).width_samples, wall(facing).width_samples);
}

TEST(RealSensor, CloseWallSaturatesAndGlassIsHard) {
    const RealSensorProfile p = RealSensorProfile::circular_horn_2m();
    std::vector<RealFrameTruth> truth;
    const Frames frames = generate(p, StandScene{0.4F}, 5, 10, &truth);
    EXPECT_TRUE(truth[0].saturated);
    EXPECT_EQ(*std::max_element(frames[0].begin(), frames[0].end()), 65535);
    const auto glass =
        batdeck::sim::stand_echoes(p, StandScene{2.0F, 0.0F, batdeck::sim::WallMaterial::glass});
    const auto concrete = batdeck::sim::stand_echoes(p, StandScene{2.0F});
    EXPECT_NEAR(glass[0].peak_lsb / concrete[0].peak_lsb, 0.99 / 0.98, 0.01);
}

TEST(RealSensor, BadSettingsAreRefused) {
    RealSensorProfile p = RealSensorProfile::circular_horn_2m();
    p.frame_rate_hz = 0.0F;
    EXPECT_THROW(RealSensorStream(p, StandScene{}, 1), std::invalid_argument);
    EXPECT_THROW(RealSensorStream(RealSensorProfile::circular_horn_2m(), StandScene{-1.0F}, 1),
                 std::invalid_argument);
    RealSensorStream s(RealSensorProfile::circular_horn_2m(), StandScene{}, 1);
    std::vector<std::uint16_t> wrong(100);
    EXPECT_THROW((void)s.next(wrong), std::invalid_argument);
}

// Issue 11: the paper's fixed chain (threshold 6000, K_s = 3) puts its first detection on the
// wall in only a few % of the frames of real recordings (5 of 94 strong-echo frames, 0 of 124
// weak-echo ones). On the generated streams it fails the same way: the contrast that the
// adaptive detector's tests need.
TEST(RealSensor, FixedChainFailsAsOnRealSensors) {
    for (const Row& row : rows) {
        const RealSensorProfile p = row.make();
        std::size_t frames = 0;
        std::size_t on_wall = 0;
        for (std::uint64_t seed = 1; seed <= 20; ++seed) {
            batdeck::reference_pipeline fixed;
            std::vector<RealFrameTruth> truth;
            const Frames f = generate(p, StandScene{static_cast<float>(p.reference_distance_m)},
                                      seed, 40, &truth);
            for (std::size_t n = 0; n < f.size(); ++n) {
                const batdeck::Detection d = fixed.process(std::span<const std::uint16_t>(f[n]));
                if (n < 3) { continue; }  // the EMA settles
                ++frames;
                const std::size_t at = d.index;
                if (d.has_target() && at + 3 >= truth[n].first_index &&
                    at <= truth[n].last_index + 3) {
                    ++on_wall;
                }
            }
        }
        const double rate = static_cast<double>(on_wall) / static_cast<double>(frames);
        SCOPED_TRACE(row.name);
        EXPECT_LE(rate, 0.10) << on_wall << " of " << frames;
    }
}

}  // namespace

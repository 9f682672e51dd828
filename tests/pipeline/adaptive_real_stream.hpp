// SPDX-License-Identifier: Apache-2.0
// Test helper: rates of a detector on the simulator's real-sensor profile
// (sim/real_sensor.hpp: on-sensor amplitudes, a wall in view from frame 0), measured per seed
// and summarised over seeds as the mean, the worst seed and a 95 % interval of the mean.
#pragma once

#include <batdeck/batdeck.hpp>
#include <batdeck/dsp/adaptive_pipeline.hpp>
#include <batdeck/sim/real_sensor.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace batdeck_test {

/// A first detection counts as "on the wall" within this many samples of the echo's half-height
/// span (11 cm: its foot, below half height, lifts the noise it adds to, and the rising edge
/// crosses a threshold below half height several samples early).
inline constexpr int wall_tolerance = 8;

/// What one recording gives, from frame `from` on.
struct StreamCounts {
    int frames = 0;          ///< frames measured
    int with_echo = 0;       ///< of them, with the wall's echo in range and not faded
    int on_wall = 0;         ///< first detection on the wall, of with_echo
    int ahead = 0;           ///< first detection ahead of the wall's echo (false alarm), of frames
    int beyond = 0;          ///< first detection behind the wall's echo, of frames
    int none = 0;            ///< nothing detected although the echo was present
    int no_echo_detect = 0;  ///< a detection in a frame whose echo faded or lies out of range
    int no_echo = 0;         ///< frames without an echo present

    [[nodiscard]] double detection() const {
        return with_echo > 0 ? static_cast<double>(on_wall) / with_echo : 0.0;
    }
    [[nodiscard]] double false_alarm() const {
        return frames > 0 ? static_cast<double>(ahead) / frames : 0.0;
    }
};

struct Condition {
    batdeck::sim::RealSensorProfile profile;
    batdeck::sim::StandScene scene;
};

/// Runs `frames` frames of one recording through `Pipeline` (amplitudes), counting from `from`.
template <class Pipeline>
StreamCounts run_stream(const Condition& c, std::uint64_t seed, int frames, int from = 10) {
    batdeck::sim::RealSensorStream stream(c.profile, c.scene, seed);
    Pipeline p;
    alignas(4) std::array<std::uint16_t, 340> frame{};
    StreamCounts n;
    for (int k = 0; k < frames; ++k) {
        const batdeck::sim::RealFrameTruth t = stream.next(frame);
        const batdeck::Detection d = p.process(std::span<const std::uint16_t>(frame));
        if (k < from) { continue; }
        ++n.frames;
        const int first = static_cast<int>(t.first_index) - wall_tolerance;
        const int last = static_cast<int>(t.last_index) + wall_tolerance;
        const int at = d.has_target() ? static_cast<int>(d.index) : -1;
        if (t.in_range && at >= 0 && at < first) { ++n.ahead; }
        if (!t.in_range || t.fade_gain < 1.0F) {
            ++n.no_echo;
            if (at >= 0) { ++n.no_echo_detect; }
            continue;
        }
        ++n.with_echo;
        if (at < 0) {
            ++n.none;
        } else if (at >= first && at <= last) {
            ++n.on_wall;
        } else if (at > last) {
            ++n.beyond;
        }
    }
    return n;
}

/// A rate over seeds: mean, worst seed, and the 95 % interval of the mean (Student t over the
/// per-seed rates).
struct SeedRate {
    double mean = 0.0;
    double worst = 0.0;
    double lo = 0.0;
    double hi = 0.0;
};

inline SeedRate summarise(const std::vector<double>& r, bool higher_is_better) {
    SeedRate s;
    const auto n = static_cast<double>(r.size());
    for (const double v : r) { s.mean += v / n; }
    double var = 0.0;
    for (const double v : r) { var += (v - s.mean) * (v - s.mean) / (n - 1.0); }
    // t(0.975) for 19 .. 29 degrees of freedom is 2.09 .. 2.05
    const double half = (r.size() < 30 ? 2.09 : 2.05) * std::sqrt(var / n);
    s.lo = std::max(0.0, s.mean - half);
    s.hi = std::min(1.0, s.mean + half);
    s.worst = higher_is_better ? *std::min_element(r.begin(), r.end())
                               : *std::max_element(r.begin(), r.end());
    return s;
}

/// Every metric of one detector over `seeds` recordings of a condition.
struct SeedRates {
    SeedRate detection;    ///< first detection on the wall (frames with the echo present)
    SeedRate false_alarm;  ///< first detection ahead of the echo (all frames)
    SeedRate beyond;       ///< first detection behind the echo (frames with the echo present)
    SeedRate missed;       ///< nothing detected (frames with the echo present)
    SeedRate no_echo;      ///< a detection in a frame without an echo (of those frames)
};

template <class Pipeline>
SeedRates measure_seeds(const Condition& c, int seeds, int frames, std::uint64_t seed0 = 1) {
    std::vector<double> det;
    std::vector<double> fa;
    std::vector<double> be;
    std::vector<double> mi;
    std::vector<double> ne;
    for (int s = 0; s < seeds; ++s) {
        const StreamCounts n =
            run_stream<Pipeline>(c, seed0 + static_cast<std::uint64_t>(s), frames);
        det.push_back(n.detection());
        fa.push_back(n.false_alarm());
        const double we = n.with_echo > 0 ? n.with_echo : 1;
        be.push_back(n.beyond / we);
        mi.push_back(n.none / we);
        ne.push_back(n.no_echo > 0 ? static_cast<double>(n.no_echo_detect) / n.no_echo : 0.0);
    }
    return {summarise(det, true), summarise(fa, false), summarise(be, false), summarise(mi, false),
            summarise(ne, false)};
}

inline void print_rates(const char* what, const SeedRates& r) {
    const auto pct = [](double v) { return v * 100.0; };
    std::printf("%-34s on wall %5.1f %% (worst %5.1f, 95 %% %5.1f-%5.1f) | ahead %5.2f %% (worst "
                "%5.2f, %4.2f-%4.2f) | behind %4.1f %% | missed %4.1f %% (worst %4.1f) | no-echo "
                "det %4.1f %%\n",
                what, pct(r.detection.mean), pct(r.detection.worst), pct(r.detection.lo),
                pct(r.detection.hi), pct(r.false_alarm.mean), pct(r.false_alarm.worst),
                pct(r.false_alarm.lo), pct(r.false_alarm.hi), pct(r.beyond.mean),
                pct(r.missed.mean), pct(r.missed.worst), pct(r.no_echo.mean));
}

}  // namespace batdeck_test

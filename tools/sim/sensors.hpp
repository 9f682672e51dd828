// SPDX-License-Identifier: Apache-2.0
// batdeck-sim explore --sensors: flights of several sensor configurations (issue 13).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace batdeck_sim {

/// The options every batdeck-sim subcommand shares.
struct CommonOptions {
    std::string out = "sim-out";
    std::string scene_file;
    std::uint64_t seed = 1;
    unsigned jobs = 0;
    double fop_hz = 50000.0;
};

struct SensorsRun {
    CommonOptions common;
    int flights = 10;
    std::string detector = "fixed";
    int hover = -1;
    std::string hover_view = "free";
    double max_time_s = 1200.0;
    bool pictures = true;
    std::vector<std::string> sensors;  ///< configurations (SensorSetup specs)
    double memory_hold_s = -1.0;       ///< SensorSetup::memory_hold_s (< 0: its default)
    double side_stop_m = -1.0;         ///< SensorSetup::side_stop_m (< 0: the controller's)
};

/// Flies every configuration over the same seeds; writes results.csv (with the
/// configuration column), sensors.md, paths-<configuration>.png and paths-sensors.png.
int explore_sensors(const SensorsRun& run);

}  // namespace batdeck_sim

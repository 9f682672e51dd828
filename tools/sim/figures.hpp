// SPDX-License-Identifier: Apache-2.0
// batdeck-sim: the pictures (PNG via cairo).
#pragma once

#include <batdeck/sim/experiments.hpp>
#include <batdeck/sim/scene.hpp>
#include <batdeck/sim/simulator.hpp>

#include <string>
#include <vector>

namespace batdeck_sim {

/// Flight paths on the floor plan; one colour per flight, start o, crash x, battery low a
/// filled square, the time limit an open one.
bool draw_paths(const batdeck::sim::Scene& scene,
                const std::vector<const batdeck::sim::FlightResult*>& flights,
                const std::string& title, const std::string& png);

/// Range-time intensity of the ultrasound's filtered frames with both sensors' distances.
bool draw_rti(const std::vector<batdeck::sim::SweepFrame>& frames, const batdeck::sim::Scene& scene,
              double max_range_m, double metres_per_sample, double delay_samples,
              const std::string& png);

/// Mean and min/max of the filtered magnitude per sample, one curve per distance.
bool draw_characterization(const batdeck::sim::CharacterizationSeries& s, double metres_per_sample,
                           double delay_samples, const std::string& png);

/// Frees cairo's and fontconfig's process-wide caches (call once, at exit, after every picture:
/// keeps leak checkers quiet).
void release_picture_caches();

/// Motor-noise standard deviation and median for each filter setting.
bool draw_noise(const std::vector<batdeck::sim::NoiseStats>& stats, const std::string& png);

}  // namespace batdeck_sim

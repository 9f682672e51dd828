// SPDX-License-Identifier: Apache-2.0
// batdeck-replay --plot: a range-time image of the filtered magnitude with the detections, the
// distance and the forward velocity against time (PNG via cairo, tools/common/plot.hpp).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <batdeck/core/units.hpp>

namespace replay_picture {

/// One measurement of the replay.
struct Step {
    double t_s = 0.0;
    bool processed = false;  ///< the pipeline ran on the frame (not rejected, not stale)
    bool target = false;
    double distance_m = 0.0;
    double forward_mps = 0.0;
    double threshold_lsb = 0.0;  ///< the detection threshold at the end of the frame
};

/// The replayed recording.
struct Recording {
    std::size_t samples = 0;
    batdeck::SampleGeometry geometry{};
    std::vector<Step> steps;
    std::vector<float> filtered;  ///< steps x samples filtered magnitudes (LSB), -1: not processed
};

/// Draws the picture into `png`; false when it cannot be written (or there is nothing to draw).
bool draw(const Recording& r, const std::string& title, const std::string& png);

}  // namespace replay_picture

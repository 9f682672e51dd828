// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Host only: real-profile recordings of flights (issue 11). The simulator flies the drone
/// (sim/simulator.hpp, its own I/Q sensor and detector steer it); the poses it passes through,
/// one per frame of the real profile's frame rate, are then seen by the real-sensor model
/// (sim/real_sensor.hpp) through the same scene geometry (EchoModel).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "batdeck/sim/real_sensor.hpp"
#include "batdeck/sim/simulator.hpp"

namespace batdeck::sim {

/// The sensor poses of a simulated flight, one per frame at `frame_rate_hz` (the pose of the
/// latest measurement at or before each frame's time), at most `frames`; fewer when the
/// flight ends (crash, battery) first.
[[nodiscard]] inline std::vector<SensorPose>
flight_poses(const Scene& scene, FlightOptions opt, double frame_rate_hz, std::size_t frames) {
    std::vector<SensorPose> poses;
    if (!(frame_rate_hz > 0.0) || frames == 0) { return poses; }
    const double period_s = 1.0 / frame_rate_hz;
    opt.max_time_s = static_cast<double>(frames) * period_s + 1.0;
    opt.path_interval_s = 1e-6;  // every measurement (30 ms)
    const FlightResult r = fly(scene, opt);
    std::size_t k = 0;
    for (std::size_t n = 0; n < frames; ++n) {
        const double t = static_cast<double>(n) * period_s;
        while (k + 1 < r.path.size() && r.path[k + 1].t_s <= t + 1e-9) { ++k; }
        if (r.path.empty() || (k + 1 >= r.path.size() && r.path[k].t_s + 0.05 < t)) { break; }
        SensorPose p;
        p.position = {r.path[k].x, r.path[k].y, scene.flight_height_m};
        p.yaw = r.path[k].yaw;
        poses.push_back(p);
    }
    return poses;
}

/// Generates the frames of a flight: one call per pose, truth included.
class RealFlightRecorder {
public:
    /// A recorder of `profile` flying through `scene`, with its own random stream from `seed`.
    RealFlightRecorder(const RealSensorProfile& profile, const Scene& scene, std::uint64_t seed)
        : scene_(scene), source_(profile, scene.air), stream_(profile, seed) {}

    /// The frame of the sensor at `pose` into `amplitudes`, and its truth.
    RealFrameTruth next(std::span<std::uint16_t> amplitudes, const SensorPose& pose) {
        source_.echoes(scene_, pose, echoes_);
        return stream_.next(amplitudes, echoes_);
    }

    /// The stream that generates the frames (its profile and frame count).
    [[nodiscard]] const RealSensorStream& stream() const noexcept { return stream_; }

private:
    const Scene& scene_;
    RealEchoSource source_;
    RealSensorStream stream_;
    std::vector<RealEcho> echoes_;
};

}  // namespace batdeck::sim

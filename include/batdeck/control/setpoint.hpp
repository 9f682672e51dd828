// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// What the controller commands, and what it is fed.

#include <cstdint>

#include "batdeck/core/detection.hpp"

namespace batdeck::control {

/// A body-frame velocity setpoint. It maps one-to-one onto the Crazyflie's `setpoint_t`:
///   mode.x = mode.y = modeVelocity, velocity.x = forward_mps, velocity.y = lateral_mps,
///   mode.yaw = modeVelocity, attitudeRate.yaw = yaw_rate_dps, velocity_body = true,
///   mode.z = modeAbs with position.z = the hover height when `hold_height` is set;
/// sent with commanderSetSetpoint(&sp, 3). Positive yaw rate turns left (counter-clockwise
/// seen from above), as on the Crazyflie.
struct Setpoint {
    /// Forward velocity in the body frame, m/s.
    float forward_mps = 0.0F;
    float lateral_mps = 0.0F;  ///< always 0: the paper's drone only flies forward and turns
    /// Yaw rate, degrees per second; positive turns left.
    float yaw_rate_dps = 0.0F;
    /// Hold the hover height (the Crazyflie's mode.z = modeAbs).
    bool hold_height = true;

    friend constexpr bool operator==(const Setpoint&, const Setpoint&) = default;
};

/// One measurement as the controller sees it.
struct RangeMeasurement {
    /// The kinds of measurement.
    enum class Kind : std::uint8_t {
        obstacle,  ///< the closest obstacle is `distance_m` away
        free,      ///< nothing in range: free up to the sensor's range
        no_data,   ///< no fresh measurement (timeout, bus error, stale or rejected frame)
    };
    /// What the measurement says.
    Kind kind = Kind::no_data;
    /// Distance of the closest obstacle, metres (kind obstacle only).
    float distance_m = 0.0F;

    /// An obstacle `d` metres away.
    [[nodiscard]] static constexpr RangeMeasurement obstacle_at(float d) noexcept {
        return {Kind::obstacle, d};
    }
    /// Nothing detected: free up to the sensor's range.
    [[nodiscard]] static constexpr RangeMeasurement free_range() noexcept {
        return {Kind::free, 0.0F};
    }
    /// No fresh measurement this period.
    [[nodiscard]] static constexpr RangeMeasurement missing() noexcept {
        return {Kind::no_data, 0.0F};
    }
    /// A rejected frame (status != ok) is no fresh data; a valid one is an obstacle or free.
    [[nodiscard]] static constexpr RangeMeasurement from(const Detection& d) noexcept {
        if (!d.valid()) { return missing(); }
        return d.target ? obstacle_at(d.distance_m) : free_range();
    }
};

}  // namespace batdeck::control

// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Host only: the simulated Crazyflie 2.1 (paper: "Experimental Evaluation"). It tracks the
/// controller's velocity and yaw-rate setpoint with a lag, drifts and holds its height as a
/// Flow-deck drone does, tilts to accelerate (the deck's sensor looks where the drone points),
/// collides as its propeller envelope and flies until its battery is spent. Where each
/// constant of DroneParams comes from: docs/simulating.md, "The simulated drone".

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <optional>
#include <string>

#include "batdeck/control/setpoint.hpp"
#include "batdeck/sim/rng.hpp"
#include "batdeck/sim/scene.hpp"

namespace batdeck::sim {

/// The simulated Crazyflie 2.1 with a Flow deck: size, velocity and yaw response, the disturbances
/// of a real hover, and the battery (paper: "Experimental Evaluation").
struct DroneParams {
    /// Collision radius: the propeller envelope, metres.
    double radius_m = 0.065;
    /// Half the drone's height, for collisions with table tops, metres.
    double half_height_m = 0.02;
    /// Time constant of the velocity loop's response to a setpoint, seconds.
    double velocity_tau_s = 0.20;
    /// Time constant of the yaw-rate response, seconds.
    double yaw_tau_s = 0.10;
    /// The horizontal velocity drift of the Flow-deck estimate (m/s), per axis.
    Disturbance drift_mps{0.03, 1.5};
    /// The yaw-rate noise (degrees per second).
    Disturbance yaw_noise_dps{2.0, 1.0};
    /// The height error around the hover height (metres).
    Disturbance height_m{0.012, 2.0};
    double drag_per_s = 0.7;  ///< tilt needed against drag: atan(drag * v / g), ~4° at 1 m/s
    /// The velocity loop's tilt limit (the Crazyflie's rpLimit, 20°): the horizontal
    /// acceleration, speeding up and braking, is at most g tan(limit) (0: no limit).
    double max_tilt_deg = 0.0;
    /// Time constant of the attitude (pitch) response, seconds.
    double attitude_tau_s = 0.05;
    double base_mass_g = 34.0;      ///< Crazyflie 2.1 + Flow deck v2 + motors, props, battery
    double deck_mass_g = 3.0;       ///< BatDeck with one sensor (Multi-ranger with one: 2 g)
    double sensor_power_w = 0.001;  ///< ICU-30201 < 1 mW (VL53L1: ~50 mW)
    /// Hover power of the reference mass, watts.
    double reference_power_w = 11.0;
    /// The mass the reference power was measured at, grams.
    double reference_mass_g = 37.0;
    /// Battery capacity, mAh.
    double battery_mah = 350.0;
    /// Battery voltage, volts.
    double battery_v = 3.7;
    /// Fraction of the battery a flight may use, lower bound (drawn per flight).
    double usable_min = 0.68;
    /// Fraction of the battery a flight may use, upper bound.
    double usable_max = 1.0;

    /// Hover power of this drone: the reference power scaled with mass^1.5, plus the sensor's,
    /// watts.
    [[nodiscard]] double power_w() const {
        const double m = (base_mass_g + deck_mass_g) / reference_mass_g;
        return reference_power_w * std::pow(m, 1.5) + sensor_power_w;
    }
    /// Battery energy, joules.
    [[nodiscard]] double battery_j() const { return battery_mah * 3.6 * battery_v; }
};

/// Where the drone is and how it moves.
struct DroneState {
    /// Position in the scene, metres (z: height above the floor).
    Eigen::Vector3d position{0.0, 0.0, 0.7};
    double yaw = 0.0;                    ///< radians, counter-clockwise from east
    Eigen::Vector2d velocity{0.0, 0.0};  ///< world frame, actual
    Eigen::Vector2d tracked{0.0, 0.0};   ///< world frame, what the velocity loop achieved
    double yaw_rate = 0.0;               ///< rad/s
    double pitch = 0.0;                  ///< rad, positive nose up
    /// Flight time so far, seconds.
    double time_s = 0.0;
    /// Distance flown so far, metres.
    double distance_m = 0.0;
    /// Energy used so far, joules.
    double energy_j = 0.0;
};

/// What the drone hit.
struct Collision {
    /// Index of the obstacle in Scene::obstacles (Scene::floor_index: none).
    std::size_t obstacle = 0;
    bool from_below = false;   ///< the drone was under it (a table top)
    bool out_of_area = false;  ///< left the scene's area (a scene without walls)
};

/// Horizontal distance from a point to the obstacle's footprint (0 inside); a tube's
/// footprint is its axis projected on the floor, widened by its radius.
[[nodiscard]] inline double footprint_clearance(const Obstacle& o, const Eigen::Vector2d& p) {
    if (o.shape != Shape::tube) { return o.footprint_distance(p); }
    const Eigen::Vector2d a = o.p0.head<2>();
    const Eigen::Vector2d b = o.p1.head<2>();
    const Eigen::Vector2d ab = b - a;
    const double l2 = ab.squaredNorm();
    const double s = l2 > 1e-12 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
    return std::max(0.0, (p - (a + s * ab)).norm() - o.radius);
}

/// Does a drone at `c` (its centre) touch obstacle `o`?
[[nodiscard]] inline bool touches(const Obstacle& o, const Eigen::Vector3d& c,
                                  const DroneParams& d) {
    const double zlo = c.z() - d.half_height_m;
    const double zhi = c.z() + d.half_height_m;
    if (zhi < o.z0 || zlo > o.z1) { return false; }
    if (o.shape != Shape::tube) {
        if ((c.head<2>() - o.bound_center).norm() > o.bound_radius + d.radius_m) { return false; }
        return o.footprint_distance(c.head<2>()) < d.radius_m;
    }
    // tube: closest point of the axis in a metric that stretches z by radius / half height,
    // then the drone's cylinder (radius, half height) widened by the tube's radius
    const double k = d.radius_m / d.half_height_m;
    const Eigen::Vector3d scale(1.0, 1.0, k);
    const Eigen::Vector3d a = o.p0.cwiseProduct(scale);
    const Eigen::Vector3d b = o.p1.cwiseProduct(scale);
    const Eigen::Vector3d p = c.cwiseProduct(scale);
    const Eigen::Vector3d ab = b - a;
    const double l2 = ab.squaredNorm();
    const double s = l2 > 1e-12 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
    const Eigen::Vector3d q = o.p0 + s * (o.p1 - o.p0);
    return (q.head<2>() - c.head<2>()).norm() < d.radius_m + o.radius &&
           std::abs(q.z() - c.z()) < d.half_height_m + o.radius;
}

/// The first obstacle the drone touches, if any.
[[nodiscard]] inline std::optional<Collision>
find_collision(const Scene& scene, const Eigen::Vector3d& c, const DroneParams& d) {
    for (std::size_t i = 0; i < scene.obstacles.size(); ++i) {
        const Obstacle& o = scene.obstacles[i];
        if (touches(o, c, d)) { return Collision{i, c.z() < o.z0, false}; }
    }
    if (c.z() - d.half_height_m <= 0.0) { return Collision{Scene::floor_index, false, false}; }
    const double margin = 1.0;
    if (c.x() < scene.area_min.x() - margin || c.y() < scene.area_min.y() - margin ||
        c.x() > scene.area_max.x() + margin || c.y() > scene.area_max.y() + margin) {
        return Collision{Scene::floor_index, false, true};
    }
    return std::nullopt;
}

/// Smallest horizontal clearance from `c` to anything the drone could meet at its height or
/// fly under (obstacles starting below c.z + 0.5 m).
[[nodiscard]] inline double clearance(const Scene& scene, const Eigen::Vector3d& c) {
    double best = 1e9;
    for (const Obstacle& o : scene.obstacles) {
        if (o.z0 > c.z() + 0.5) { continue; }
        best = std::min(best, footprint_clearance(o, c.head<2>()));
    }
    return best;
}

/// The dynamics: advance() integrates one small step under a setpoint.
class FlightModel {
public:
    /// A drone at the origin with its own random stream; place() puts it in the scene.
    FlightModel(DroneParams p, double hover_height_m, Rng rng)
        : p_(p), hover_(hover_height_m), rng_(rng), drift_x_(p.drift_mps), drift_y_(p.drift_mps),
          yaw_noise_(p.yaw_noise_dps.sigma * std::numbers::pi / 180.0, p.yaw_noise_dps.tau_s),
          height_(p.height_m) {
        drift_x_.start(rng_);
        drift_y_.start(rng_);
        yaw_noise_.start(rng_);
        height_.start(rng_);
    }

    /// The parameters it flies with.
    [[nodiscard]] const DroneParams& params() const { return p_; }
    /// Its state (position, velocity, time, energy), for the simulator to read and reset.
    [[nodiscard]] DroneState& state() { return s_; }
    /// Its state.
    [[nodiscard]] const DroneState& state() const { return s_; }

    /// Puts the drone at `xy` with heading `yaw` (radians), hovering.
    void place(const Eigen::Vector2d& xy, double yaw) {
        s_.position = Eigen::Vector3d(xy.x(), xy.y(), hover_ + height_.value());
        s_.yaw = yaw;
    }

    /// Integrates one step of `dt` seconds under the body-frame setpoint `sp`.
    void advance(const control::Setpoint& sp, double dt) {
        const double c = std::cos(s_.yaw);
        const double s = std::sin(s_.yaw);
        const auto fwd = static_cast<double>(sp.forward_mps);
        const auto lat = static_cast<double>(sp.lateral_mps);
        const Eigen::Vector2d want(c * fwd - s * lat, s * fwd + c * lat);
        const double av = 1.0 - std::exp(-dt / p_.velocity_tau_s);
        Eigen::Vector2d accel = (want - s_.tracked) / p_.velocity_tau_s;
        if (p_.max_tilt_deg > 0.0) {
            const double a_max = 9.81 * std::tan(p_.max_tilt_deg * std::numbers::pi / 180.0);
            const double a = accel.norm();
            if (a * av * p_.velocity_tau_s > a_max * dt) {  // the lag's step exceeds the limit
                accel *= a_max / a;
                s_.tracked += accel * dt;
            } else {
                s_.tracked += (want - s_.tracked) * av;
            }
        } else {
            s_.tracked += (want - s_.tracked) * av;
        }
        // the tilt that produces this acceleration (and holds the speed against drag)
        const Eigen::Vector2d heading(c, s);
        const double a_fwd = accel.dot(heading) + p_.drag_per_s * s_.tracked.dot(heading);
        const double want_pitch = -std::atan(a_fwd / 9.81);
        s_.pitch += (want_pitch - s_.pitch) * (1.0 - std::exp(-dt / p_.attitude_tau_s));
        const Eigen::Vector2d drift(drift_x_.step(dt, rng_), drift_y_.step(dt, rng_));
        s_.velocity = s_.tracked + drift;
        const double ay = 1.0 - std::exp(-dt / p_.yaw_tau_s);
        const double want_rate = static_cast<double>(sp.yaw_rate_dps) * std::numbers::pi / 180.0;
        s_.yaw_rate += (want_rate - s_.yaw_rate) * ay;
        s_.yaw += (s_.yaw_rate + yaw_noise_.step(dt, rng_)) * dt;
        s_.yaw = std::remainder(s_.yaw, 2.0 * std::numbers::pi);
        const Eigen::Vector2d step = s_.velocity * dt;
        s_.position.head<2>() += step;
        s_.position.z() = hover_ + height_.step(dt, rng_);
        s_.distance_m += step.norm();
        s_.energy_j += p_.power_w() * dt;
        s_.time_s += dt;
    }

private:
    DroneParams p_;
    double hover_;
    Rng rng_;
    OrnsteinUhlenbeck drift_x_;
    OrnsteinUhlenbeck drift_y_;
    OrnsteinUhlenbeck yaw_noise_;
    OrnsteinUhlenbeck height_;
    DroneState s_{};
};

}  // namespace batdeck::sim

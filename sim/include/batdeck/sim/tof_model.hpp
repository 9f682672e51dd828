// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Host only: a model of the ST VL53L1 laser time-of-flight ranger the paper compares with
/// (Multi-ranger deck reduced to its front sensor): 27° field of view, ~4 m range, 33 Hz,
/// ~50 mW, blind to glass.
///
/// The field of view is sampled by rays (a grid inside the 27° cone: the SPAD array's region
/// of interest), weighted by the VCSEL's illumination, which is strongest on the axis and half
/// at the field's edge. Each ray is traced through the scene: a surface returns
/// `reflectance x cos(incidence) / r^2` of the ray's share of the light (Lambertian, and for a
/// target filling the ray's cone the footprint grows as r^2, so 1/r^2 overall), times what
/// earlier surfaces let through (glass passes 90 % each way and returns nothing: the sensor ranges
/// through glass doors to whatever is behind them). The returns fall into histogram bins; the
/// sensor (the VL53L1X reports one target) reports the strongest peak if it exceeds the
/// detection limit, which is set so that the datasheet's 88 % white target filling the field
/// of view is just detected at the 4 m maximum; a target covering part of the field, or a
/// darker one, is seen only closer (range ~ sqrt(reflectance x coverage): black fabric at 5 %
/// only within ~1 m), and a dark or small obstacle in front of a bright background is lost
/// behind it (the paper: the VL53L1 misses "the first part of the chair, where it does not
/// cover much of the FoV"). No target: the controller treats it as free range, as for the
/// ultrasound.
///
/// Ambient light: the datasheet's 4 m is the dark figure. In light the SPADs also count ambient
/// photons, whose shot noise raises the detection limit: ST's long-mode maximum distances fall
/// from 3.6 m (dark) to 0.73 m under strong ambient light, for a longer timing budget than the
/// < 30 ms a 33 Hz rate leaves. `ambient_range_m` is the white target's range in the lit office
/// of the paper's flights (2 m, between the dark and the strong-light figures; 0: dark): the
/// detection limit is 4x the dark one, so every target is seen half as far as in the dark.

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <vector>

#include "batdeck/sim/echo_model.hpp"
#include "batdeck/sim/rng.hpp"
#include "batdeck/sim/scene.hpp"

namespace batdeck::sim {

/// The VL53L1 laser time-of-flight sensor of the comparison (paper: "Experimental Evaluation");
/// glass passes most of its light.
struct TofSettings {
    /// Full field of view, degrees.
    double fov_deg = 27.0;
    double max_range_m = 4.0;  ///< datasheet, long-distance mode, 88 % white target, dark
    /// The white target's range in the office's ambient light, metres (0: dark, max_range_m).
    double ambient_range_m = 2.0;
    /// Reflectance of the datasheet's white target.
    double white_reflectance = 0.88;
    /// Closest distance it reports, metres.
    double min_range_m = 0.04;
    double bin_m = 0.15;           ///< histogram resolution (pulse width)
    int rays_across = 9;           ///< grid of rays across the FoV (~64 rays in the cone)
    double range_sigma_m = 0.004;  ///< ranging noise of a strong target
    double signal_noise = 0.08;    ///< relative signal fluctuation (shot noise, ambient)
    double rate_hz = 33.0;         ///< the paper ran it at the ultrasound's rate
    /// Power drawn while ranging, watts (for the flight time).
    double power_w = 0.05;
    /// Illumination at the edge of the field relative to the axis: the VCSEL's beam is about
    /// Gaussian, strongest on the axis (0.5: half at 13.5°, a beam of ~27° FWHM).
    double edge_illumination = 0.5;
};

/// One ToF measurement.
struct TofReading {
    /// A return was strong enough to report.
    bool target = false;
    /// The reported distance, metres.
    double distance_m = 0.0;
    double signal = 0.0;  ///< relative to the detection limit (>= 1 when detected)
    /// The obstacle that returned it (Scene::floor_index: the floor, or none).
    std::size_t obstacle = Scene::floor_index;
};

/// The ToF model: a grid of rays across the field of view, each returning from the first surface it
/// hits with that surface's reflectance; the strongest histogram bin above the detection limit is
/// the reading.
class TofModel {
public:
    /// A model with the given settings.
    explicit TofModel(TofSettings s = {}) : s_(s) {}

    /// Its settings.
    [[nodiscard]] const TofSettings& settings() const { return s_; }

    /// One measurement from `pose` (its position and axis).
    TofReading measure(const Scene& scene, const SensorPose& pose, Rng& rng) {
        const double reach = s_.ambient_range_m > 0.0 ? std::min(s_.ambient_range_m, s_.max_range_m)
                                                      : s_.max_range_m;
        const double limit = s_.white_reflectance / (reach * reach);
        build_rays(rng);
        double wsum = 0.0;
        for (const double wi : weights_) { wsum += wi; }
        const auto nbins = static_cast<std::size_t>(std::ceil(s_.max_range_m / s_.bin_m)) + 1;
        bins_.assign(nbins, Bin{});
        const double cy = std::cos(pose.yaw);
        const double sy = std::sin(pose.yaw);
        const double cp = std::cos(pose.pitch);
        const double sp = std::sin(pose.pitch);
        for (std::size_t ri = 0; ri < rays_.size(); ++ri) {
            const Eigen::Vector3d& r = rays_[ri];
            const double w = weights_[ri] / wsum;
            // sensor frame (x forward, y left, z up) -> world: pitch about y, then yaw about z
            const double x1 = cp * r.x() - sp * r.z();
            const double z1 = sp * r.x() + cp * r.z();
            const Eigen::Vector3d d(cy * x1 - sy * r.y(), sy * x1 + cy * r.y(), z1);
            double transmitted = 1.0;
            double t_min = s_.min_range_m;
            for (int hop = 0; hop < 4 && transmitted > 0.02; ++hop) {
                const RayHit hit = scene.ray_cast(pose.position, d, t_min, s_.max_range_m);
                if (!std::isfinite(hit.t)) { break; }
                const Material& m = scene.material_of(hit.obstacle);
                // light crosses what it passed through twice (out and back)
                const double sig = w * transmitted * transmitted * m.optical_reflectance *
                                   hit.cos_incidence / (hit.t * hit.t);
                const auto b = static_cast<std::size_t>(hit.t / s_.bin_m);
                if (b < bins_.size() && sig > 0.0) {
                    bins_[b].signal += sig;
                    bins_[b].weighted_t += sig * hit.t;
                    if (sig > bins_[b].strongest) {
                        bins_[b].strongest = sig;
                        bins_[b].obstacle = hit.obstacle;
                    }
                }
                transmitted *= m.optical_transmission;
                t_min = hit.t + 1e-4;
            }
        }
        // the strongest peak wins (a target straddling two bins is one peak)
        TofReading out;
        double best = 0.0;
        std::size_t best_bin = 0;
        for (std::size_t b = 0; b < bins_.size(); ++b) {
            const double sig = bins_[b].signal + (b + 1 < bins_.size() ? bins_[b + 1].signal : 0.0);
            if (sig > best) {
                best = sig;
                best_bin = b;
            }
        }
        if (!(best > 0.0)) { return out; }
        const double measured = best * (1.0 + s_.signal_noise * rng.normal());
        if (measured < limit) { return out; }
        const std::size_t b = best_bin;
        const bool two = b + 1 < bins_.size();
        const double wt = bins_[b].weighted_t + (two ? bins_[b + 1].weighted_t : 0.0);
        const double sigma = s_.range_sigma_m * std::sqrt(std::max(1.0, limit / best) * 4.0);
        out.target = true;
        out.distance_m = std::max(0.0, wt / best + sigma * rng.normal());
        out.signal = measured / limit;
        out.obstacle = two && bins_[b + 1].strongest > bins_[b].strongest ? bins_[b + 1].obstacle
                                                                          : bins_[b].obstacle;
        if (out.distance_m > s_.max_range_m) { out.target = false; }
        return out;
    }

private:
    struct Bin {
        double signal = 0.0;
        double weighted_t = 0.0;
        double strongest = 0.0;
        std::size_t obstacle = Scene::floor_index;
    };

    // A grid of rays inside the cone, shifted by a random sub-cell offset every measurement
    // (stratified sampling: a thin tube between two rays is still seen in the right share of
    // the measurements).
    void build_rays(Rng& rng) {
        rays_.clear();
        weights_.clear();
        const double log_edge = std::log(std::clamp(s_.edge_illumination, 1e-3, 1.0));
        const double half = 0.5 * s_.fov_deg * std::numbers::pi / 180.0;
        const double th = std::tan(half);
        const int n = std::max(1, s_.rays_across);
        const double cell = 2.0 / n;
        const double ja = (rng.uniform() - 0.5) * cell;
        const double jb = (rng.uniform() - 0.5) * cell;
        for (int i = 0; i < n; ++i) {
            for (int j = 0; j < n; ++j) {
                const double a = -1.0 + (i + 0.5) * cell + ja;
                const double b = -1.0 + (j + 0.5) * cell + jb;
                const double r2 = a * a + b * b;  // (off-axis tangent / edge tangent)^2
                if (r2 > 1.0) { continue; }
                rays_.push_back(Eigen::Vector3d(1.0, a * th, b * th).normalized());
                weights_.push_back(std::exp(log_edge * r2));
            }
        }
        if (rays_.empty()) {
            rays_.push_back(Eigen::Vector3d(1.0, 0.0, 0.0));
            weights_.push_back(1.0);
        }
    }

    TofSettings s_;
    std::vector<Eigen::Vector3d> rays_;
    std::vector<double> weights_;
    std::vector<Bin> bins_;
};

}  // namespace batdeck::sim

// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Host only: the paper's characterisation experiments on the simulator.
///
///  characterize  a wall at 0.5..4 m in 0.5 m steps, the sensor at 90° or 45° to it,
///                concrete or glass, 100 measurements each while hovering at 0.7 m (with the
///                hover's position and yaw jitter), through the reference pipeline (K_s = 3):
///                mean and min/max of the filtered magnitude per sample, and how often the
///                first peak lands on the wall's closest point.
///  noise         receive only (nothing transmitted) while hovering: the motor noise after
///                K_s in {1, 3, 5} x K_f in {1, 3}: mean, median, standard deviation, maximum.
///  sweep         the drone flies sideways at 0.1 m/s along a row of objects 1 m ahead,
///                logging the ultrasound's filtered frames and both sensors' distances (the
///                paper's comparison figure).

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "batdeck/control/oa_controller.hpp"
#include "batdeck/dsp/pipeline.hpp"
#include "batdeck/host/dynamic_pipeline.hpp"
#include "batdeck/sim/echo_model.hpp"
#include "batdeck/sim/office.hpp"
#include "batdeck/sim/rng.hpp"
#include "batdeck/sim/scene.hpp"
#include "batdeck/sim/tof_model.hpp"

namespace batdeck::sim {

/// Hover jitter of a Flow-deck Crazyflie holding position (the paper: "slight inaccuracies in
/// position/attitude control over time"): 2 cm and 1.5°, correlated over ~1 s. Disturbances as
/// DroneParams has them (Ornstein-Uhlenbeck processes).
struct HoverJitter {
    /// The horizontal position's jitter (metres), per axis.
    Disturbance position_m{0.02, 1.0};
    /// The yaw's jitter (degrees).
    Disturbance yaw_deg{1.5, 1.0};

    /// The yaw jitter's process in radians, the poses' unit.
    [[nodiscard]] OrnsteinUhlenbeck yaw_process_rad() const {
        return OrnsteinUhlenbeck(yaw_deg.sigma * std::numbers::pi / 180.0, yaw_deg.tau_s);
    }
};

/// The paper's chain (`reference_pipeline`) set to the simulated sensor's f_op and ODR, as
/// the firmware configures it from the port's calibration.
[[nodiscard]] inline batdeck::reference_pipeline reference_pipeline_for(const UltrasoundSensor& s) {
    batdeck::reference_pipeline pipeline;
    PipelineSettings ps;
    ps.geometry.f_op_hz = static_cast<float>(s.f_op_hz);
    ps.geometry.odr = s.odr;
    // a geometry it rejects keeps the defaults; batdeck-sim checks --fop-hz (40-60 kHz) first
    (void)pipeline.configure(ps);
    return pipeline;
}

/// A test wall for the characterisation: `distance_m` along the sensor's axis, its normal at
/// `angle_deg` to the axis (90° in the paper's words = facing the sensor = normal along the
/// axis; 45° = turned by 45°). The sensor sits at the origin looking along +x.
[[nodiscard]] inline Scene wall_scene(double distance_m, double angle_deg,
                                      const std::string& material, double height_m = 0.7) {
    Scene s;
    s.name = "wall";
    s.area_min = {-1.0, -1.0};
    s.area_max = {1.0, 1.0};
    s.flight_height_m = height_m;
    s.floor_material = *s.find_material("carpet");
    const double turn = (90.0 - angle_deg) * std::numbers::pi / 180.0;  // 0 = facing
    const double thick = 0.2;
    // the wall's surface passes through (distance, 0); its normal points back at -turn
    const Eigen::Vector2d n(-std::cos(turn), std::sin(turn));
    const Eigen::Vector2d centre = Eigen::Vector2d(distance_m, 0.0) - 0.5 * thick * n;
    s.add_box(material + " wall", material, centre, {thick, 10.0}, 0.0, 2.8, -turn);
    s.finalize();
    return s;
}

/// The one-way distance to the wall's closest point (where the paper's 45° peak comes from).
[[nodiscard]] inline double wall_closest_m(double distance_m, double angle_deg) {
    return distance_m * std::cos((90.0 - angle_deg) * std::numbers::pi / 180.0);
}

/// One distance of the sensor characterisation (the paper's "Sensor Characterization"): the
/// filtered magnitude per sample over the measurements, and how often the wall was found.
struct CharacterizationPoint {
    double distance_m = 0.0;  ///< along the axis
    double closest_m = 0.0;   ///< perpendicular distance
    /// Mean per sample over the measurements, LSB (raw magnitude inside the ringdown mask, filtered
    /// after it).
    std::vector<double> mean;
    /// Minimum per sample, LSB.
    std::vector<double> min;
    /// Maximum per sample, LSB.
    std::vector<double> max;
    /// Measurements taken (after the warm-up).
    std::size_t measurements = 0;
    std::size_t detected = 0;      ///< first peak within +-10 cm of the closest point
    std::size_t any_target = 0;    ///< any first peak
    double mean_detected_m = 0.0;  ///< mean distance of the first peaks
};

/// The characterisation of one wall angle and material at every distance.
struct CharacterizationSeries {
    /// Angle between the wall and the sensor's axis, degrees (90: facing it).
    double angle_deg = 90.0;
    /// The wall's material (a name of the scene's materials, e.g. "concrete", "glass").
    std::string material;
    /// One point per distance, in the order of CharacterizeOptions::distances.
    std::vector<CharacterizationPoint> points;
};

/// What characterize() measures.
struct CharacterizeOptions {
    /// Wall distances along the sensor's axis, metres.
    std::vector<double> distances{0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0};
    /// Measurements per distance.
    std::size_t measurements = 100;
    std::size_t warmup = 3;  ///< measurements before the 100, so the EMA sees a steady drone
    /// The simulated ICU-30201.
    UltrasoundSensor sensor{};
    /// The hovering drone's position and yaw noise.
    HoverJitter jitter{};
    /// Height of the sensor above the floor, metres.
    double height_m = 0.7;
    /// Seed of the random streams (a seed repeats a run exactly).
    std::uint64_t seed = 1;
};

[[nodiscard]] inline CharacterizationSeries
/// The paper's sensor characterisation: a wall at each distance, hovering in front of it, through
/// the reference pipeline.
characterize(double angle_deg, const std::string& material, const CharacterizeOptions& opt) {
    CharacterizationSeries series;
    series.angle_deg = angle_deg;
    series.material = material;
    for (std::size_t di = 0; di < opt.distances.size(); ++di) {
        const double d = opt.distances[di];
        const Scene scene = wall_scene(d, angle_deg, material, opt.height_m);
        EchoModel model(opt.sensor, scene.air);
        MotorNoise noise(opt.sensor.noise);
        const std::uint64_t seed =
            mix_seed(opt.seed, di * 1000U + static_cast<std::uint64_t>(angle_deg) * 7U +
                                   (material == "glass" ? 1U : 0U));
        Rng rng(seed);
        Rng jitter_rng(mix_seed(seed, 1));
        const double dt = 0.030;
        OrnsteinUhlenbeck jx(opt.jitter.position_m);
        OrnsteinUhlenbeck jy(opt.jitter.position_m);
        OrnsteinUhlenbeck jyaw = opt.jitter.yaw_process_rad();
        jx.start(jitter_rng);
        jy.start(jitter_rng);
        jyaw.start(jitter_rng);
        batdeck::reference_pipeline pipeline = reference_pipeline_for(opt.sensor);
        std::vector<IqSample> frame(opt.sensor.samples);
        CharacterizationPoint pt;
        pt.distance_m = d;
        pt.closest_m = wall_closest_m(d, angle_deg);
        const std::size_t n = opt.sensor.samples;
        pt.mean.assign(n, 0.0);
        pt.min.assign(n, 1e30);
        pt.max.assign(n, 0.0);
        double sum_detected = 0.0;
        for (std::size_t m = 0; m < opt.warmup + opt.measurements; ++m) {
            SensorPose pose;
            pose.position =
                Eigen::Vector3d(jx.step(dt, jitter_rng), jy.step(dt, jitter_rng), opt.height_m);
            pose.yaw = jyaw.step(dt, jitter_rng);
            model.measure(scene, pose, frame, noise, rng);
            const Detection det = pipeline.process(std::span<const IqSample>(frame));
            if (m < opt.warmup) { continue; }
            for (std::size_t k = 0; k < n; ++k) {
                const double v = k < pipeline.ringdown_samples()
                                     ? std::sqrt(static_cast<double>(squared_magnitude(frame[k])))
                                     : static_cast<double>(pipeline.filtered(k));
                pt.mean[k] += v;
                pt.min[k] = std::min(pt.min[k], v);
                pt.max[k] = std::max(pt.max[k], v);
            }
            ++pt.measurements;
            if (det.has_target()) {
                ++pt.any_target;
                sum_detected += static_cast<double>(det.distance_m);
                if (std::abs(static_cast<double>(det.distance_m) - pt.closest_m) <= 0.10) {
                    ++pt.detected;
                }
            }
        }
        for (double& v : pt.mean) {
            v /= static_cast<double>(std::max<std::size_t>(1, pt.measurements));
        }
        pt.mean_detected_m =
            pt.any_target > 0 ? sum_detected / static_cast<double>(pt.any_target) : 0.0;
        series.points.push_back(std::move(pt));
    }
    return series;
}

/// Statistics of the filtered receive-only noise for one filter shape (the paper's Fig. motor_var),
/// LSB.
struct NoiseStats {
    /// Slow-time EMA length.
    std::uint32_t ks = 1;
    /// Fast-time box length.
    std::uint32_t kf = 1;
    /// Mean.
    double mean = 0.0;
    /// Median.
    double median = 0.0;
    /// Standard deviation.
    double std = 0.0;
    /// 99th percentile.
    double p99 = 0.0;
    /// Maximum.
    double max = 0.0;
    std::vector<double> values;  ///< a subsample, for plots
};

/// What noise_study() measures.
struct NoiseOptions {
    /// Receive-only measurements per filter shape.
    std::size_t measurements = 500;
    /// Measurements before the statistics start, so that the EMA has settled.
    std::size_t warmup = 10;
    /// The simulated ICU-30201 (its motor-noise model).
    UltrasoundSensor sensor{};
    /// Seed of the random streams (a seed repeats a run exactly).
    std::uint64_t seed = 1;
};

/// Receive-only motor noise through the filters (the paper's Fig. motor_var).
[[nodiscard]] inline std::vector<NoiseStats> noise_study(const NoiseOptions& opt) {
    UltrasoundSensor sensor = opt.sensor;
    sensor.transmit = false;
    Scene empty;
    empty.finalize();
    EchoModel model(sensor, empty.air);
    MotorNoise noise(sensor.noise);
    Rng rng(mix_seed(opt.seed, 21));
    std::vector<std::vector<IqSample>> frames(opt.warmup + opt.measurements,
                                              std::vector<IqSample>(sensor.samples));
    SensorPose pose;
    for (auto& f : frames) { model.measure(empty, pose, f, noise, rng); }
    std::vector<NoiseStats> out;
    for (const std::uint32_t kf : {1U, 3U}) {
        for (const std::uint32_t ks : {1U, 3U, 5U}) {
            host::PipelineShape shape;
            shape.samples = sensor.samples;
            shape.ks = ks;
            shape.kf = kf;
            host::DynamicEchoPipeline p(shape);
            std::vector<double> v;
            for (std::size_t m = 0; m < frames.size(); ++m) {
                (void)p.process(std::span<const IqSample>(frames[m]));
                if (m < opt.warmup) { continue; }
                for (std::size_t k = shape.ringdown; k < shape.samples; ++k) {
                    v.push_back(static_cast<double>(p.filtered(k)));
                }
            }
            NoiseStats st;
            st.ks = ks;
            st.kf = kf;
            double s = 0.0;
            for (const double x : v) { s += x; }
            st.mean = s / static_cast<double>(v.size());
            double q = 0.0;
            for (const double x : v) { q += (x - st.mean) * (x - st.mean); }
            st.std = std::sqrt(q / static_cast<double>(v.size()));
            std::vector<double> sorted = v;
            std::sort(sorted.begin(), sorted.end());
            st.median = sorted[sorted.size() / 2];
            st.p99 = sorted[static_cast<std::size_t>(0.99 * static_cast<double>(sorted.size()))];
            st.max = sorted.back();
            for (std::size_t i = 0; i < v.size(); i += 7) { st.values.push_back(v[i]); }
            out.push_back(std::move(st));
        }
    }
    return out;
}

/// The row of objects of the paper's comparison figure, 1 m ahead of a drone flying along x
/// at y = 0 and facing +y.
[[nodiscard]] inline Scene comparison_row_scene() {
    Scene s;
    s.name = "comparison row";
    s.area_min = {-1.0, -0.5};
    s.area_max = {10.0, 0.5};
    s.flight_height_m = 0.7;
    s.floor_material = *s.find_material("carpet");
    const double y = 1.0;  // front faces
    s.add_box("wall", "concrete", {0.5, y + 0.1}, {1.2, 0.2}, 0.0, 2.8);
    s.add_box("glass door", "glass", {2.4, y + 0.006}, {1.0, 0.012}, 0.0, 2.1);
    detail::add_task_chair(s, {4.0, y + 0.55}, std::numbers::pi / 2.0);  // its back to the drone
    s.add_box("cupboard", "white laminate", {5.5, y + 0.225}, {0.8, 0.45}, 0.0, 2.0);
    s.add_box("cloth rack", "soft fabric", {7.0, y + 0.25}, {1.0, 0.5}, 0.55, 1.55);
    detail::add_bicycle(s, {8.8, y + 0.2}, 0.0);
    s.add_box("back wall", "concrete", {4.5, 3.6}, {12.0, 0.2}, 0.0, 2.8);
    s.finalize();
    return s;
}

/// One measurement of the comparison sweep: both sensors at one position along the row.
struct SweepFrame {
    /// Time since the start of the sweep, seconds.
    double t_s = 0.0;
    /// The drone's position along the row, metres.
    double x = 0.0;
    std::vector<float> filtered;  ///< the ultrasound pipeline's filtered magnitudes
    double us_m = -1.0;           ///< < 0: nothing detected
    /// The ToF's distance, metres; < 0: nothing detected.
    double tof_m = -1.0;
};

/// What sweep() flies: a straight line past a row of objects at constant speed.
struct SweepOptions {
    /// Start of the line (x), metres.
    double x0 = -0.5;
    /// End of the line (x), metres.
    double x1 = 9.8;
    /// Speed along the line, m/s.
    double speed_mps = 0.1;
    /// Measurement period, seconds.
    double period_s = 0.030;
    /// The simulated ICU-30201.
    UltrasoundSensor sensor{};
    /// The simulated VL53L1 ToF.
    TofSettings tof{};
    /// The drone's position and yaw noise across the line.
    HoverJitter jitter{};
    /// Seed of the random streams (a seed repeats a run exactly).
    std::uint64_t seed = 1;
};

/// The paper's comparison flight: ultrasound (reference pipeline) and ToF side by side along a row
/// of objects.
[[nodiscard]] inline std::vector<SweepFrame> sweep(const Scene& scene, const SweepOptions& opt) {
    EchoModel model(opt.sensor, scene.air);
    MotorNoise noise(opt.sensor.noise);
    TofModel tof(opt.tof);
    Rng rng(mix_seed(opt.seed, 31));
    Rng tof_rng(mix_seed(opt.seed, 32));
    Rng jitter_rng(mix_seed(opt.seed, 33));
    OrnsteinUhlenbeck jy(opt.jitter.position_m);
    OrnsteinUhlenbeck jyaw = opt.jitter.yaw_process_rad();
    jy.start(jitter_rng);
    jyaw.start(jitter_rng);
    batdeck::reference_pipeline pipeline = reference_pipeline_for(opt.sensor);
    std::vector<IqSample> frame(opt.sensor.samples);
    std::vector<SweepFrame> out;
    const auto n = static_cast<std::size_t>((opt.x1 - opt.x0) / (opt.speed_mps * opt.period_s));
    for (std::size_t i = 0; i < n; ++i) {
        const double t = static_cast<double>(i) * opt.period_s;
        SensorPose pose;
        pose.position = Eigen::Vector3d(opt.x0 + opt.speed_mps * t,
                                        jy.step(opt.period_s, jitter_rng), scene.flight_height_m);
        pose.yaw = 0.5 * std::numbers::pi + jyaw.step(opt.period_s, jitter_rng);
        pose.velocity = Eigen::Vector3d(opt.speed_mps, 0.0, 0.0);
        model.measure(scene, pose, frame, noise, rng);
        const Detection d = pipeline.process(std::span<const IqSample>(frame));
        const TofReading r = tof.measure(scene, pose, tof_rng);
        SweepFrame f;
        f.t_s = t;
        f.x = pose.position.x();
        f.filtered.resize(frame.size());
        for (std::size_t k = 0; k < frame.size(); ++k) { f.filtered[k] = pipeline.filtered(k); }
        f.us_m = d.has_target() ? static_cast<double>(d.distance_m) : -1.0;
        f.tof_m = r.target ? r.distance_m : -1.0;
        out.push_back(std::move(f));
    }
    return out;
}

}  // namespace batdeck::sim

// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Host only: one random-exploration flight, as in the paper's "In-field OA Tests".
///
/// Ultrasound: `hal::SensingLoop<SimPort, reference_pipeline, control::OaController>` (or
/// `adaptive_pipeline` with Detector::adaptive), the code the Crazyflie runs, measures every
/// 30 ms (33 Hz). Laser ToF: the same controller fed
/// the VL53L1 model's distance at the same rate ("same avoidance algorithm"). Either way the
/// setpoint of a measurement taken at t flies the drone from t + 30 ms (the paper's ~30 ms
/// from the start of a measurement to the command), integrated in 5 ms steps with collision
/// checks. A flight ends with a crash (any contact) or when the battery is spent.
///
/// Determinism: everything random comes from the flight's seed through separate streams
/// (start pose, battery, sensor noise, drone, controller), so a seed repeats a flight bit for
/// bit, and the ultrasound and ToF flights of one seed, with either detector, start from the
/// same pose with the same battery, motor noise and controller draws (paired comparisons).
///
/// Start-up hover: every flight first hovers at its start pose for `hover_measurements` (by
/// default what `adaptive_pipeline` needs to calibrate: its calibration_frames + floor_frames),
/// measuring with the controller off, then explores. By default the ultrasound
/// looks at free space during the hover (the scene without its obstacles: the pilot takes off
/// facing an open direction, as the adaptive detector's calibration requires);
/// HoverView::scene calibrates in the room itself. Both detectors and the ToF hover the same
/// way, so their flights of one seed stay comparable.

#include <Eigen/Dense>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "batdeck/control/oa_controller.hpp"
#include "batdeck/core/iq_sample.hpp"
#include "batdeck/dsp/adaptive_pipeline.hpp"
#include "batdeck/dsp/pipeline.hpp"
#include "batdeck/hal/measurement.hpp"
#include "batdeck/hal/sensing_loop.hpp"
#include "batdeck/sim/echo_model.hpp"
#include "batdeck/sim/flight.hpp"
#include "batdeck/sim/rng.hpp"
#include "batdeck/sim/scene.hpp"
#include "batdeck/sim/sim_port.hpp"
#include "batdeck/sim/tof_model.hpp"

namespace batdeck::sim {

/// Which sensor flies: the ultrasound (ICU-30201) or the laser ToF (VL53L1).
enum class SensorKind : unsigned char { ultrasound, tof };

/// "us" or "tof", as in results.csv.
[[nodiscard]] constexpr const char* to_string(SensorKind k) noexcept {
    return k == SensorKind::tof ? "tof" : "us";
}

/// The ultrasound's detector: the paper's fixed threshold (`batdeck::reference_pipeline`) or
/// the self-calibrating one (`batdeck::adaptive_pipeline`).
enum class Detector : unsigned char { fixed, adaptive };

/// "fixed" or "adaptive", as on the command line.
[[nodiscard]] constexpr const char* to_string(Detector d) noexcept {
    return d == Detector::adaptive ? "adaptive" : "fixed";
}

/// What the ultrasound sees during the start-up hover.
enum class HoverView : unsigned char {
    free_space,  ///< the scene's floor and air without obstacles (the calibration the adaptive
                 ///< detector asks for: take off with nothing within 4.6 m ahead)
    scene,       ///< the real scene at the start pose (calibrating in a cluttered room)
};

/// How one flight is flown: the sensor and detector, the start-up hover, the scoring of detections,
/// the models and the start.
struct FlightOptions {
    /// The sensor that flies.
    SensorKind sensor = SensorKind::ultrasound;
    Detector detector = Detector::fixed;  ///< ultrasound only
    AdaptiveSettings adaptive{};          ///< with Detector::adaptive; sets the hover length
    /// Start-up hover before the exploration: measurements with the controller off (zero
    /// setpoint: the drone hovers at its start pose; time and battery run). < 0: as long as
    /// the adaptive detector calibrates (calibration_frames + floor_frames of `adaptive`).
    /// The same for every detector and sensor, so that the flights of one seed stay
    /// comparable; 0 gives the flights without a hover.
    int hover_measurements = -1;
    /// The start-up hover's length in measurements (hover_measurements, or the adaptive
    /// detector's calibration when it is < 0).
    [[nodiscard]] std::size_t hover_count() const noexcept {
        return hover_measurements >= 0
                   ? static_cast<std::size_t>(hover_measurements)
                   : std::size_t{adaptive.calibration_frames} + adaptive.floor_frames;
    }
    /// What the ultrasound sees during the hover.
    HoverView hover_view = HoverView::free_space;
    /// The truth the detections are scored against: the nearest echo the scene returned with
    /// at least this amplitude (LSB; < 0: twice the motor noise's mean, 6 dB above the floor).
    double truth_level_lsb = -1.0;
    double truth_tolerance_m = 0.15;  ///< a detection within this of the truth is right
    double near_m = 0.80;             ///< obstacles closer than this make the controller turn
    /// Seed of the flight (start, noise, exploration): a seed repeats a flight exactly.
    std::uint64_t seed = 1;
    double max_time_s = 1200.0;  ///< safety stop (the battery ends flights at ~5..7 min)
    bool stop_on_crash = true;   ///< false: count contacts and fly on (benchmarks)
    /// Integration step of the flight dynamics and the collision checks, seconds.
    double substep_s = 0.005;
    /// Time between recorded path points, seconds.
    double path_interval_s = 0.1;
    /// The simulated ICU-30201.
    UltrasoundSensor ultrasound{};
    /// The simulated VL53L1.
    TofSettings tof{};
    /// The simulated drone.
    DroneParams drone{};
    hal::MeasurementConfig measurement{};  ///< the paper's: 340 samples, N = 4, 30 ms
    std::optional<Eigen::Vector3d> start;  ///< x, y, yaw; random when empty
    /// A random start keeps at least this distance from every obstacle, metres.
    double min_start_clearance_m = 0.5;
    bool model_pitch = true;  ///< the sensors tilt with the drone
};

/// One point of the flown path.
struct PathPoint {
    /// Flight time, seconds.
    double t_s = 0.0;
    /// Position x, metres.
    double x = 0.0;
    /// Position y, metres.
    double y = 0.0;
    /// Heading, radians.
    double yaw = 0.0;
    double detected_m = std::numeric_limits<double>::quiet_NaN();  ///< NaN: nothing detected
};

/// A measurement as the flight saw it (for recordings and plots).
struct MeasurementRecord {
    /// Flight time, seconds.
    double t_s = 0.0;
    bool hover = false;              ///< a start-up hover measurement (no controller)
    std::span<const IqSample> iq{};  ///< ultrasound only; valid during the callback
    /// The pipeline reported an obstacle.
    bool target = false;
    /// Its distance, metres.
    double distance_m = 0.0;
    /// Ground truth (ultrasound): the nearest echo of at least the truth level
    /// (FlightOptions::truth_level_lsb) the scene really returned, one-way metres; +inf when
    /// none. Its obstacle: an index into the scene's obstacles, or Scene::floor_index.
    double truth_distance_m = std::numeric_limits<double>::infinity();
    /// The obstacle of that echo (an index into the scene's obstacles, or Scene::floor_index).
    std::size_t truth_obstacle = Scene::floor_index;
    /// The commanded forward velocity, m/s.
    float forward_mps = 0.0F;
    /// The commanded yaw rate, degrees per second.
    float yaw_rate_dps = 0.0F;
};

/// The ultrasound's detections after the hover, scored against the echoes the scene really
/// returned (FlightOptions::truth_level_lsb).
struct DetectionTruth {
    std::size_t measurements = 0;  ///< scored measurements
    std::size_t phantoms = 0;      ///< detections closer than every real echo (by > tolerance)
    std::size_t noise_alarms = 0;  ///< detections closer than every echo of >= the floor's mean
    std::size_t free = 0;          ///< measurements with no real echo within the frame's range
    std::size_t free_alarms = 0;   ///< detections among those
    std::size_t near = 0;          ///< measurements with a real echo closer than near_m
    std::size_t near_missed = 0;   ///< ... not reported (nothing, or farther than tolerance)
    std::size_t matched = 0;       ///< detections within the tolerance of the truth
    double abs_error_sum = 0.0;    ///< of the matched detections, metres

    /// Adds another flight's counts (for totals over flights).
    DetectionTruth& operator+=(const DetectionTruth& o) {
        measurements += o.measurements;
        phantoms += o.phantoms;
        noise_alarms += o.noise_alarms;
        free += o.free;
        free_alarms += o.free_alarms;
        near += o.near;
        near_missed += o.near_missed;
        matched += o.matched;
        abs_error_sum += o.abs_error_sum;
        return *this;
    }
};

/// The outcome of one flight.
struct FlightResult {
    /// The sensor that flew.
    SensorKind sensor = SensorKind::ultrasound;
    /// The ultrasound's detector.
    Detector detector = Detector::fixed;
    /// The flight's seed.
    std::uint64_t seed = 0;
    /// Time flown until the crash or the end, seconds.
    double time_s = 0.0;
    /// Distance flown, metres.
    double distance_m = 0.0;
    /// The flight ended in a collision.
    bool crashed = false;
    std::string cause;     ///< what was hit ("glass door", "under desk"), or "battery"
    std::string category;  ///< glass, soft, under table, thin, hard, area
    /// The material of what was hit.
    std::string material;
    double endurance_s = 0.0;            ///< what the battery would have allowed
    std::size_t hover_measurements = 0;  ///< start-up hover
    std::size_t measurements = 0;        ///< after the hover
    std::size_t detections = 0;          ///< after the hover
    std::size_t contacts = 0;            ///< with stop_on_crash = false
    DetectionTruth truth;                ///< ultrasound only
    /// The flown path, one point per FlightOptions::path_interval_s.
    std::vector<PathPoint> path;
    /// The start: x, y (metres) and heading (radians).
    Eigen::Vector3d start{0.0, 0.0, 0.0};
};

/// Crash statistics group of a collision.
[[nodiscard]] inline std::string crash_category(const Scene& scene, const Collision& c) {
    if (c.out_of_area) { return "area"; }
    if (c.obstacle == Scene::floor_index) { return "floor"; }
    if (c.from_below) { return "under table"; }
    const Obstacle& o = scene.obstacles[c.obstacle];
    const Material& m = scene.materials[o.material];
    if (m.soft) { return "soft"; }
    if (m.optical_transmission > 0.5 && m.optical_reflectance < 0.05) { return "glass"; }
    if (o.shape != Shape::box && o.radius < 0.05) { return "thin"; }
    if (m.optical_transmission > 0.0) { return "thin"; }  // spoked wheels
    return "hard";
}

/// What a crash report names: the obstacle, "under" it, the floor, or "left the area".
[[nodiscard]] inline std::string crash_cause(const Scene& scene, const Collision& c) {
    if (c.out_of_area) { return "left the area"; }
    if (c.obstacle == Scene::floor_index) { return "floor"; }
    const std::string& n = scene.obstacles[c.obstacle].name;
    return c.from_below ? "under " + n : n;
}

/// A random start: inside the scene's area, clear of everything by `clearance_m`, not under
/// a table, random heading.
[[nodiscard]] inline Eigen::Vector3d random_start(const Scene& scene, double height,
                                                  double clearance_m, Rng& rng) {
    for (int attempt = 0; attempt < 100000; ++attempt) {
        const Eigen::Vector3d c(rng.uniform(scene.area_min.x(), scene.area_max.x()),
                                rng.uniform(scene.area_min.y(), scene.area_max.y()), height);
        if (clearance(scene, c) >= clearance_m) {
            return {c.x(), c.y(), rng.uniform(-std::numbers::pi, std::numbers::pi)};
        }
    }
    return {0.5 * (scene.area_min.x() + scene.area_max.x()),
            0.5 * (scene.area_min.y() + scene.area_max.y()), 0.0};
}

/// Called with every measurement of a flight (fly_one's optional sink).
using MeasurementSink = std::function<void(const MeasurementRecord&)>;

namespace detail {

/// The nearest echo of at least `level` LSB among `echoes` (one-way metres), or +inf.
[[nodiscard]] inline double nearest_echo_m(const std::vector<Echo>& echoes, double level) {
    double best = std::numeric_limits<double>::infinity();
    for (const Echo& e : echoes) {
        if (std::abs(e.amplitude) >= level && e.distance_m < best) { best = e.distance_m; }
    }
    return best;
}

/// The empty room the calibration hover looks at: the scene's floor and air, no obstacles.
[[nodiscard]] inline Scene free_space_of(const Scene& scene) {
    Scene free = scene;
    free.name = scene.name + " (free space)";
    free.obstacles.clear();
    free.corners.clear();
    free.finalize();
    return free;
}

template <class Pipeline>
[[nodiscard]] FlightResult fly_with(const Scene& scene, const FlightOptions& opt,
                                    const MeasurementSink& sink) {
    FlightResult res;
    res.sensor = opt.sensor;
    res.detector = opt.detector;
    res.seed = opt.seed;
    Rng start_rng(mix_seed(opt.seed, 11));
    Rng battery_rng(mix_seed(opt.seed, 12));
    const Eigen::Vector3d start = opt.start ? *opt.start
                                            : random_start(scene, scene.flight_height_m,
                                                           opt.min_start_clearance_m, start_rng);
    res.start = start;

    DroneParams dp = opt.drone;
    if (opt.sensor == SensorKind::tof) {
        dp.deck_mass_g = 2.0;  // Multi-ranger deck with one VL53L1
        dp.sensor_power_w = opt.tof.power_w;
    }
    const double usable = battery_rng.uniform(dp.usable_min, dp.usable_max);
    const double budget_j = dp.battery_j() * usable;
    res.endurance_s = budget_j / dp.power_w();

    FlightModel drone(dp, scene.flight_height_m, Rng(mix_seed(opt.seed, 13)));
    drone.place(start.head<2>(), start.z());
    const double period_s = static_cast<double>(opt.measurement.period_ms) * 1e-3;

    const Scene free_space = free_space_of(scene);
    SimWorld world;
    world.scene = &scene;
    const auto sync_world = [&]() {
        const DroneState& s = drone.state();
        world.pose.position = s.position;
        world.pose.yaw = s.yaw;
        world.pose.pitch = opt.model_pitch ? s.pitch : 0.0;
        world.pose.velocity = Eigen::Vector3d(s.velocity.x(), s.velocity.y(), 0.0);
        world.time_s = s.time_s;
    };
    sync_world();

    EchoModel model(opt.ultrasound, scene.air);
    MotorNoise noise(opt.ultrasound.noise);
    SimPort port(world, model, noise, mix_seed(opt.seed, 14));
    Pipeline pipeline;
    if constexpr (requires { pipeline.configure(opt.adaptive); }) {
        if (pipeline.configure(opt.adaptive) != ConfigStatus::ok) {
            res.cause = "invalid adaptive settings";
            return res;
        }
    }
    control::OaController controller(mix_seed(opt.seed, 15));
    std::vector<IqSample> buffer(opt.measurement.samples);
    hal::SensingLoop<SimPort, Pipeline> loop(port, pipeline, controller, buffer);
    TofModel tof(opt.tof);
    Rng tof_rng(mix_seed(opt.seed, 16));

    if (opt.sensor == SensorKind::ultrasound) {
        if (!loop.start(opt.measurement).ok()) {
            res.cause = "sensor did not start";
            return res;
        }
    }
    const double truth_level =
        opt.truth_level_lsb >= 0.0 ? opt.truth_level_lsb : 2.0 * opt.ultrasound.noise.mean_lsb;
    const double noise_level = opt.ultrasound.noise.mean_lsb;
    const std::size_t hover_n = opt.hover_count();

    control::Setpoint active{};  // hovering until the first measurement's setpoint arrives
    double next_path_t = 0.0;
    const auto substeps = static_cast<int>(std::lround(period_s / opt.substep_s));
    const double dt = period_s / substeps;
    for (std::size_t m = 0;; ++m) {
        const bool hover = m < hover_n;
        const DroneState& s = drone.state();
        // one measurement at the current pose
        MeasurementRecord rec;
        rec.t_s = s.time_s;
        rec.hover = hover;
        control::Setpoint sp{};
        if (opt.sensor == SensorKind::ultrasound) {
            world.scene = hover && opt.hover_view == HoverView::free_space ? &free_space : &scene;
            // the start-up hover: measurements without the controller (the setpoint stays zero)
            const hal::LoopStep step = hover ? loop.sense() : loop.step();
            sp = step.setpoint;
            rec.iq = port.frame();
            rec.target = step.fresh() && step.detection.has_target();
            rec.distance_m = step.detection.distance_m;
            for (const Echo& e : port.echoes()) {
                if (std::abs(e.amplitude) >= truth_level && e.distance_m < rec.truth_distance_m) {
                    rec.truth_distance_m = e.distance_m;
                    rec.truth_obstacle = e.obstacle;
                }
            }
            if (!hover) {
                // the truth: the nearest echo the scene really returned
                DetectionTruth& t = res.truth;
                const double truth = nearest_echo_m(port.echoes(), truth_level);
                const double d = rec.target ? rec.distance_m : 0.0;
                ++t.measurements;
                if (!std::isfinite(truth)) {
                    ++t.free;
                    if (rec.target) { ++t.free_alarms; }
                }
                if (rec.target && d < truth - opt.truth_tolerance_m) { ++t.phantoms; }
                // nothing at all there: not even an echo as strong as the floor's mean
                if (rec.target &&
                    d < nearest_echo_m(port.echoes(), noise_level) - opt.truth_tolerance_m) {
                    ++t.noise_alarms;
                }
                if (rec.target && std::abs(d - truth) <= opt.truth_tolerance_m) {
                    ++t.matched;
                    t.abs_error_sum += std::abs(d - truth);
                }
                if (truth < opt.near_m) {
                    ++t.near;
                    if (!rec.target || d > truth + opt.truth_tolerance_m) { ++t.near_missed; }
                }
            }
        } else if (!hover) {
            const TofReading r = tof.measure(scene, world.pose, tof_rng);
            const control::RangeMeasurement meas =
                r.target ? control::RangeMeasurement::obstacle_at(static_cast<float>(r.distance_m))
                         : control::RangeMeasurement::free_range();
            sp = controller(meas, static_cast<float>(period_s));
            rec.target = r.target;
            rec.distance_m = r.distance_m;
        }
        rec.forward_mps = sp.forward_mps;
        rec.yaw_rate_dps = sp.yaw_rate_dps;
        if (hover) {
            ++res.hover_measurements;
        } else {
            ++res.measurements;
            if (rec.target) { ++res.detections; }
        }
        if (sink) { sink(rec); }
        if (s.time_s >= next_path_t) {
            PathPoint p;
            p.t_s = s.time_s;
            p.x = s.position.x();
            p.y = s.position.y();
            p.yaw = s.yaw;
            if (rec.target) { p.detected_m = rec.distance_m; }
            res.path.push_back(p);
            next_path_t += opt.path_interval_s;
        }

        // the drone flies the previous setpoint until this one arrives
        bool ended = false;
        for (int k = 0; k < substeps; ++k) {
            drone.advance(active, dt);
            const DroneState& now = drone.state();
            if (now.energy_j >= budget_j) {
                res.cause = "battery";
                ended = true;
                break;
            }
            if (const auto hit = find_collision(scene, now.position, dp)) {
                if (opt.stop_on_crash || hit->out_of_area) {
                    res.crashed = true;
                    res.cause = crash_cause(scene, *hit);
                    res.category = crash_category(scene, *hit);
                    res.material = scene.material_of(hit->obstacle).name;
                    ended = true;
                    break;
                }
                ++res.contacts;
            }
        }
        active = sp;
        sync_world();
        if (ended || drone.state().time_s >= opt.max_time_s) { break; }
    }
    if (res.cause.empty()) { res.cause = "time limit"; }
    const DroneState& s = drone.state();
    res.time_s = s.time_s;
    res.distance_m = s.distance_m;
    PathPoint last;
    last.t_s = s.time_s;
    last.x = s.position.x();
    last.y = s.position.y();
    last.yaw = s.yaw;
    res.path.push_back(last);
    return res;
}

}  // namespace detail

/// Flies one flight: the start-up hover (FlightOptions::hover_measurements), then random
/// exploration until a crash, the battery or max_time_s ends it.
[[nodiscard]] inline FlightResult fly(const Scene& scene, const FlightOptions& opt,
                                      const MeasurementSink& sink = {}) {
    if (opt.sensor == SensorKind::ultrasound && opt.detector == Detector::adaptive) {
        return detail::fly_with<batdeck::adaptive_pipeline>(scene, opt, sink);
    }
    return detail::fly_with<batdeck::reference_pipeline>(scene, opt, sink);
}

}  // namespace batdeck::sim

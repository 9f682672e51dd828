// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Host only: one random-exploration flight, as in the paper's "In-field OA Tests".
///
/// Ultrasound: the firmware's `hal::SensorArray` of one sensor with `reference_pipeline` (or
/// `adaptive_pipeline` with Detector::adaptive) and `control::DirectionController`, which with
/// one sensor gives the setpoints of `hal::SensingLoop` with `control::OaController`, the code the
/// Crazyflie runs; it measures every 30 ms (33 Hz). `fly()` is `fly_setup()` (spatial.hpp) with
/// that one sensor. Laser ToF: the same controller fed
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
#include <cstdio>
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

/// Adds each listed member of `from` to the same member of `to` (totals of per-flight counts).
template <class T, class... Member>
void add_members(T& to, const T& from, Member T::*... members) {
    ((to.*members += from.*members), ...);
}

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
        using T = DetectionTruth;
        add_members(*this, o, &T::measurements, &T::phantoms, &T::noise_alarms, &T::free,
                    &T::free_alarms, &T::near, &T::near_missed, &T::matched, &T::abs_error_sum);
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

/// Why no flight can start in `scene` (empty when one can): no point of a 200 x 200 grid over
/// its area lies `clearance_m` clear of every obstacle at `height`. random_start would then
/// start every flight at the area's centre, inside an obstacle: a crash at 0 s, counted as one.
[[nodiscard]] inline std::string start_area_problem(const Scene& scene, double height,
                                                    double clearance_m) {
    constexpr int steps = 200;
    for (int i = 0; i <= steps; ++i) {
        for (int j = 0; j <= steps; ++j) {
            const double fx = static_cast<double>(i) / steps;
            const double fy = static_cast<double>(j) / steps;
            const Eigen::Vector3d c(
                scene.area_min.x() + fx * (scene.area_max.x() - scene.area_min.x()),
                scene.area_min.y() + fy * (scene.area_max.y() - scene.area_min.y()), height);
            if (clearance(scene, c) >= clearance_m) { return {}; }
        }
    }
    char m[24];
    std::snprintf(m, sizeof m, "%.2f", clearance_m);
    return "scene '" + scene.name + "': no point of its area is " + m +
           " m clear of every obstacle at the flight height (every flight would start inside "
           "one and crash at 0 s)";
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

}  // namespace detail

}  // namespace batdeck::sim

// fly(): the flight of one sensor is fly_setup() with that sensor (spatial.hpp, which needs
// the types above).
#include "batdeck/sim/spatial.hpp"

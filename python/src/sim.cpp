// SPDX-License-Identifier: Apache-2.0
// The simulator in Python (batdeck.sim): `record` flies one simulated flight and returns its
// frames and what the sensing loop did with them; `explore` flies the random-exploration
// flights of batdeck-sim explore (the same seeds, so the same flights). Both run without the GIL.

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "bindings.hpp"

#if defined(BATDECK_PYTHON_SIM)
#include <batdeck/sim/office.hpp>
#include <batdeck/sim/scene_json.hpp>
#include <batdeck/sim/simulator.hpp>
#endif

namespace batdeck_python {

#if defined(BATDECK_PYTHON_SIM)
namespace {

namespace sim = batdeck::sim;

// The scene a flight flies (the built-in office without a file); refused when no flight can
// start in its area, as batdeck-sim refuses it.
sim::Scene scene_of(const std::optional<std::string>& file) {
    if (!file) { return sim::office_scene(); }
    sim::Scene scene;
    try {
        scene = sim::load_scene(*file);
    } catch (const sim::SceneError& e) { throw py::value_error(e.what()); }
    if (const std::string why = sim::start_area_problem(scene, scene.flight_height_m,
                                                        sim::FlightOptions{}.min_start_clearance_m);
        !why.empty()) {
        throw py::value_error(why);
    }
    return scene;
}

sim::FlightOptions options(const std::string& sensor, const std::string& detector, double fop_hz,
                           int hover, const std::string& hover_view) {
    sim::FlightOptions o;
    o.sensor = require_one_of("sensor", sensor, {"us", "tof"}) == 1 ? sim::SensorKind::tof
                                                                    : sim::SensorKind::ultrasound;
    o.detector = require_one_of("detector", detector, {"fixed", "adaptive"}) == 1
                     ? sim::Detector::adaptive
                     : sim::Detector::fixed;
    o.hover_view = require_one_of("hover_view", hover_view, {"free", "scene"}) == 1
                       ? sim::HoverView::scene
                       : sim::HoverView::free_space;
    require_within("fop_hz", fop_hz, 40000.0, 60000.0, " Hz");
    // -1: the adaptive detector's calibration (FlightOptions::hover_count)
    require_within("hover", hover, -1, 100000);
    o.ultrasound.f_op_hz = fop_hz;
    o.hover_measurements = hover;
    return o;
}

py::dict flight_dict(const sim::FlightResult& r) {
    py::dict d;
    d["sensor"] = std::string(sim::to_string(r.sensor));
    d["detector"] = std::string(sim::to_string(r.detector));
    d["seed"] = r.seed;
    d["time_s"] = r.time_s;
    d["distance_m"] = r.distance_m;
    d["crashed"] = r.crashed;
    d["cause"] = r.cause;
    d["category"] = r.category;
    d["material"] = r.material;
    d["endurance_s"] = r.endurance_s;
    d["hover_measurements"] = r.hover_measurements;
    d["measurements"] = r.measurements;
    d["detections"] = r.detections;
    d["contacts"] = r.contacts;
    py::dict t;
    t["measurements"] = r.truth.measurements;
    t["phantoms"] = r.truth.phantoms;
    t["noise_alarms"] = r.truth.noise_alarms;
    t["free"] = r.truth.free;
    t["free_alarms"] = r.truth.free_alarms;
    t["near"] = r.truth.near;
    t["near_missed"] = r.truth.near_missed;
    t["matched"] = r.truth.matched;
    t["abs_error_sum_m"] = r.truth.abs_error_sum;
    d["truth"] = t;
    py::dict path;
    path["t_s"] = column(r.path, &sim::PathPoint::t_s);
    path["x_m"] = column(r.path, &sim::PathPoint::x);
    path["y_m"] = column(r.path, &sim::PathPoint::y);
    path["yaw_rad"] = column(r.path, &sim::PathPoint::yaw);
    path["detected_m"] = column(r.path, &sim::PathPoint::detected_m);
    d["path"] = path;
    d["start"] = py::make_tuple(r.start.x(), r.start.y(), r.start.z());
    return d;
}

}  // namespace
#endif

void bind_sim(py::module_& m) {
#if defined(BATDECK_PYTHON_SIM)
    m.attr("available") = true;
    m.def(
        "record",
        [](double seconds, const py::int_& seed_arg, const std::optional<std::string>& scene_file,
           const std::string& detector, double fop_hz) {
            const auto seed = non_negative<std::uint64_t>("seed", seed_arg);
            require_within("seconds", seconds, 0.1, 3600.0);
            const sim::Scene scene = scene_of(scene_file);
            sim::FlightOptions o = options("us", detector, fop_hz, -1, "free");
            o.seed = sim::mix_seed(seed, 0);  // as batdeck-sim record
            o.max_time_s = seconds;
            const std::size_t n = o.measurement.samples;
            std::vector<std::int16_t> iq;
            std::vector<double> t_s;
            std::vector<std::uint8_t> hover;
            std::vector<std::uint8_t> target;
            std::vector<float> distance;
            std::vector<float> forward;
            std::vector<float> yaw;
            std::vector<double> truth_m;
            std::vector<std::size_t> truth_obstacle;
            sim::FlightResult r;
            {
                py::gil_scoped_release release;
                r = sim::fly(scene, o, [&](const sim::MeasurementRecord& rec) {
                    const auto* q = reinterpret_cast<const std::int16_t*>(rec.iq.data());
                    iq.insert(iq.end(), q, q + 2 * rec.iq.size());
                    if (rec.iq.size() != n) { iq.resize(iq.size() + 2 * (n - rec.iq.size())); }
                    t_s.push_back(rec.t_s);
                    hover.push_back(rec.hover ? 1U : 0U);
                    target.push_back(rec.target ? 1U : 0U);
                    distance.push_back(static_cast<float>(rec.distance_m));
                    forward.push_back(rec.forward_mps);
                    yaw.push_back(rec.yaw_rate_dps);
                    truth_m.push_back(rec.truth_distance_m);
                    truth_obstacle.push_back(rec.truth_obstacle);
                });
            }
            const auto frames = static_cast<py::ssize_t>(t_s.size());
            py::dict d;
            d["t_s"] = to_numpy(std::move(t_s), {frames});
            d["iq"] = to_numpy(std::move(iq), {frames, static_cast<py::ssize_t>(n), 2});
            d["hover"] = to_numpy_bool(std::move(hover), {frames});
            d["target"] = to_numpy_bool(std::move(target), {frames});
            d["distance_m"] = to_numpy(std::move(distance), {frames});
            d["forward_mps"] = to_numpy(std::move(forward), {frames});
            d["yaw_rate_dps"] = to_numpy(std::move(yaw), {frames});
            // the ground truth: the nearest echo of at least the truth level (NaN: none), its
            // obstacle and material (as batdeck-sim record writes them into the log)
            py::list obstacle;
            py::list material;
            for (std::size_t k = 0; k < truth_m.size(); ++k) {
                const std::size_t ob = truth_obstacle[k];
                const bool seen = std::isfinite(truth_m[k]);
                if (!seen) {
                    truth_m[k] = std::nan("");
                    obstacle.append(std::string());
                    material.append(std::string());
                } else if (ob == sim::Scene::floor_index) {
                    obstacle.append(std::string("floor"));
                    material.append(scene.floor().name);
                } else {
                    obstacle.append(ob < scene.obstacles.size() ? scene.obstacles[ob].name
                                                                : std::string());
                    material.append(ob < scene.obstacles.size() ? scene.material_of(ob).name
                                                                : std::string());
                }
            }
            d["truth_distance_m"] = to_numpy(std::move(truth_m), {frames});
            d["truth_obstacle"] = obstacle;
            d["truth_material"] = material;
            d["flight"] = flight_dict(r);
            d["scene"] = scene.name;
            d["f_op_hz"] = fop_hz;
            d["odr_div"] = batdeck::divisor(o.measurement.odr);
            d["period_s"] = static_cast<double>(o.measurement.period_ms) * 1e-3;
            return d;
        },
        py::arg("seconds") = 20.0, py::arg("seed") = 1, py::arg("scene") = py::none(),
        py::arg("detector") = "fixed", py::arg("fop_hz") = 50000.0,
        "Flies one simulated ultrasound flight (the start-up hover, then random exploration) as "
        "batdeck-sim record does, and returns its I/Q frames with what the sensing loop did.");
    m.def(
        "explore",
        [](int flights, const std::string& sensor, const std::string& detector,
           const py::int_& seed_arg, const std::optional<std::string>& scene_file, int hover,
           const std::string& hover_view, double max_time_s, double fop_hz,
           const py::int_& jobs_arg) {
            const auto seed = non_negative<std::uint64_t>("seed", seed_arg);
            const auto jobs = non_negative<unsigned>("jobs", jobs_arg);
            require_within("flights", flights, 1, 100000);
            require_within("max_time_s", max_time_s, 1.0, 36000.0);
            const sim::Scene scene = scene_of(scene_file);
            sim::FlightOptions base = options(sensor, detector, fop_hz, hover, hover_view);
            base.max_time_s = max_time_s;
            const auto n = static_cast<std::size_t>(flights);
            std::vector<sim::FlightResult> results(n);
            {
                py::gil_scoped_release release;
                std::atomic<std::size_t> next{0};
                const unsigned hw = std::max(1U, std::thread::hardware_concurrency());
                const unsigned workers = std::max(
                    1U, std::min<unsigned>(jobs > 0 ? jobs : hw, static_cast<unsigned>(n)));
                std::vector<std::thread> pool;
                for (unsigned t = 0; t < workers; ++t) {
                    pool.emplace_back([&]() {
                        for (std::size_t i = next++; i < n; i = next++) {
                            sim::FlightOptions o = base;
                            o.seed = sim::mix_seed(seed, i);  // as batdeck-sim explore
                            results[i] = sim::fly(scene, o);
                        }
                    });
                }
                for (auto& t : pool) { t.join(); }
            }
            py::list out;
            for (const auto& r : results) { out.append(flight_dict(r)); }
            return out;
        },
        py::arg("flights") = 10, py::arg("sensor") = "us", py::arg("detector") = "fixed",
        py::arg("seed") = 1, py::arg("scene") = py::none(), py::arg("hover") = -1,
        py::arg("hover_view") = "free", py::arg("max_time_s") = 1200.0, py::arg("fop_hz") = 50000.0,
        py::arg("jobs") = 0,
        "Flies the random-exploration flights of batdeck-sim explore (flight i has the seed "
        "mix_seed(seed, i), as there) on `jobs` threads; one dict per flight.");
#else
    m.attr("available") = false;
#endif
}

}  // namespace batdeck_python

// SPDX-License-Identifier: Apache-2.0
// batdeck-sim explore --sensors: the same seeds flown by several sensor configurations.

#include "sensors.hpp"

#include <cairo.h>
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <batdeck/sim/office.hpp>
#include <batdeck/sim/scene_json.hpp>
#include <batdeck/sim/spatial.hpp>

#include "figures.hpp"

namespace fs = std::filesystem;
using batdeck::sim::FlightOptions;
using batdeck::sim::SensorSetup;
using batdeck::sim::SpatialResult;

namespace batdeck_sim {
namespace {

struct ConfigSummary {
    std::string name;
    std::size_t flights = 0;
    std::size_t crashes = 0;
    double time_s = 0.0;
    double distance_m = 0.0;
    std::map<std::string, std::size_t> categories;
    batdeck::sim::CrosstalkTruth crosstalk;
    batdeck::sim::BistaticTruth bistatic;
    std::size_t slots = 0;

    [[nodiscard]] double until_crash_m() const {
        return distance_m / static_cast<double>(std::max<std::size_t>(1, crashes));
    }
    [[nodiscard]] std::size_t kind(const std::string& k) const {
        const auto it = categories.find(k);
        return it == categories.end() ? 0 : it->second;
    }
};

void write_file(const fs::path& p, const std::string& text) {
    std::ofstream out(p, std::ios::binary);
    out << text;
    if (!out) { throw std::runtime_error(p.string() + ": cannot write"); }
}

std::string csv_quoted(const std::string& s) {
    if (s.find_first_of(",\"\n") == std::string::npos) { return s; }
    std::string q = "\"";
    for (const char ch : s) { q += ch == '"' ? std::string("\"\"") : std::string(1, ch); }
    return q + "\"";
}

std::string file_tag(const std::string& name) {
    std::string t;
    for (const char ch : name) {
        t += (std::isalnum(static_cast<unsigned char>(ch)) != 0 || ch == '-' || ch == '+') ? ch
                                                                                           : '_';
    }
    return t;
}

std::vector<SpatialResult> fly_all(const batdeck::sim::Scene& scene, const SensorSetup& setup,
                                   const SensorsRun& run) {
    const auto n = static_cast<std::size_t>(std::max(0, run.flights));
    std::vector<SpatialResult> results(n);
    std::atomic<std::size_t> next{0};
    std::mutex io;
    std::size_t done = 0;
    std::exception_ptr failure;
    const unsigned hw = std::max(1U, std::thread::hardware_concurrency());
    const unsigned jobs =
        std::max(1U, std::min<unsigned>(run.common.jobs > 0 ? run.common.jobs : hw,
                                        static_cast<unsigned>(std::max<std::size_t>(n, 1))));
    const auto worker = [&]() {
        for (std::size_t i = next++; i < n; i = next++) {
            FlightOptions o;
            o.detector = run.detector == "adaptive" ? batdeck::sim::Detector::adaptive
                                                    : batdeck::sim::Detector::fixed;
            o.seed =
                batdeck::sim::mix_seed(run.common.seed, i);  // the same for every configuration
            o.max_time_s = run.max_time_s;
            o.ultrasound.f_op_hz = run.common.fop_hz;
            o.hover_measurements = run.hover;
            o.hover_view = run.hover_view == "scene" ? batdeck::sim::HoverView::scene
                                                     : batdeck::sim::HoverView::free_space;
            try {
                results[i] = batdeck::sim::fly_setup(scene, o, setup);
            } catch (...) {  // a worker must not throw: the first error ends the run
                const std::lock_guard<std::mutex> lock(io);
                if (!failure) { failure = std::current_exception(); }
                next = n;
                return;
            }
            const auto& r = results[i].flight;
            const std::lock_guard<std::mutex> lock(io);
            fmt::print(stderr,
                       "[{}] flight {:>3}/{}: {} after {:.1f} s, {:.1f} m ({} of {} done)\n",
                       setup.name, i + 1, n, r.crashed ? "crash: " + r.cause : r.cause, r.time_s,
                       r.distance_m, ++done, n);
        }
    };
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < jobs; ++t) { pool.emplace_back(worker); }
    for (auto& t : pool) { t.join(); }
    if (failure) { std::rethrow_exception(failure); }
    return results;
}

// Side-by-side composite of the configurations' path pictures.
void compose(const std::vector<std::string>& pngs, const std::string& out) {
    std::vector<cairo_surface_t*> imgs;
    int w = 0;
    int h = 0;
    for (const auto& p : pngs) {
        cairo_surface_t* s = cairo_image_surface_create_from_png(p.c_str());
        if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS) {
            cairo_surface_destroy(s);
            continue;
        }
        w = std::max(w, cairo_image_surface_get_width(s));
        h = std::max(h, cairo_image_surface_get_height(s));
        imgs.push_back(s);
    }
    if (imgs.empty()) { return; }
    const int cols = imgs.size() > 2 ? 2 : static_cast<int>(imgs.size());
    const int rows = (static_cast<int>(imgs.size()) + cols - 1) / cols;
    cairo_surface_t* all = cairo_image_surface_create(CAIRO_FORMAT_RGB24, cols * w, rows * h);
    cairo_t* cr = cairo_create(all);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    for (std::size_t i = 0; i < imgs.size(); ++i) {
        const int c = static_cast<int>(i) % cols;
        const int r = static_cast<int>(i) / cols;
        cairo_set_source_surface(cr, imgs[i], c * w, r * h);
        cairo_paint(cr);
        cairo_surface_destroy(imgs[i]);
    }
    cairo_destroy(cr);
    cairo_surface_write_to_png(all, out.c_str());
    cairo_surface_destroy(all);
}

}  // namespace

int explore_sensors(const SensorsRun& run) {
    std::vector<SensorSetup> setups;
    for (const std::string& spec : run.sensors) {
        std::string error;
        const auto s = batdeck::sim::parse_sensor_setup(spec, error);
        if (!s) {
            fmt::print(stderr, "--sensors {}: {}\n", spec, error);
            return 2;
        }
        setups.push_back(*s);
        setups.back().memory_hold_s = run.memory_hold_s;
        setups.back().side_stop_m = run.side_stop_m;
    }
    const batdeck::sim::Scene scene = run.common.scene_file.empty()
                                          ? batdeck::sim::office_scene()
                                          : batdeck::sim::load_scene(run.common.scene_file);
    if (const std::string why = batdeck::sim::start_area_problem(
            scene, scene.flight_height_m, FlightOptions{}.min_start_clearance_m);
        !why.empty()) {
        throw std::runtime_error(why);
    }
    std::error_code ec;
    fs::create_directories(run.common.out, ec);
    if (ec) {
        throw std::runtime_error(run.common.out + ": cannot create the directory: " + ec.message());
    }

    std::string csv = "flight,sensor,time_s,distance_m,end,cause,configuration\n";
    std::vector<ConfigSummary> sums;
    std::vector<std::string> pngs;
    const auto t0 = std::chrono::steady_clock::now();
    for (const SensorSetup& setup : setups) {
        const std::vector<SpatialResult> rs = fly_all(scene, setup, run);
        ConfigSummary s;
        s.name = setup.name;
        s.flights = rs.size();
        for (std::size_t i = 0; i < rs.size(); ++i) {
            const auto& r = rs[i].flight;
            s.time_s += r.time_s;
            s.distance_m += r.distance_m;
            s.crosstalk += rs[i].crosstalk;
            s.bistatic += rs[i].bistatic;
            s.slots = rs[i].slots;
            if (r.crashed) {
                ++s.crashes;
                ++s.categories[r.category];
            }
            csv += fmt::format("{},{},{:.2f},{:.2f},{},{},{}\n", i + 1,
                               setup.count(batdeck::sim::SensorKind::ultrasound) > 0 ? "us" : "tof",
                               r.time_s, r.distance_m,
                               r.crashed ? "crash" : (r.cause == "battery" ? "battery" : "time"),
                               csv_quoted(r.crashed ? r.cause : ""), csv_quoted(setup.name));
        }
        sums.push_back(s);
        if (run.pictures) {
            std::vector<const batdeck::sim::FlightResult*> ptrs;
            for (const auto& r : rs) { ptrs.push_back(&r.flight); }
            const std::string png =
                (fs::path(run.common.out) / ("paths-" + file_tag(setup.name) + ".png")).string();
            const ConfigSummary& cs = sums.back();
            draw_paths(scene, ptrs,
                       fmt::format("{}: {} flights, {} crashes, {:.1f} m until crash", setup.name,
                                   cs.flights, cs.crashes, cs.until_crash_m()),
                       png);
            pngs.push_back(png);
        }
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    // the comparison table
    const ConfigSummary* base = nullptr;
    for (const auto& s : sums) {
        if (s.name == "us-front") { base = &s; }
    }
    std::string md = "## Sensor configurations (issue 13: spatial perception)\n\n";
    md += fmt::format("{} flights per configuration in the {}, seed {}, the same seeds (start "
                      "poses, batteries) for every configuration; {} detector.\n\n",
                      run.flights, scene.name, run.common.seed, run.detector);
    md += "| configuration | slots | crashes | mean time [s] | mean speed [m/s] | distance until "
          "crash [m] | vs us-front | glass | soft | under table | other | cross-talk phantoms "
          "(pipeline) | ... trusted after the gate | held by the gate |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    std::string txt;
    for (const auto& s : sums) {
        const double n = static_cast<double>(std::max<std::size_t>(1, s.flights));
        const std::size_t other =
            s.crashes - s.kind("glass") - s.kind("soft") - s.kind("under table");
        const auto pct = [](std::size_t k, std::size_t m) {
            return m == 0 ? std::string("-")
                          : fmt::format("{:.2f} %",
                                        100.0 * static_cast<double>(k) / static_cast<double>(m));
        };
        const std::string ratio =
            base != nullptr && base->until_crash_m() > 0.0
                ? fmt::format("{:.2f}x", s.until_crash_m() / base->until_crash_m())
                : "-";
        const std::string row = fmt::format(
            "| {} | {} | {} of {} ({:.0f} %) | {:.0f} | {:.2f} | {:.1f} | {} | {} | {} | {} | {} | "
            "{} | {} | {} |\n",
            s.name, s.slots, s.crashes, s.flights, 100.0 * static_cast<double>(s.crashes) / n,
            s.time_s / n, s.time_s > 0.0 ? s.distance_m / s.time_s : 0.0, s.until_crash_m(), ratio,
            s.kind("glass"), s.kind("soft"), s.kind("under table"), other,
            pct(s.crosstalk.phantoms, s.crosstalk.measurements),
            pct(s.crosstalk.trusted_phantoms, s.crosstalk.measurements),
            pct(s.crosstalk.unconfirmed, s.crosstalk.measurements));
        md += row;
        txt += row;
    }
    md += "\nDistance until crash = total distance / crashes (total distance when none crashed). "
          "Cross-talk phantoms: ultrasound detections closer than every echo of the sensor's own "
          "ping (by > 0.15 m) with another sensor's echo arriving earlier, in % of the "
          "ultrasound measurements after the hover.\n\n";
    for (const auto& s : sums) {
        const batdeck::sim::BistaticTruth& b = s.bistatic;
        if (b.listens == 0) { continue; }
        const auto share = [](std::size_t k, std::size_t m) {
            return m == 0 ? 0.0 : 100.0 * static_cast<double>(k) / static_cast<double>(m);
        };
        md += fmt::format(
            "Pitch-catch, {}: {} listener frames of fusable pairs, {:.1f} % fused as bistatic "
            "ranges ({} obstacles, the others free; {} refused), {:.2f} % of the obstacles closer "
            "than every reflected path of the transmitter's ping (by > {:.2f} m), {:.1f} % within "
            "it of the nearest (mean |error| {:.3f} m of one-way distance).\n\n",
            s.name, b.listens, share(b.fused, b.listens), b.obstacles, b.refused,
            share(b.phantoms, b.obstacles), batdeck::sim::FlightOptions{}.truth_tolerance_m,
            share(b.matched, b.obstacles),
            b.matched > 0 ? b.abs_error_sum / static_cast<double>(b.matched) : 0.0);
    }
    if (run.pictures && !pngs.empty()) {
        const std::string all = (fs::path(run.common.out) / "paths-sensors.png").string();
        compose(pngs, all);
        md += "![flight paths of the configurations](paths-sensors.png)\n\n";
    }
    fmt::print("Sensor configurations: {} flights each, seed {}\n{}", run.flights, run.common.seed,
               txt);
    fmt::print(stderr, "explore --sensors: {:.1f} s wall clock\n", wall);
    write_file(fs::path(run.common.out) / "results.csv", csv);
    write_file(fs::path(run.common.out) / "sensors.md", md);
    fmt::print(stderr, "wrote results.csv and sensors.md in {}\n", run.common.out);
    return 0;
}

}  // namespace batdeck_sim

// SPDX-License-Identifier: Apache-2.0
// batdeck-sim: the echo and flight simulator. Reproduces the paper's office experiment
// (ultrasound vs laser ToF), its sensor characterisation and motor-noise study, and writes
// recordings that batdeck-replay reads.
//
//   batdeck-sim explore --flights N --sensor us|tof|both --detector fixed|adaptive|both
//                       --seed S --out DIR [--scene FILE] [--hover M] [--hover-view free|scene]
//   batdeck-sim characterize --out DIR        wall at 0.5..4 m, 90°/45°, concrete/glass
//   batdeck-sim noise --out DIR               receive-only motor noise vs K_s, K_f
//   batdeck-sim compare --out DIR             the paper's row-of-objects comparison (RTI)
//   batdeck-sim record --seconds 20 --out DIR a batdeck log of one simulated flight
//   batdeck-sim record --profile real [--preset circular-2m|...|generic] [--wall 2] [--angle 0]
//                      [--material concrete|glass] [--rate 4.8] [--frames 100] [--flight]
//                      [--format log|amp] [--log FILE | --csv FILE]
//                                             a real-sensor amplitude recording with truth
//   batdeck-sim scene --write FILE [--png FILE] [--scene FILE]
//   batdeck-sim report --out DIR              (re)writes DIR/report.md
//
// Every command writes into DIR (CSV, PNG, a Markdown fragment) and refreshes DIR/report.md.

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <map>
#include <mutex>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <batdeck/host/amplitude_csv.hpp>
#include <batdeck/host/batdeck_log.hpp>
#include <batdeck/host/truth_csv.hpp>
#include <batdeck/sim/experiments.hpp>
#include <batdeck/sim/office.hpp>
#include <batdeck/sim/real_sensor_flight.hpp>
#include <batdeck/sim/scene_json.hpp>
#include <batdeck/sim/simulator.hpp>
#include <batdeck/version.hpp>

#include "common/cli.hpp"
#include "figures.hpp"
#include "sensors.hpp"

namespace fs = std::filesystem;
using batdeck::sim::FlightOptions;
using batdeck::sim::FlightResult;
using batdeck::sim::Scene;
using batdeck::sim::SensorKind;

namespace {

using Common = batdeck_sim::CommonOptions;

Scene load(const Common& c) {
    return c.scene_file.empty() ? batdeck::sim::office_scene()
                                : batdeck::sim::load_scene(c.scene_file);
}

// The scene a flight flies: refused when no flight can start in its area (random_start would
// start every flight inside an obstacle, a crash at 0 s).
Scene load_flyable(const Common& c) {
    Scene scene = load(c);
    if (const std::string why = batdeck::sim::start_area_problem(
            scene, scene.flight_height_m, FlightOptions{}.min_start_clearance_m);
        !why.empty()) {
        throw std::runtime_error(why);
    }
    return scene;
}

void ensure_dir(const std::string& d) {
    std::error_code ec;
    fs::create_directories(d, ec);
    if (ec) { throw std::runtime_error(d + ": cannot create the directory: " + ec.message()); }
}

// The folder a file goes into, created when missing (`--write d/x.json` with no d yet).
void ensure_parent(const fs::path& p) {
    if (p.has_parent_path()) { ensure_dir(p.parent_path().string()); }
}

void write_text(const fs::path& p, const std::string& text) {
    ensure_parent(p);
    std::ofstream out(p, std::ios::binary);
    out << text;
    if (!out) { throw std::runtime_error(p.string() + ": cannot write"); }
}

std::string read_text(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    if (!in) { return {}; }
    std::ostringstream os;
    os << in.rdbuf();
    return os.str();
}

std::string minsec(double s) {
    const auto total = static_cast<long>(std::lround(s));
    return fmt::format("{}'{:02}\"", total / 60, total % 60);
}

// A flown path as CSV: one row per path point (every 0.1 s and the end), metres and degrees;
// detected_m is empty where nothing was detected. `flight` > 0 adds a flight column.
std::string path_csv(const FlightResult& r, std::size_t flight, bool header) {
    std::string out = header ? (flight > 0 ? "flight,t_s,x_m,y_m,yaw_deg,detected_m\n"
                                           : "t_s,x_m,y_m,yaw_deg,detected_m\n")
                             : std::string();
    for (const batdeck::sim::PathPoint& p : r.path) {
        if (flight > 0) { out += fmt::format("{},", flight); }
        out += fmt::format(
            "{:.3f},{:.4f},{:.4f},{:.2f},{}\n", p.t_s, p.x, p.y, p.yaw * 180.0 / std::numbers::pi,
            std::isfinite(p.detected_m) ? fmt::format("{:.3f}", p.detected_m) : std::string());
    }
    return out;
}

std::string csv_field(const std::string& s) {
    if (s.find_first_of(",\"\n") == std::string::npos) { return s; }
    std::string q = "\"";
    for (const char ch : s) { q += ch == '"' ? std::string("\"\"") : std::string(1, ch); }
    return q + "\"";
}

// One row of a Markdown table; a `|` inside a cell is escaped, so it does not split the cell.
std::string md_row(std::initializer_list<std::string> cells) {
    std::string row = "|";
    for (const std::string& cell : cells) {
        row += ' ';
        for (const char ch : cell) { row += ch == '|' ? std::string("\\|") : std::string(1, ch); }
        row += " |";
    }
    return row + "\n";
}

// How a flight ended, for its picture and the log: the crash, "battery low" or the time limit.
std::string end_of(const FlightResult& r) {
    if (r.crashed) { return "crash: " + r.cause; }
    return r.cause == "battery" ? std::string("battery low") : r.cause;
}

const char* sensor_title(SensorKind k) {
    return k == SensorKind::tof ? "laser ToF (VL53L1, 27\u00B0 FoV)"
                                : "ultrasound (ICU-30201, 55\u00B0 FoV)";
}

// ------------------------------------------------------------------------------------------
// report.md: the fragments of every command that ran in DIR, with their pictures
// ------------------------------------------------------------------------------------------
void write_report(const std::string& dir) {
    std::string md = "# batdeck-sim report\n\n"
                     "Simulated BatDeck experiments (the paper's \"Sensor and Noise "
                     "Characterization\" and \"Experimental Evaluation\"), written by "
                     "`batdeck-sim`. The firmware's `hal::SensingLoop` with "
                     "`batdeck::reference_pipeline` (`--detector fixed`) or "
                     "`batdeck::adaptive_pipeline` (`--detector adaptive`) and "
                     "`control::OaController` flies the ultrasound drone; the laser-ToF drone "
                     "runs the same controller on the VL53L1 model's distance.\n\n";
    bool any = false;
    for (const char* part :
         {"explore.md", "sensors.md", "compare.md", "characterize.md", "noise.md"}) {
        const std::string t = read_text(fs::path(dir) / part);
        if (!t.empty()) {
            md += t + "\n";
            any = true;
        }
    }
    if (!any) { md += "_No experiment has written into this folder yet._\n"; }
    md += "## The model's constants and where they come from\n\n"
          "| constant | value | source |\n|---|---|---|\n"
          "| echo of an ideal plane at 1 m | 36000 LSB | calibrated: concrete at 90\u00B0 "
          "reliably detected to 2.5 m, not at 3 m (paper) |\n"
          "| beam | 55\u00B0 at -6 dB round trip (baffled piston, ka 3.5); -10 dB one way "
          "to 90\u00B0; body shade -10 dB below 60\u00B0 | paper's FoV; side level: no wall "
          "crash in the paper's 44 min needs >= -13 dB |\n"
          "| air absorption | 1.7 dB/m at 50 kHz, 22 \u00B0C, 45 % RH | ISO 9613-1 |\n"
          "| transmit, ringdown | 512 MUTCLK cycles = 8 samples; ringdown to the floor by "
          "sample ~19 | paper (512 + 45 cycles, 20-sample mask) |\n"
          "| PMUT bandwidth | 6 kHz (Q ~ 8): rise ~1 sample, fast-time noise correlation "
          "0.22 | assumed |\n"
          "| motor noise | Rayleigh mean 1700 LSB, slow-time correlation 0.45 | paper: "
          "1700 AU floor; K_s = 3 halves the std |\n"
          "| acoustic reflection | hard surfaces 0.95..0.99, upholstery 0.35, task chairs "
          "0.5, carpet 0.6 | impedance ratio; absorption ~0.88 of thick upholstery; task "
          "chairs calibrated to the paper's comparison flight (chair detected, weaker) |\n"
          "| VL53L1 | 27\u00B0 FoV, 4 m for an 88 % target, strongest peak, glass passes "
          "90 % | ST datasheet; paper |\n"
          "| drone | radius 6.5 cm (propeller envelope), velocity lag 0.2 s, yaw lag 0.1 s, "
          "drift 3 cm/s, height +-1.2 cm, tilt = atan(a/g) | paper (10 cm drone, 47 mm "
          "propellers); Crazyflie typical |\n"
          "| battery | 350 mAh x 3.7 V, 11 W at 37 g (~m^1.5), 68..100 % usable | paper: "
          "flights of 287..430 s |\n\n";

    write_text(fs::path(dir) / "report.md", md);
}

// ------------------------------------------------------------------------------------------
// explore
// ------------------------------------------------------------------------------------------
struct ExploreOptions {
    int flights = 10;
    std::string sensor = "us";
    std::string detector = "fixed";
    int hover = -1;
    std::string hover_view = "free";
    double max_time_s = 1200.0;
    bool pictures = true;
    std::vector<std::string> sensors;  // --sensors: configurations (sensors.cpp)
    double memory_hold_s = -1.0;       // --memory-hold
    double side_stop_m = -1.0;         // --side-stop
};

using batdeck::sim::Detector;

// One series of flights: a sensor, and for the ultrasound a detector.
struct Series {
    SensorKind kind = SensorKind::ultrasound;
    Detector detector = Detector::fixed;

    [[nodiscard]] bool ultrasound() const { return kind == SensorKind::ultrasound; }
    // detections.csv's detector column
    [[nodiscard]] std::string detector_name() const {
        return ultrasound() ? to_string(detector) : "none";
    }
    // file names: the fixed detector keeps the names of the runs before the adaptive one
    [[nodiscard]] std::string tag() const {
        return ultrasound() && detector == Detector::adaptive
                   ? std::string(to_string(kind)) + "-adaptive"
                   : std::string(to_string(kind));
    }
    [[nodiscard]] std::string title() const {
        return ultrasound()
                   ? fmt::format("{}, {} detector", sensor_title(kind),
                                 detector == Detector::adaptive ? "adaptive (self-calibrating)"
                                                                : "fixed (paper, 6000 LSB)")
                   : sensor_title(kind);
    }
};

FlightOptions flight_options(const Series& series, const Common& c, const ExploreOptions& e,
                             std::size_t i) {
    FlightOptions o;
    o.sensor = series.kind;
    o.detector = series.detector;
    o.seed = batdeck::sim::mix_seed(c.seed, i);  // the same for every series: paired flights
    o.max_time_s = e.max_time_s;
    o.ultrasound.f_op_hz = c.fop_hz;
    o.hover_measurements = e.hover;
    o.hover_view = e.hover_view == "scene" ? batdeck::sim::HoverView::scene
                                           : batdeck::sim::HoverView::free_space;
    return o;
}

std::vector<FlightResult> run_flights(const Scene& scene, const Series& series, const Common& c,
                                      const ExploreOptions& e) {
    const auto n = static_cast<std::size_t>(e.flights);
    std::vector<FlightResult> results(n);
    std::atomic<std::size_t> next{0};
    std::atomic<std::size_t> done{0};
    std::mutex io;
    const unsigned hw = std::max(1U, std::thread::hardware_concurrency());
    const unsigned jobs =
        std::max(1U, std::min<unsigned>(c.jobs > 0 ? c.jobs : hw, static_cast<unsigned>(n)));
    const auto worker = [&]() {
        for (std::size_t i = next++; i < n; i = next++) {
            results[i] = batdeck::sim::fly(scene, flight_options(series, c, e, i));
            const FlightResult& r = results[i];
            const std::lock_guard<std::mutex> lock(io);
            fmt::print(stderr,
                       "[{}] flight {:>2}/{}: {} after {:.1f} s, {:.1f} m ({} of {} done)\n",
                       series.tag(), i + 1, n, end_of(r), r.time_s, r.distance_m, ++done, n);
        }
    };
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < jobs; ++t) { pool.emplace_back(worker); }
    for (auto& t : pool) { t.join(); }
    return results;
}

struct Summary {
    double mean_time = 0.0;
    double mean_distance = 0.0;
    std::size_t flights = 0;
    std::size_t crashes = 0;
    double time_until_crash = 0.0;  // total / crashes (total when none crashed)
    double distance_until_crash = 0.0;
    std::map<std::string, std::size_t> causes;
    std::map<std::string, std::size_t> categories;
    batdeck::sim::DetectionTruth truth;
    std::size_t measurements = 0;
    std::size_t detections = 0;
};

Summary summarize(const std::vector<FlightResult>& rs) {
    Summary s;
    double t = 0.0;
    double d = 0.0;
    for (const auto& r : rs) {
        t += r.time_s;
        d += r.distance_m;
        s.truth += r.truth;
        s.measurements += r.measurements;
        s.detections += r.detections;
        if (r.crashed) {
            ++s.crashes;
            ++s.causes[r.cause];
            ++s.categories[r.category];
        }
    }
    s.flights = rs.size();
    const auto n = static_cast<double>(std::max<std::size_t>(1, rs.size()));
    s.mean_time = t / n;
    s.mean_distance = d / n;
    const auto c = static_cast<double>(std::max<std::size_t>(1, s.crashes));
    s.time_until_crash = t / c;
    s.distance_until_crash = d / c;
    return s;
}

std::string counts(const std::map<std::string, std::size_t>& m) {
    std::string out;
    for (const auto& [k, v] : m) { out += fmt::format("{}{} {}", out.empty() ? "" : ", ", k, v); }
    return out.empty() ? std::string("none") : out;
}

std::string percent(std::size_t part, std::size_t whole) {
    return whole == 0 ? std::string("\u2014")
                      : fmt::format("{:.2f} %",
                                    100.0 * static_cast<double>(part) / static_cast<double>(whole));
}

std::string table(const Series& series, const std::vector<FlightResult>& rs, const Summary& s,
                  const std::string& scene, std::uint64_t seed, bool markdown) {
    std::string t;
    const auto row = [&](const std::string& a, const std::string& b, const std::string& c,
                         const std::string& d, const std::string& e) {
        t += markdown ? md_row({a, b, c, d, e})
                      : fmt::format(" {:>9} | {:>8} | {:>5} | {:>12} | {}\n", a, b, c, d, e);
    };
    t += markdown ? fmt::format("### Random exploration, {}\n\n", series.title())
                  : fmt::format("Random exploration, {}: {} flights in the {}, seed {}\n",
                                series.title(), rs.size(), scene, seed);
    if (markdown) {
        t += fmt::format("{} flights in the {}, seed {}.\n\n", rs.size(), scene, seed);
    }
    row("Exp.", "Time [s]", "Crash", "Distance [m]", "End");
    t += markdown ? "|---|---|---|---|---|\n"
                  : "-----------+----------+-------+--------------+-----------------\n";
    for (std::size_t i = 0; i < rs.size(); ++i) {
        const auto& r = rs[i];
        row(fmt::format("({})", i + 1), fmt::format("{:.0f}", r.time_s),
            r.crashed ? (markdown ? "\u2713" : "yes") : (markdown ? "\u00D7" : "no"),
            fmt::format("{:.1f}", r.distance_m), r.cause);
    }
    if (!markdown) { t += "-----------+----------+-------+--------------+-----------------\n"; }
    row(markdown ? "**Average**" : "Average", fmt::format("{:.0f}", s.mean_time),
        fmt::format("{:.0f}%", 100.0 * static_cast<double>(s.crashes) /
                                   static_cast<double>(std::max<std::size_t>(1, rs.size()))),
        fmt::format("{:.1f}", s.mean_distance), "");
    const std::string until =
        fmt::format("Time / distance until crash (total / crashes): {} / {:.1f} m{}",
                    minsec(s.time_until_crash), s.distance_until_crash,
                    s.crashes == 0 ? " (no crash: totals)" : "");
    t += markdown ? "\n**" + until + "**\n" : until + "\n";
    if (!s.categories.empty()) {
        t += fmt::format("{}Crashes by kind: {}; by obstacle: {}\n", markdown ? "\n" : "",
                         counts(s.categories), counts(s.causes));
    }
    return t;
}

// Fixed vs adaptive on the same flights (same seeds, start poses, batteries, noise draws).
std::string detector_comparison(const std::vector<FlightResult>& fx,
                                const std::vector<FlightResult>& ad, const Summary& f,
                                const Summary& a, bool markdown) {
    std::vector<std::array<std::string, 3>> rows;
    const auto add = [&rows](std::string what, std::string x, std::string y) {
        rows.push_back({std::move(what), std::move(x), std::move(y)});
    };
    const auto pct = [](std::size_t k, std::size_t n) {
        return fmt::format("{:.0f} %", 100.0 * static_cast<double>(k) /
                                           static_cast<double>(std::max<std::size_t>(1, n)));
    };
    add("mean time per flight", fmt::format("{:.0f} s", f.mean_time),
        fmt::format("{:.0f} s", a.mean_time));
    add("mean distance per flight", fmt::format("{:.1f} m", f.mean_distance),
        fmt::format("{:.1f} m", a.mean_distance));
    add("crashes", fmt::format("{} of {} ({})", f.crashes, f.flights, pct(f.crashes, f.flights)),
        fmt::format("{} of {} ({})", a.crashes, a.flights, pct(a.crashes, a.flights)));
    add("time until crash (total / crashes)", minsec(f.time_until_crash),
        minsec(a.time_until_crash));
    add("distance until crash", fmt::format("{:.1f} m", f.distance_until_crash),
        fmt::format("{:.1f} m", a.distance_until_crash));
    add("crashes by kind", counts(f.categories), counts(a.categories));
    add("crashes by obstacle", counts(f.causes), counts(a.causes));
    add("measurements after the hover", fmt::format("{}", f.measurements),
        fmt::format("{}", a.measurements));
    add("measurements with a detection", percent(f.detections, f.measurements),
        percent(a.detections, a.measurements));
    add("phantom detections (closer than every real echo, % of measurements)",
        percent(f.truth.phantoms, f.truth.measurements),
        percent(a.truth.phantoms, a.truth.measurements));
    add("noise alarms (closer than every echo >= the floor's mean, % of measurements)",
        percent(f.truth.noise_alarms, f.truth.measurements),
        percent(a.truth.noise_alarms, a.truth.measurements));
    add("detections with no real echo in range (% of such measurements)",
        fmt::format("{} ({} of {})", percent(f.truth.free_alarms, f.truth.free),
                    f.truth.free_alarms, f.truth.free),
        fmt::format("{} ({} of {})", percent(a.truth.free_alarms, a.truth.free),
                    a.truth.free_alarms, a.truth.free));
    add("obstacle < 0.8 m not reported (% of such measurements)",
        percent(f.truth.near_missed, f.truth.near), percent(a.truth.near_missed, a.truth.near));
    const auto err = [](const batdeck::sim::DetectionTruth& t) {
        return t.matched == 0 ? std::string("\u2014")
                              : fmt::format("{:.1f} cm", 100.0 * t.abs_error_sum /
                                                             static_cast<double>(t.matched));
    };
    add("mean |reported - true| of the right detections", err(f.truth), err(a.truth));
    std::size_t longer = 0;
    std::size_t shorter = 0;
    std::size_t fixed_only = 0;
    std::size_t adaptive_only = 0;
    for (std::size_t i = 0; i < std::min(fx.size(), ad.size()); ++i) {
        longer += ad[i].distance_m > fx[i].distance_m ? 1U : 0U;
        shorter += ad[i].distance_m < fx[i].distance_m ? 1U : 0U;
        fixed_only += fx[i].crashed && !ad[i].crashed ? 1U : 0U;
        adaptive_only += ad[i].crashed && !fx[i].crashed ? 1U : 0U;
    }
    add("paired: flights that flew farther", fmt::format("{}", shorter), fmt::format("{}", longer));
    add("paired: crashed while the other did not", fmt::format("{}", fixed_only),
        fmt::format("{}", adaptive_only));

    std::string t;
    if (markdown) {
        t += "| same flights | fixed (paper) | adaptive |\n|---|---|---|\n";
        for (const auto& r : rows) { t += md_row({r[0], r[1], r[2]}); }
    } else {
        t += fmt::format("{:<78} | {:>22} | {:>22}\n", "Fixed vs adaptive, same flights", "fixed",
                         "adaptive");
        for (const auto& r : rows) {
            t += fmt::format("{:<78} | {:>22} | {:>22}\n", r[0], r[1], r[2]);
        }
    }
    return t;
}

int cmd_explore(const Common& c, const ExploreOptions& e) {
    if (!e.sensors.empty()) {
        batdeck_sim::SensorsRun run{
            c,          e.flights, e.detector,      e.hover,      e.hover_view, e.max_time_s,
            e.pictures, e.sensors, e.memory_hold_s, e.side_stop_m};
        const int rc = batdeck_sim::explore_sensors(run);
        if (rc == 0) { write_report(c.out); }
        return rc;
    }
    const Scene scene = load_flyable(c);
    ensure_dir(c.out);
    std::vector<Series> all;
    if (e.sensor == "us" || e.sensor == "both") {
        if (e.detector == "fixed" || e.detector == "both") {
            all.push_back({SensorKind::ultrasound, Detector::fixed});
        }
        if (e.detector == "adaptive" || e.detector == "both") {
            all.push_back({SensorKind::ultrasound, Detector::adaptive});
        }
    }
    if (e.sensor == "tof" || e.sensor == "both") { all.push_back({SensorKind::tof}); }
    // results.csv: the six columns of Table I for the fixed (paper's) detector and the ToF;
    // results-adaptive.csv: the same for the adaptive detector's flights; detections.csv: how
    // each ultrasound flight's detections scored against the scene's echoes
    const std::string header = "flight,sensor,time_s,distance_m,end,cause,configuration\n";
    std::string csv = header;
    std::string csv_adaptive = header;
    std::string detections = "flight,sensor,detector,measurements,detections,phantoms,"
                             "noise_alarms,free_measurements,free_alarms,near_measurements,"
                             "near_missed\n";
    std::string md = "## Random exploration (paper: Table I and \"Comparison to VL53L1\")\n\n";
    const FlightOptions hover_options = flight_options(Series{}, c, e, 0);
    const std::size_t hover = hover_options.hover_count();
    md += fmt::format(
        "Every flight starts with a {}-measurement hover ({:.2f} s, controller off) {}, "
        "then explores; the fixed and the adaptive detector and the ToF fly the same seeds "
        "from the same start poses with the same batteries.\n\n",
        hover,
        1e-3 * static_cast<double>(hover_options.measurement.period_ms) *
            static_cast<double>(hover),
        e.hover_view == "scene" ? "at its start pose, looking into the room"
                                : "at its start pose while the ultrasound looks at free space "
                                  "(the adaptive detector's calibration)");
    std::map<std::string, Summary> sums;
    std::map<std::string, std::vector<FlightResult>> flown;
    std::string path_files;
    const auto t0 = std::chrono::steady_clock::now();
    for (const Series& series : all) {
        const std::vector<FlightResult> rs = run_flights(scene, series, c, e);
        const Summary s = summarize(rs);
        sums[series.tag()] = s;
        for (std::size_t i = 0; i < rs.size(); ++i) {
            const auto& r = rs[i];
            const auto& t = r.truth;
            std::string& out = series.detector == Detector::adaptive ? csv_adaptive : csv;
            out += fmt::format("{},{},{:.2f},{:.2f},{},{},{}\n", i + 1, to_string(series.kind),
                               r.time_s, r.distance_m,
                               r.crashed ? "crash" : (r.cause == "battery" ? "battery" : "time"),
                               csv_field(r.crashed ? r.cause : ""),
                               series.ultrasound() ? "us-front" : "tof-front");
            if (series.kind == SensorKind::ultrasound) {
                detections +=
                    fmt::format("{},{},{},{},{},{},{},{},{},{},{}\n", i + 1, to_string(series.kind),
                                series.detector_name(), r.measurements, r.detections, t.phantoms,
                                t.noise_alarms, t.free, t.free_alarms, t.near, t.near_missed);
            }
        }
        fmt::print("{}\n", table(series, rs, s, scene.name, c.seed, false));
        md += table(series, rs, s, scene.name, c.seed, true) + "\n";
        // the flown paths as numbers, beside the pictures
        std::string paths;
        for (std::size_t i = 0; i < rs.size(); ++i) { paths += path_csv(rs[i], i + 1, i == 0); }
        write_text(fs::path(c.out) / fmt::format("paths-{}.csv", series.tag()), paths);
        path_files += fmt::format(", paths-{}.csv", series.tag());
        if (e.pictures) {
            std::vector<const FlightResult*> ptrs;
            for (const auto& r : rs) { ptrs.push_back(&r); }
            const std::string name = fmt::format("paths-{}.png", series.tag());
            batdeck_sim::draw_paths(
                scene, ptrs,
                fmt::format("{}: {} flights in the {}", series.title(), rs.size(), scene.name),
                (fs::path(c.out) / name).string());
            ensure_dir((fs::path(c.out) / "flights").string());
            std::string links;
            for (std::size_t i = 0; i < rs.size(); ++i) {
                const std::string one = fmt::format("flights/{}-{:02}.png", series.tag(), i + 1);
                write_text(fs::path(c.out) /
                               fmt::format("flights/{}-{:02}.csv", series.tag(), i + 1),
                           path_csv(rs[i], 0, true));
                batdeck_sim::draw_paths(scene, {&rs[i]},
                                        fmt::format("{}, flight {}: {:.0f} s, {:.1f} m, {}",
                                                    series.title(), i + 1, rs[i].time_s,
                                                    rs[i].distance_m, end_of(rs[i])),
                                        (fs::path(c.out) / one).string());
                links += fmt::format("{}[{}]({})", i == 0 ? "" : " \u00B7 ", i + 1, one);
            }
            md += fmt::format("![{} paths]({})\n\nEach flight: {} (the paths as numbers: "
                              "paths-{}.csv, flights/{}-NN.csv)\n\n",
                              series.tag(), name, links, series.tag(), series.tag());
        }
        flown[series.tag()] = rs;
    }
    if (sums.count("us") && sums.count("us-adaptive")) {
        md += "### Fixed vs adaptive detector on the same flights\n\n"
              "The same seeds, so every pair of flights starts from the same pose with the same "
              "battery, motor-noise draws and exploration draws; they part once the detectors "
              "report differently. The detections after the hover are scored against the echoes "
              "the scene really returned (the truth of a measurement: its nearest echo of at "
              "least twice the motor noise's mean, 6 dB above the floor; a detection within "
              "0.15 m of it is right, one closer than it by more is a phantom; a noise alarm is "
              "closer than "
              "every echo of at least the floor's mean, so no echo can explain it). The adaptive "
              "detector also reports real echoes weaker than the truth level, which count as "
              "phantoms or as detections with no real echo in range.\n\n";
        md += detector_comparison(flown["us"], flown["us-adaptive"], sums["us"],
                                  sums["us-adaptive"], true) +
              "\n";
        fmt::print("{}\n", detector_comparison(flown["us"], flown["us-adaptive"], sums["us"],
                                               sums["us-adaptive"], false));
    }
    const std::string us_tag = sums.count("us") ? "us" : "us-adaptive";
    if (sums.count(us_tag) && sums.count("tof")) {
        const Summary& u = sums[us_tag];
        const Summary& t = sums["tof"];
        const double ratio =
            t.distance_until_crash > 0.0 ? u.distance_until_crash / t.distance_until_crash : 0.0;
        const auto glass = t.categories.count("glass") ? t.categories.at("glass") : 0;
        std::size_t soft_table = 0;
        for (const char* k : {"soft", "under table"}) {
            soft_table += u.categories.count(k) ? u.categories.at(k) : 0;
        }
        const std::string line = fmt::format(
            "Distance until crash: ultrasound{} {:.1f} m, laser ToF {:.1f} m ({:.1f}x). ToF "
            "crashes on glass: {} of {}. Ultrasound crashes on soft or under-table obstacles: {} "
            "of {}.",
            us_tag == "us" ? "" : " (adaptive)", u.distance_until_crash, t.distance_until_crash,
            ratio, glass, t.crashes, soft_table, u.crashes);
        fmt::print("{}\n", line);
        md += "**" + line + "**\n\n";
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    fmt::print(stderr, "explore: {:.1f} s wall clock\n", wall);
    write_text(fs::path(c.out) / "results.csv", csv);
    std::string written = "results.csv" + path_files;
    if (sums.count("us-adaptive")) {
        write_text(fs::path(c.out) / "results-adaptive.csv", csv_adaptive);
        written += ", results-adaptive.csv";
    }
    if (sums.count("us") || sums.count("us-adaptive")) {
        write_text(fs::path(c.out) / "detections.csv", detections);
        written += ", detections.csv";
    }
    write_text(fs::path(c.out) / "explore.md", md);
    write_report(c.out);
    fmt::print(stderr, "wrote {} and report.md in {}\n", written, c.out);
    return 0;
}

// ------------------------------------------------------------------------------------------
// characterize, noise, compare
// ------------------------------------------------------------------------------------------
// A study's options with the command line's seed and f_op, its output folder created.
template <class Options>
Options study_options(const Common& c) {
    ensure_dir(c.out);
    Options o;
    o.seed = c.seed;
    o.sensor.f_op_hz = c.fop_hz;
    return o;
}

// Writes a study's OUT/NAME.csv, OUT/NAME.md and the report that gathers every NAME.md.
void write_study(const Common& c, const std::string& name, const std::string& csv,
                 const std::string& md) {
    write_text(fs::path(c.out) / (name + ".csv"), csv);
    write_text(fs::path(c.out) / (name + ".md"), md);
    write_report(c.out);
}

int cmd_characterize(const Common& c, std::size_t measurements) {
    auto o = study_options<batdeck::sim::CharacterizeOptions>(c);
    o.measurements = measurements;
    const batdeck::sim::EchoModel model(o.sensor, Scene{}.air);
    const batdeck::SampleGeometry g = model.geometry();
    std::vector<batdeck::sim::CharacterizationSeries> all;
    // run the four series in parallel
    const std::pair<double, const char*> cases[] = {
        {90.0, "concrete"}, {90.0, "glass"}, {45.0, "concrete"}, {45.0, "glass"}};
    all.resize(4);
    std::vector<std::thread> pool;
    std::atomic<std::size_t> next{0};
    const unsigned jobs = c.jobs > 0 ? c.jobs : std::max(1U, std::thread::hardware_concurrency());
    for (unsigned t = 0; t < std::min(4U, jobs); ++t) {
        pool.emplace_back([&]() {
            for (std::size_t i = next++; i < 4; i = next++) {
                all[i] = batdeck::sim::characterize(cases[i].first, cases[i].second, o);
            }
        });
    }
    for (auto& t : pool) { t.join(); }

    std::string csv = "angle_deg,material,distance_m,sample,range_m,mean,min,max\n";
    std::string md = "## Sensor characterisation (paper: Figs. charac_90deg, charac_45deg, "
                     "charac_90deg_glass)\n\n"
                     "A wall at 0.5..4 m along the sensor's axis, the sensor at 90\u00B0 or "
                     "45\u00B0 to it, hovering at 0.7 m with the hover's jitter; 100 "
                     "measurements per distance through the reference pipeline (K_s = 3). A "
                     "detection counts when the first peak lies within 10 cm of the wall's "
                     "closest point (at 45\u00B0: d cos 45\u00B0, not d).\n\n";
    md += "| distance along the axis | 90\u00B0 concrete | 90\u00B0 glass | 45\u00B0 concrete "
          "(closest point) | 45\u00B0 glass (closest point) |\n|---|---|---|---|---|\n";
    fmt::print("Characterisation: detections at the wall's closest point (of {} measurements), "
               "mean first-peak distance\n",
               measurements);
    fmt::print("{:>6} | {:>18} | {:>18} | {:>18} | {:>18}\n", "d [m]", "90 concrete", "90 glass",
               "45 concrete", "45 glass");
    for (std::size_t di = 0; di < o.distances.size(); ++di) {
        std::string line = fmt::format("{:>6.1f}", o.distances[di]);
        std::string mdl = fmt::format("| {:.1f} m |", o.distances[di]);
        for (const auto& s : all) {
            const auto& p = s.points[di];
            // "—": no first peak at all, so no mean distance
            const std::string cell =
                p.any_target > 0 ? fmt::format("{:>3}/{} ({:.2f} m)", p.detected, p.measurements,
                                               p.mean_detected_m)
                                 : fmt::format("{:>3}/{} (\u2014)", p.detected, p.measurements);
            line += " | " + fmt::format("{:>18}", cell);
            mdl += fmt::format(" {}/{} at {:.2f} m |", p.detected, p.measurements, p.closest_m);
        }
        fmt::print("{}\n", line);
        md += mdl + "\n";
    }
    md += "\n";
    for (const auto& s : all) {
        const std::string name = fmt::format("characterize-{:.0f}-{}.png", s.angle_deg, s.material);
        batdeck_sim::draw_characterization(s, static_cast<double>(g.metres_per_sample()),
                                           static_cast<double>(g.delay_samples()),
                                           (fs::path(c.out) / name).string());
        md += fmt::format("![{:.0f} deg {}]({})\n\n", s.angle_deg, s.material, name);
        for (const auto& p : s.points) {
            for (std::size_t k = 0; k < p.mean.size(); ++k) {
                csv += fmt::format("{:.0f},{},{:.1f},{},{:.4f},{:.1f},{:.1f},{:.1f}\n", s.angle_deg,
                                   s.material, p.distance_m, k,
                                   static_cast<double>(g.distance_m(static_cast<float>(k))),
                                   p.mean[k], p.min[k], p.max[k]);
            }
        }
    }
    write_study(c, "characterize", csv, md);
    fmt::print(stderr, "wrote {}/characterize.csv, characterize-*.png, report.md\n", c.out);
    return 0;
}

int cmd_noise(const Common& c, std::size_t measurements) {
    auto o = study_options<batdeck::sim::NoiseOptions>(c);
    o.measurements = measurements;
    const auto stats = batdeck::sim::noise_study(o);
    std::string csv = "ks,kf,mean,median,std,p99,max\n";
    std::string md = "## Motor noise (paper: Fig. motor_var)\n\nReceive only (nothing "
                     "transmitted) while hovering, samples 20..339 of " +
                     std::to_string(measurements) +
                     " measurements, through the runtime pipeline with each filter.\n\n"
                     "| K_s | K_f | mean | median | std | std vs unfiltered | 99th pct. | max |\n"
                     "|---|---|---|---|---|---|---|---|\n";
    fmt::print("Motor noise, receive only ({} measurements):\n", measurements);
    fmt::print("{:>4} {:>4} {:>8} {:>8} {:>8} {:>10} {:>8} {:>8}\n", "K_s", "K_f", "mean", "median",
               "std", "std/base", "p99", "max");
    const double base = stats.empty() ? 1.0 : stats.front().std;
    for (const auto& s : stats) {
        fmt::print("{:>4} {:>4} {:>8.0f} {:>8.0f} {:>8.0f} {:>9.0f}% {:>8.0f} {:>8.0f}\n", s.ks,
                   s.kf, s.mean, s.median, s.std, 100.0 * s.std / base, s.p99, s.max);
        csv += fmt::format("{},{},{:.1f},{:.1f},{:.1f},{:.1f},{:.1f}\n", s.ks, s.kf, s.mean,
                           s.median, s.std, s.p99, s.max);
        md += fmt::format("| {} | {} | {:.0f} | {:.0f} | {:.0f} | {:.0f} % | {:.0f} | {:.0f} |\n",
                          s.ks, s.kf, s.mean, s.median, s.std, 100.0 * s.std / base, s.p99, s.max);
    }
    md += "\n![noise vs filter](noise.png)\n\n";
    batdeck_sim::draw_noise(stats, (fs::path(c.out) / "noise.png").string());
    write_study(c, "noise", csv, md);
    fmt::print(stderr, "wrote {}/noise.csv, noise.png, report.md\n", c.out);
    return 0;
}

int cmd_compare(const Common& c) {
    const auto o = study_options<batdeck::sim::SweepOptions>(c);
    const Scene scene = batdeck::sim::comparison_row_scene();
    const auto frames = batdeck::sim::sweep(scene, o);
    const batdeck::sim::EchoModel model(o.sensor, scene.air);
    const batdeck::SampleGeometry g = model.geometry();
    std::string csv = "t_s,x_m,us_m,tof_m\n";
    std::size_t us_hits = 0;
    std::size_t tof_hits = 0;
    for (const auto& f : frames) {
        csv += fmt::format("{:.3f},{:.4f},{},{}\n", f.t_s, f.x,
                           f.us_m >= 0 ? fmt::format("{:.3f}", f.us_m) : "",
                           f.tof_m >= 0 ? fmt::format("{:.3f}", f.tof_m) : "");
        us_hits += f.us_m >= 0.0 && f.us_m < 1.3 ? 1U : 0U;
        tof_hits += f.tof_m >= 0.0 && f.tof_m < 1.3 ? 1U : 0U;
    }
    batdeck_sim::draw_rti(frames, scene, static_cast<double>(g.range_m(340)) - 0.05,
                          static_cast<double>(g.metres_per_sample()),
                          static_cast<double>(g.delay_samples()),
                          (fs::path(c.out) / "rti.png").string());
    const std::string md = fmt::format(
        "## Ultrasound vs laser ToF along a row of objects (paper: Fig. comp)\n\nThe drone "
        "flies sideways at 0.1 m/s, facing a row 1 m ahead (wall, glass door, soft chair, "
        "cupboard, cloth rack, bicycle). Background: the ultrasound's filtered echoes; white: "
        "its first peak; red: the VL53L1's distance. An obstacle at the row (< 1.3 m) was "
        "reported in {} of {} ultrasound measurements and {} of {} ToF measurements.\n\n"
        "![range-time intensity](rti.png)\n\n",
        us_hits, frames.size(), tof_hits, frames.size());
    fmt::print("compare: {} measurements; an obstacle at the row seen by the ultrasound in {}, "
               "by the ToF in {}\n",
               frames.size(), us_hits, tof_hits);
    write_study(c, "compare", csv, md);
    return 0;
}

// ------------------------------------------------------------------------------------------
// record, scene
// ------------------------------------------------------------------------------------------
int cmd_record(const Common& c, double seconds, const std::string& log_path,
               const std::string& detector) {
    const Scene scene = load_flyable(c);
    const std::string path =
        log_path.empty() ? (fs::path(c.out) / "flight.log").string() : log_path;
    if (log_path.empty()) { ensure_dir(c.out); }
    FlightOptions o;
    o.sensor = SensorKind::ultrasound;
    o.seed = batdeck::sim::mix_seed(c.seed, 0);
    o.max_time_s = seconds;
    o.ultrasound.f_op_hz = c.fop_hz;
    o.detector = detector == "adaptive" ? Detector::adaptive : Detector::fixed;
    batdeck::host::LogHeader h;
    h.f_op_hz = c.fop_hz;
    h.odr = o.measurement.odr;
    h.samples = o.measurement.samples;
    h.period_s = static_cast<double>(o.measurement.period_ms) * 1e-3;
    h.kind = batdeck::host::SampleKind::iq;
    h.truth = true;  // version 2: every row with its ground truth (issue 14)
    h.extra = {{"source", "batdeck-sim"},
               {"scene", scene.name},
               {"seed", std::to_string(c.seed)},
               {"detector", to_string(o.detector)}};
    ensure_parent(path);  // --log d/x.log with no d yet
    std::ofstream out(path, std::ios::binary);
    if (!out) { throw std::runtime_error(path + ": cannot open for writing"); }
    batdeck::host::BatdeckLogWriter writer(out, h);
    std::size_t rows = 0;
    batdeck::host::WriteStatus status = batdeck::host::WriteStatus::ok;
    const FlightResult r =
        batdeck::sim::fly(scene, o, [&](const batdeck::sim::MeasurementRecord& m) {
            if (status != batdeck::host::WriteStatus::ok) { return; }
            batdeck::host::LogTruth truth;
            if (std::isfinite(m.truth_distance_m)) {
                truth.echo_present = true;
                truth.distance_m = std::round(m.truth_distance_m * 1e4) / 1e4;
                auto [obstacle, material] = scene.names_of(m.truth_obstacle);
                truth.obstacle = std::move(obstacle);
                truth.material = std::move(material);
            }
            status = writer.write(m.t_s, m.iq, truth);
            ++rows;
        });
    if (status != batdeck::host::WriteStatus::ok || !writer.flush()) {
        throw std::runtime_error(path + ": " + batdeck::host::to_string(status));
    }
    fmt::print(stderr,
               "record: {} measurements over {:.1f} s ({}), {:.1f} m flown -> {}\n"
               "replay it with: batdeck-replay {}\n",
               rows, r.time_s, r.crashed ? "ended by a crash: " + r.cause : "no crash",
               r.distance_m, path, path);
    return 0;
}

// record --profile real: amplitude frames of the real-sensor profile (issue 11) with their
// ground truth (issue 14): a version-2 batdeck log, or an amplitude CSV plus FILE.truth.csv.
struct RealRecordOptions {
    std::string preset = "circular-2m";
    double floor_lsb = -1.0;      // generic only
    double echo_to_floor = -1.0;  // generic only
    double wall_m = -1.0;         // -1: the preset's reference distance
    double angle_deg = 0.0;
    std::string material = "concrete";
    double rate_hz = 4.8;
    std::size_t frames = 100;
    double slow_correlation = -1.0;  // -1: the preset's
    bool flight = false;
    std::string format = "log";
    std::string csv_path;
};

batdeck::sim::RealSensorProfile real_profile(const RealRecordOptions& r) {
    using batdeck::sim::RealSensorProfile;
    RealSensorProfile p;
    if (r.preset == "generic") {
        p = RealSensorProfile::generic(
            static_cast<float>(r.floor_lsb < 0.0 ? 4500.0 : r.floor_lsb),
            static_cast<float>(r.echo_to_floor < 0.0 ? 2.5 : r.echo_to_floor));
    } else {
        if (r.floor_lsb >= 0.0 || r.echo_to_floor >= 0.0) {
            throw std::runtime_error("--floor and --echo-to-floor need --preset generic (the "
                                     "preset '" +
                                     r.preset + "' is a row of the table)");
        }
        if (r.preset == "circular-2m") { p = RealSensorProfile::circular_horn_2m(); }
        if (r.preset == "circular-2.5m") { p = RealSensorProfile::circular_horn_2_5m(); }
        if (r.preset == "horizontal-2m") { p = RealSensorProfile::horizontal_horn_2m(); }
        if (r.preset == "horizontal-2.5m") { p = RealSensorProfile::horizontal_horn_2_5m(); }
    }
    p.frame_rate_hz = static_cast<float>(r.rate_hz);
    if (r.slow_correlation >= 0.0) { p.slow_correlation = r.slow_correlation; }
    return p;
}

batdeck::host::LogTruth log_truth(const batdeck::sim::RealFrameTruth& t) {
    batdeck::host::LogTruth l;
    l.echo_present = t.echo_present;
    if (std::isfinite(t.distance_m)) {
        l.distance_m = std::round(static_cast<double>(t.distance_m) * 1e4) / 1e4;
        l.peak_index = t.peak_index;
        l.first_index = t.first_index;
        l.last_index = t.last_index;
    }
    l.obstacle = t.obstacle;
    l.material = t.material;
    return l;
}

int cmd_record_real(const Common& c, const RealRecordOptions& r, const std::string& log_path) {
    using batdeck::sim::RealFrameTruth;
    const batdeck::sim::RealSensorProfile profile = real_profile(r);
    if (const std::string why = profile.problem(); !why.empty()) {
        throw std::runtime_error("real-sensor profile: " + why);
    }
    const bool amp = r.format == "amp";
    const std::string default_name = r.flight ? "real-flight" : "real-stand";
    std::string path = amp ? r.csv_path : log_path;
    if (path.empty()) {
        ensure_dir(c.out);
        path = (fs::path(c.out) / (default_name + (amp ? ".csv" : ".log"))).string();
    }
    ensure_parent(path);  // --log d/x.log with no d yet
    std::ofstream out(path, std::ios::binary);
    if (!out) { throw std::runtime_error(path + ": cannot open for writing"); }
    std::ofstream truth_out;
    const std::string truth_path =
        amp ? fs::path(path).replace_extension(".truth.csv").string() : std::string();
    if (amp) {
        truth_out.open(truth_path, std::ios::binary);
        if (!truth_out) { throw std::runtime_error(truth_path + ": cannot open for writing"); }
        (void)batdeck::host::write_truth_csv_header(truth_out);
    }
    batdeck::host::LogHeader h;
    h.f_op_hz = profile.f_op_hz;
    h.odr = profile.odr;
    h.samples = profile.samples;
    h.period_s = 1.0 / r.rate_hz;
    h.kind = batdeck::host::SampleKind::amplitude;
    h.truth = true;
    h.extra = {{"source", "batdeck-sim"},
               {"profile", "real"},
               {"preset", profile.name},
               {"floor_lsb", fmt::format("{:.0f}", profile.floor_lsb)},
               {"seed", std::to_string(c.seed)}};
    std::optional<batdeck::host::BatdeckLogWriter> writer;
    if (!amp) { writer.emplace(out, h); }

    std::vector<std::uint16_t> frame(profile.samples);
    std::size_t written = 0;
    std::size_t present = 0;
    const auto emit = [&](const RealFrameTruth& t) {
        const double t_s = static_cast<double>(t.timestamp_us) * 1e-6;
        if (amp) {
            if (!batdeck::host::write_amplitude_csv_row(out, frame)) {
                throw std::runtime_error(path + ": write failed");
            }
            batdeck::host::TruthCsvRow row;
            row.frame = t.frame;
            row.t_s = t_s;
            row.truth = log_truth(t);
            row.peak_lsb = static_cast<double>(t.peak_lsb);
            row.saturated = t.saturated;
            if (const std::string why = batdeck::host::truth_csv_row_problem(row); !why.empty()) {
                throw std::runtime_error(truth_path + ": frame " + std::to_string(t.frame) + ": " +
                                         why);
            }
            if (!batdeck::host::write_truth_csv_row(truth_out, row)) {
                throw std::runtime_error(truth_path + ": write failed");
            }
        } else {
            const auto s = writer->write(t_s, std::span<const std::uint16_t>(frame), log_truth(t));
            if (s != batdeck::host::WriteStatus::ok) {
                throw std::runtime_error(path + ": " + batdeck::host::to_string(s));
            }
        }
        ++written;
        if (t.echo_present) { ++present; }
    };
    std::string what;
    if (r.flight) {
        const Scene scene = load_flyable(c);
        FlightOptions o;
        o.sensor = SensorKind::ultrasound;
        o.seed = batdeck::sim::mix_seed(c.seed, 0);
        o.ultrasound.f_op_hz = profile.f_op_hz;
        const auto poses = batdeck::sim::flight_poses(scene, o, r.rate_hz, r.frames);
        batdeck::sim::RealFlightRecorder rec(profile, scene, batdeck::sim::mix_seed(c.seed, 7));
        for (const auto& pose : poses) { emit(rec.next(frame, pose)); }
        what = fmt::format("a flight in {}", scene.name);
    } else {
        batdeck::sim::StandScene stand;
        stand.wall_distance_m =
            static_cast<float>(r.wall_m < 0.0 ? profile.reference_distance_m : r.wall_m);
        stand.angle_deg = static_cast<float>(r.angle_deg);
        stand.wall = r.material == "glass" ? batdeck::sim::WallMaterial::glass
                                           : batdeck::sim::WallMaterial::concrete;
        if (const std::string why = stand.problem(); !why.empty()) {
            throw std::runtime_error("stand scene: " + why);
        }
        batdeck::sim::RealSensorStream stream(profile, stand, c.seed);
        for (std::size_t n = 0; n < r.frames; ++n) { emit(stream.next(frame)); }
        what = fmt::format("{} wall at {:.2f} m, {:.0f} deg", r.material, stand.wall_distance_m,
                           stand.angle_deg);
    }
    out.flush();
    if (!out || (writer && !writer->flush())) { throw std::runtime_error(path + ": write failed"); }
    if (amp) {
        truth_out.flush();
        if (!truth_out) { throw std::runtime_error(truth_path + ": write failed"); }
    }
    fmt::print(stderr,
               "record: real-sensor profile {} (floor {:.0f} LSB), {}, {} frames at {:.1f} Hz, "
               "echo present in {} -> {}{}\n"
               "replay it with: batdeck-replay {}{}\n",
               profile.name, profile.floor_lsb, what, written, r.rate_hz, present, path,
               amp ? " (truth: " + truth_path + ")" : std::string(),
               amp ? "--format amp --samples " + std::to_string(profile.samples) + " " : "", path);
    return 0;
}

int cmd_scene(const Common& c, const std::string& write, const std::string& png) {
    const Scene scene = load(c);
    if (!write.empty()) {
        write_text(write, batdeck::sim::scene_to_json(scene).dump(2) + "\n");
        fmt::print(stderr, "wrote {} ({} obstacles)\n", write, scene.obstacles.size());
    }
    if (!png.empty()) {
        ensure_parent(png);
        if (!batdeck_sim::draw_paths(scene, {}, scene.name, png)) {
            throw std::runtime_error(png + ": cannot write the picture");
        }
        fmt::print(stderr, "wrote {}\n", png);
    }
    if (write.empty() && png.empty()) {
        fmt::print("{}: {} obstacles, {} corners, area {:.1f} x {:.1f} m, flight height {:.2f} m\n",
                   scene.name, scene.obstacles.size(), scene.corners.size(),
                   scene.area_max.x() - scene.area_min.x(), scene.area_max.y() - scene.area_min.y(),
                   scene.flight_height_m);
    }
    return 0;
}

// An option checked against [lo, hi], its default shown by --help.
template <class T, class Bound>
CLI::Option* add_ranged(CLI::App* app, const std::string& name, T& value, const std::string& help,
                        Bound lo, Bound hi) {
    return app->add_option(name, value, help)
        ->check(tools_cli::finite_range(lo, hi))
        ->capture_default_str();
}

// An option that takes one of `choices`, its default shown by --help.
CLI::Option* add_choice(CLI::App* app, const std::string& name, std::string& value,
                        const std::string& help, const std::vector<std::string>& choices) {
    return app->add_option(name, value, help)->check(CLI::IsMember(choices))->capture_default_str();
}

// The first of `options` given on `app`'s command line, or nullptr.
const char* first_given(const CLI::App& app, std::initializer_list<const char*> options) {
    for (const char* o : options) {
        if (app.count(o) > 0) { return o; }
    }
    return nullptr;
}

// An option that would change nothing (or run other than asked) is refused: exit code 2.
int refusal(const char* subcommand, const std::string& why) {
    fmt::print(stderr, "batdeck-sim: {}: {}\n", subcommand, why);
    return 2;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"batdeck-sim: ultrasonic echo and flight simulator of the BatDeck paper "
                 "(ICU-30201 vs VL53L1 on a Crazyflie 2.1)"};
    app.set_version_flag("--version", "batdeck-sim " BATDECK_VERSION_STRING);
    // at most one subcommand; none is refused after parsing, so that --version needs none
    app.require_subcommand(0, 1);
    Common c;
    const auto common = [&c](CLI::App* s, bool scene) {
        s->add_option("--out", c.out, "output folder")->capture_default_str();
        s->add_option("--seed", c.seed, "random seed (a seed repeats a run exactly)")
            ->check(tools_cli::non_negative())
            ->capture_default_str();
        s->add_option("--jobs", c.jobs, "threads (0: every core)")
            ->check(tools_cli::non_negative())
            ->capture_default_str();
        add_ranged(s, "--fop-hz", c.fop_hz, "the simulated sensor's operating frequency f_op",
                   40000.0, 60000.0);
        if (scene) {
            s->add_option("--scene", c.scene_file,
                          "scene file (JSON); default: the built-in office");
        }
    };

    ExploreOptions e;
    CLI::App* explore = app.add_subcommand("explore", "random-exploration flights (Table I)");
    common(explore, true);
    add_ranged(explore, "--flights", e.flights, "number of flights", 1, 100000);
    explore
        ->add_option("--sensors", e.sensors,
                     "sensor configurations to compare on the same seeds: us-front, tof-front, "
                     "multiranger, us-front+multiranger, us-x4, us-x2, us-x2+tof, or a list "
                     "us@0,tof@90; a suffix :groups (default), :rr, :pc (pitch-catch: each "
                     "sensor also listens to its partner's pings, fused at the pair's "
                     "bisector) or :all picks the firing schedule (replaces --sensor)")
        ->expected(1, -1);
    add_ranged(explore, "--memory-hold", e.memory_hold_s,
               "with --sensors: how long the obstacle picture remembers an obstacle, s "
               "(-1: 1.5 with several sensors, 0 with one; 0: no memory)",
               -1.0, 10.0);
    add_ranged(explore, "--side-stop", e.side_stop_m,
               "with --sensors: a side obstacle closer than this, m, counts as ahead (-1: "
               "the controller's 0.45; 0: off)",
               -1.0, 5.0);
    add_choice(explore, "--sensor", e.sensor, "us, tof or both", {"us", "tof", "both"});
    add_choice(explore, "--detector", e.detector,
               "ultrasound detector: fixed (the paper's reference_pipeline), adaptive "
               "(adaptive_pipeline) or both (the same flights with each)",
               {"fixed", "adaptive", "both"});
    add_ranged(explore, "--hover", e.hover,
               fmt::format("start-up hover, measurements (-1: the adaptive detector's "
                           "calibration, {}; 0: none)",
                           FlightOptions{}.hover_count()),
               -1, 100000);
    add_choice(explore, "--hover-view", e.hover_view,
               "what the ultrasound sees while hovering: free (space) or scene", {"free", "scene"});
    add_ranged(explore, "--max-time", e.max_time_s, "safety stop per flight, seconds", 1.0,
               36000.0);
    bool no_pictures = false;
    explore->add_flag("--no-pictures", no_pictures, "skip the path pictures");

    std::size_t char_n = 100;
    CLI::App* characterize =
        app.add_subcommand("characterize", "wall at 0.5..4 m, 90/45 deg, concrete/glass");
    common(characterize, false);
    add_ranged(characterize, "--measurements", char_n, "measurements per distance", std::size_t{1},
               std::size_t{100000});

    std::size_t noise_n = 500;
    CLI::App* noise = app.add_subcommand("noise", "receive-only motor noise vs K_s and K_f");
    common(noise, false);
    add_ranged(noise, "--measurements", noise_n, "measurements", std::size_t{20},
               std::size_t{100000});

    CLI::App* compare =
        app.add_subcommand("compare", "ultrasound vs ToF along a row of objects (RTI)");
    common(compare, false);

    double seconds = 20.0;
    std::string log_path;
    CLI::App* record = app.add_subcommand("record", "write a batdeck log of a simulated flight");
    common(record, true);
    add_ranged(record, "--seconds", seconds, "flight time to record", 0.1, 3600.0);
    record->add_option("--log", log_path, "log file (default: OUT/flight.log)");
    std::string record_detector = "fixed";
    add_choice(record, "--detector", record_detector,
               fmt::format("the detector that flies the recorded flight (the log "
                           "starts with the {}-measurement calibration hover either way)",
                           FlightOptions{}.hover_count()),
               {"fixed", "adaptive"});

    std::string record_profile = "sim";
    add_choice(record, "--profile", record_profile,
               "sim: a simulated flight's I/Q (the model of the paper); real: amplitude "
               "frames of the real-sensor profile (SPEC 'Real sensors'), with ground truth",
               {"sim", "real"});
    RealRecordOptions real;
    add_choice(record, "--preset", real.preset,
               "real: a row of the table (circular-2m, circular-2.5m, horizontal-2m, "
               "horizontal-2.5m) or generic (--floor, --echo-to-floor)",
               {"circular-2m", "circular-2.5m", "horizontal-2m", "horizontal-2.5m", "generic"});
    record->add_option("--floor", real.floor_lsb, "real, generic: noise floor median, LSB (4500)")
        ->check(tools_cli::finite_range(500.0, 30000.0));
    record
        ->add_option("--echo-to-floor", real.echo_to_floor,
                     "real, generic: median raw echo peak / floor at 2 m (2.5)")
        ->check(tools_cli::finite_range(0.0, 14.0));
    record
        ->add_option("--wall", real.wall_m,
                     "real: wall distance along the axis, m (default: the preset's, 2 or 2.5)")
        ->check(tools_cli::finite_range(0.3, 4.5));
    add_ranged(record, "--angle", real.angle_deg, "real: wall angle, deg (0: facing)", 0.0, 60.0);
    add_choice(record, "--material", real.material, "real: wall material", {"concrete", "glass"});
    add_ranged(record, "--rate", real.rate_hz, "real: frame rate, Hz", 1.0, 33.0);
    add_ranged(record, "--frames", real.frames, "real: frames (a flight may end sooner)",
               std::size_t{1}, std::size_t{1000000});
    record
        ->add_option("--slow-corr", real.slow_correlation,
                     "real: slow-time lag-1 correlation of the noise (default: the preset's, "
                     "0.05; the table also has 0.3-0.5)")
        ->check(tools_cli::finite_range(0.0, 0.95));
    record->add_flag("--flight", real.flight,
                     "real: a flight through the scene (--scene, default the office) instead of "
                     "the sensor on a stand");
    add_choice(record, "--format", real.format,
               "real: log (a batdeck log with truth) or amp (an amplitude CSV and "
               "FILE.truth.csv)",
               {"log", "amp"});
    record->add_option("--csv", real.csv_path, "real, --format amp: the CSV file");

    std::string write_json;
    std::string png;
    CLI::App* scene = app.add_subcommand("scene", "show, write (JSON) or draw a scene");
    common(scene, true);
    scene->add_option("--write", write_json, "write the scene as JSON");
    scene->add_option("--png", png, "draw the floor plan");

    CLI::App* report = app.add_subcommand("report", "(re)write OUT/report.md");
    report->add_option("--out", c.out, "output folder")->capture_default_str();

    CLI11_PARSE(app, argc, argv);
    if (app.get_subcommands().empty()) { return app.exit(CLI::RequiredError("A subcommand")); }
    // cairo and fontconfig keep caches for the process; free them when done
    struct Caches {
        Caches() = default;
        Caches(const Caches&) = delete;
        Caches& operator=(const Caches&) = delete;
        ~Caches() { batdeck_sim::release_picture_caches(); }
    } caches;
    try {
        if (*explore) {
            // An option that would change nothing (or fly other flights than asked): refuse it.
            const auto refuse = [](const std::string& why) { return refusal("explore", why); };
            if (!e.sensors.empty()) {
                if (explore->count("--sensor") > 0) {
                    return refuse("--sensors names the sensors; leave out --sensor");
                }
                if (e.detector == "both") {
                    return refuse("with --sensors the ultrasound sensors fly one detector: give "
                                  "--detector fixed or adaptive (one run each, same --seed: the "
                                  "same flights)");
                }
            } else {
                if (const char* o = first_given(*explore, {"--memory-hold", "--side-stop"})) {
                    return refuse(fmt::format("{} sets the obstacle picture of --sensors "
                                              "configurations; add --sensors CONFIG",
                                              o));
                }
                if (e.sensor == "tof" && explore->count("--detector") > 0) {
                    return refuse("--detector chooses the ultrasound detector; --sensor tof flies "
                                  "the laser ToF only");
                }
            }
            e.pictures = !no_pictures;
            return cmd_explore(c, e);
        }
        if (*characterize) { return cmd_characterize(c, char_n); }
        if (*noise) { return cmd_noise(c, noise_n); }
        if (*compare) { return cmd_compare(c); }
        if (*record) {
            // An option of the other profile or format would change nothing: refuse it.
            const bool real_profile = record_profile == "real";
            const auto refuse = [](const std::string& why) { return refusal("record", why); };
            if (real_profile) {
                if (const char* o = first_given(*record, {"--seconds", "--detector"})) {
                    return refuse(fmt::format("{} sets the simulated flight (--profile sim); "
                                              "with --profile real give --frames and --rate",
                                              o));
                }
                if (record->count("--fop-hz") > 0) {
                    return refuse("--fop-hz sets the simulated I/Q sensor (--profile sim); the "
                                  "real-sensor profile records at its table's f_op, 50 kHz");
                }
                if (real.format == "amp" && record->count("--log") > 0) {
                    return refuse("--log names a batdeck log; with --format amp give --csv FILE");
                }
                if (real.flight) {
                    if (const char* o = first_given(*record, {"--wall", "--angle", "--material"})) {
                        return refuse(fmt::format("{} sets the static stand scene; --flight "
                                                  "flies the scene (--scene FILE)",
                                                  o));
                    }
                } else if (record->count("--scene") > 0) {
                    return refuse("--scene is the room of a flight: add --flight (a stand "
                                  "recording takes --wall, --angle, --material)");
                }
                if (real.format != "amp" && record->count("--csv") > 0) {
                    return refuse("--csv writes an amplitude CSV: add --format amp (or give "
                                  "--log FILE for a batdeck log)");
                }
            } else {
                if (const char* o =
                        first_given(*record, {"--preset", "--floor", "--echo-to-floor", "--wall",
                                              "--angle", "--material", "--rate", "--frames",
                                              "--slow-corr", "--flight", "--format", "--csv"})) {
                    return refuse(fmt::format("{} sets the real-sensor profile: add "
                                              "--profile real (a simulated flight takes "
                                              "--seconds)",
                                              o));
                }
            }
            if (real_profile) { return cmd_record_real(c, real, log_path); }
            return cmd_record(c, seconds, log_path, record_detector);
        }
        if (*scene) { return cmd_scene(c, write_json, png); }
        if (*report) {
            ensure_dir(c.out);
            write_report(c.out);
            return 0;
        }
    } catch (const std::exception& ex) {
        fmt::print(stderr, "batdeck-sim: {}\n", ex.what());
        return 1;
    }
    return 0;
}

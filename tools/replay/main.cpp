// SPDX-License-Identifier: Apache-2.0
// batdeck-replay: runs a recording through the sensing loop the firmware runs (replay port ->
// pipeline -> obstacle-avoidance controller) and prints one CSV row per measurement: its
// detection, the setpoint, the frame's status (ok, why it was rejected, stale, timeout) and the
// controller's mode and the detector's (fixed; the adaptive one calibrating or adaptive).
//
//   batdeck-replay [--format auto|amp|iq|log] [--fop-hz 50000] [--odr-div 4] [--samples 340]
//                  [--ks 3] [--kf 1] [--ringdown 20] [--threshold 6000] [--period-ms 30]
//                  [--no-cic] [--refine] [--magnitude sqrtf|exact|fast] [--seed 1]
//                  [--dump FILE] [--summary-json FILE] [--plot FILE.png]
//                  [--truth FILE.truth.csv | --truth-distance M]
//                  FILE|-
//
// Defaults are the paper's reference pipeline; with them the firmware's own
// batdeck::reference_pipeline runs. A batdeck log carries f_op, ODR divider, sample count,
// period and sample kind in its header, which win over the options.

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include <batdeck/batdeck.hpp>
#include <batdeck/dsp/adaptive_pipeline.hpp>
#include <batdeck/host/dynamic_pipeline.hpp>
#include <batdeck/host/recording.hpp>
#include <batdeck/host/replay_port.hpp>
#include <batdeck/host/truth_score.hpp>
#include <batdeck/version.hpp>

#include "common/cli.hpp"
#include "replay/picture.hpp"

namespace {

using batdeck::host::RecordingFormat;

struct Options {
    std::string file;
    std::string format = "auto";
    double fop_hz = 50000.0;
    unsigned odr_div = 4;
    std::size_t samples = 340;
    std::uint32_t ks = 3;
    std::uint32_t kf = 1;
    std::size_t ringdown = 20;
    float threshold = 6000.0F;
    double period_ms = 30.0;  // of a CSV's frames without a time (fractional: 208.333 for 4.8 Hz)
    bool no_cic = false;
    bool refine = false;
    std::string magnitude = "sqrtf";
    std::uint64_t seed = 1;
    std::string detector = "fixed";
    batdeck::AdaptiveSettings adaptive{};
    std::string dump;                // filtered magnitudes and thresholds per frame (CSV)
    std::string summary_json;        // the summary as JSON
    std::string truth;               // a CSV's ground truth (default: FILE.truth.csv when present)
    double truth_distance_m = -1.0;  // a static scene's echo distance for every frame (-1: none)
    std::optional<batdeck::host::LogTruth> static_truth;  // --truth-distance's echo
    std::string plot;      // range-time image and distance against time (PNG)
    std::string csv_hint;  // what a CSV's first row suggests when it fails to parse
};

// The input: a file, or standard input ("-"), read whole so that it can be sniffed and read.
struct Input {
    std::string name;  // for messages
    std::unique_ptr<std::istringstream> text;
    [[nodiscard]] bool from_stdin() const { return text != nullptr; }
};

// What a CSV's first data line suggests when it cannot be read with the chosen format: a log
// without its header, or another separator than ','. Empty when nothing stands out.
std::string format_hint(std::istream& in, std::size_t samples) {
    std::string line;
    bool first = true;
    while (std::getline(in, line)) {
        if (first && line.rfind("# batdeck-log", 0) == 0) {
            return "the file starts with '# batdeck-log': read it with --format log";
        }
        first = false;
        const auto pos = line.find_first_not_of(" \t\r");
        if (pos == std::string::npos || line[pos] == '#') { continue; }
        const auto commas = static_cast<std::size_t>(std::count(line.begin(), line.end(), ','));
        for (const auto& [sep, name] :
             {std::pair<char, std::string_view>{';', "';'"}, {'\t', "tabs"}, {'|', "'|'"}}) {
            if (static_cast<std::size_t>(std::count(line.begin(), line.end(), sep)) > commas) {
                return fmt::format("its rows are separated by {}; batdeck reads comma-separated "
                                   "values (e.g. tr '{}' ',' < FILE)",
                                   name, sep == '\t' ? std::string("\\t") : std::string(1, sep));
            }
        }
        if (commas == 0 && line.find(' ', pos) != std::string::npos) {
            return "its rows are separated by spaces; batdeck reads comma-separated values";
        }
        const std::size_t values = commas + 1;
        if (values == samples + 1 || values == 2 * samples + 1) {
            return fmt::format("its rows hold {} values: a timestamp first? A batdeck log "
                               "(--format log) needs its '# batdeck-log 1' header",
                               values);
        }
        return {};
    }
    return {};
}

// Counts the values of the first data row; tells a log by its first line.
std::optional<RecordingFormat> sniff(std::istream& in, const std::string& path, std::size_t samples,
                                     std::string& why) {
    std::string line;
    bool first = true;
    while (std::getline(in, line)) {
        if (first && line.rfind("# batdeck-log", 0) == 0) { return RecordingFormat::batdeck_log; }
        first = false;
        const auto pos = line.find_first_not_of(" \t\r");
        if (pos == std::string::npos || line[pos] == '#') { continue; }
        std::size_t values =
            1 + static_cast<std::size_t>(std::count(line.begin(), line.end(), ','));
        const auto last = line.find_last_not_of(" \t\r");
        if (last != std::string::npos && line[last] == ',') { --values; }  // trailing comma
        if (values == samples) { return RecordingFormat::amplitude_csv; }
        if (values == 2 * samples) { return RecordingFormat::iq_csv; }
        why = fmt::format("{}: cannot tell the format: the first row holds {}, neither "
                          "{} (amp) nor {} (iq); use --format and --samples",
                          path, batdeck::host::counted(values, "value"), samples, 2 * samples);
        in.clear();
        in.seekg(0);
        if (const std::string hint = format_hint(in, samples); !hint.empty()) {
            why += "; " + hint;
        }
        return std::nullopt;
    }
    return RecordingFormat::amplitude_csv;  // no data rows: any CSV reader reads zero frames
}

struct Summary {
    std::size_t frames = 0;
    std::size_t targets = 0;
    std::size_t free = 0;
    std::map<std::string, std::size_t> rejected;
    std::vector<float> distances;
    std::vector<int> indices;  // detected sample per measurement, -1 for none
    double forward_sum = 0.0;
    double last_t_s = 0.0;
    batdeck::host::TruthScore truth;           // processed frames against their ground truth
    batdeck::host::TruthScore truth_adaptive;  // of them, the adaptive rule's (calibrated)
    std::size_t unprocessed_with_truth = 0;
    [[nodiscard]] std::size_t with_truth() const { return truth.frames + unprocessed_with_truth; }
};

// --truth-distance's echo: 13 samples wide around the distance's sample (SPEC: 9-13 at half
// height), refused (empty, with `why`) when that span does not lie inside the frame's samples.
std::optional<batdeck::host::LogTruth> static_echo(const batdeck::SampleGeometry& g,
                                                   double distance_m, std::size_t samples,
                                                   std::string& why) {
    constexpr std::size_t half = 6;
    const double at = static_cast<double>(g.index_at(static_cast<float>(distance_m)));
    const long peak = std::lround(at);
    if (peak + static_cast<long>(half) >= static_cast<long>(samples)) {
        const double largest =
            static_cast<double>(g.distance_m(static_cast<float>(samples - 1 - half)));
        why = fmt::format("--truth-distance {} m: its echo (samples {}-{}) lies beyond the "
                          "frame's {} samples; the frame covers echoes up to {:.3f} m",
                          distance_m, peak - static_cast<long>(half),
                          peak + static_cast<long>(half), samples, largest);
        return std::nullopt;
    }
    const auto p = static_cast<std::size_t>(std::max(peak, 0L));
    batdeck::host::LogTruth t;
    t.echo_present = true;
    t.distance_m = distance_m;
    t.peak_index = p;
    t.first_index = p > half ? p - half : 0;
    t.last_index = p + half;
    return t;
}

std::string fixed(double v, int digits) { return fmt::format("{:.{}f}", v, digits); }

// A figure for the JSON summary: 0.1 mm or 0.1 mm/s, as the CSV prints them.
double rounded(double v) { return std::round(v * 1e4) / 1e4; }
double rounded(float v) { return rounded(static_cast<double>(v)); }

// The status column: ok (a trusted measurement, with or without a target), why the frame was
// rejected, stale (a repeated timestamp) or the port's failure (timeout, bus_error, ...).
std::string_view status_id(const batdeck::hal::LoopStep& step) {
    using batdeck::hal::PortStatus;
    switch (step.port) {
        case PortStatus::ok: break;
        case PortStatus::timeout: return "timeout";
        case PortStatus::bus_error: return "bus_error";
        case PortStatus::wrong_length: return "wrong_length";
        case PortStatus::not_configured: return "not_configured";
        case PortStatus::end_of_data: return "end_of_data";
        case PortStatus::bad_config: return "bad_config";
    }
    if (step.stale) { return "stale"; }
    using batdeck::FrameStatus;
    switch (step.detection.status) {
        case FrameStatus::ok: return "ok";
        case FrameStatus::wrong_length: return "wrong_length";
        case FrameStatus::all_zero: return "all_zero";
        case FrameStatus::saturated: return "saturated";
        case FrameStatus::non_finite: return "non_finite";
        case FrameStatus::missing: return "missing";
    }
    return "unknown";
}

// The mode column: the controller's mode after the step, one word.
std::string mode_id(batdeck::control::OaMode m) {
    std::string s = batdeck::control::to_string(m);
    std::replace(s.begin(), s.end(), ' ', '_');
    return s;
}

// The detector column: which rule decides the next frame. The adaptive detector uses the reference
// rule until it has calibrated (calibrating), then its own (adaptive); a fixed chain is fixed.
template <class Pipeline>
std::string_view detector_mode(const Pipeline& p) {
    if constexpr (requires { p.calibrated(); }) {
        return p.calibrated() ? "adaptive" : "calibrating";
    } else {
        return "fixed";
    }
}

// The detection threshold of sample i in LSB after the latest frame: the adaptive detector's
// own, the fixed one (as the 16-bit filters compare it) otherwise.
template <class Pipeline>
float threshold_at(const Pipeline& p, std::size_t i) {
    if constexpr (requires { p.threshold(i); }) {
        return p.threshold(i);
    } else {
        return batdeck::from_mag16(batdeck::threshold_as<batdeck::Mag16>(p.settings().threshold));
    }
}

template <class Pipeline, class Sample>
int replay(batdeck::host::RecordingReader& reader, Pipeline& pipeline,
           const batdeck::hal::MeasurementConfig& config, const batdeck::PipelineSettings& settings,
           const Options& opt, const std::string& pipeline_name) {
    batdeck::host::ReplayPort port(reader);
    port.set_period_s(opt.period_ms * 1e-3);  // exact: the configuration holds whole ms
    batdeck::control::OaController controller(opt.seed);
    std::vector<Sample> buffer(config.samples);
    batdeck::hal::SensingLoop<batdeck::host::ReplayPort, Pipeline, batdeck::control::OaController,
                              Sample>
        loop(port, pipeline, controller, buffer);
    if (const auto s = loop.start(config, settings); !s.ok()) {
        std::string numbers;  // the period against the listening time the options give
        if (s.measurement == batdeck::hal::MeasurementConfigStatus::bad_period) {
            const double listen_ms = static_cast<double>(config.samples) *
                                     static_cast<double>(static_cast<unsigned>(config.odr)) /
                                     static_cast<double>(config.f_op_hz) * 1000.0;
            numbers =
                fmt::format(" (--period-ms {}; {} samples at {:.0f} Hz / {} take {:.2f} ms)",
                            opt.period_ms, config.samples, static_cast<double>(config.f_op_hz),
                            static_cast<unsigned>(config.odr), listen_ms);
        }
        fmt::print(stderr, "batdeck-replay: {}: cannot start: {}{}\n", reader.name(),
                   batdeck::hal::to_string(s), numbers);
        return 1;
    }

    std::FILE* dump = nullptr;
    if (!opt.dump.empty()) {
        dump = std::fopen(opt.dump.c_str(), "wb");
        if (dump == nullptr) {
            fmt::print(stderr, "batdeck-replay: {}: cannot open for writing\n", opt.dump);
            return 1;
        }
        std::string head = "frame,t_s,row";
        for (std::size_t k = 0; k < config.samples; ++k) { head += fmt::format(",{}", k); }
        head += '\n';
        std::fputs(head.c_str(), dump);
    }
    const std::unique_ptr<std::FILE, int (*)(std::FILE*)> dump_file(
        dump, [](std::FILE* f) { return f != nullptr ? std::fclose(f) : 0; });
    replay_picture::Recording picture;
    picture.samples = config.samples;
    picture.geometry = pipeline.settings().geometry;

    const std::optional<batdeck::host::LogTruth>& static_truth = opt.static_truth;
    Summary sum;
    std::string row;
    std::fputs("frame,t_s,index,distance_m,amplitude,v_mps,yaw_dps,status,mode,detector\n", stdout);
    for (;;) {
        const std::string_view rule = detector_mode(pipeline);  // the rule this frame meets
        const batdeck::hal::LoopStep step = loop.step();
        if (step.port == batdeck::hal::PortStatus::end_of_data) { break; }
        const batdeck::Detection& d = step.detection;
        const double t_s = port.frame_time_s();
        row = fmt::format("{},{},", port.frame().index, fixed(t_s, 3));
        if (step.fresh() && d.has_target()) {
            row += fmt::format("{},{},{},", d.index, fixed(d.distance_m, 4), fixed(d.amplitude, 1));
            ++sum.targets;
            sum.distances.push_back(d.distance_m);
            sum.indices.push_back(d.index);
        } else {
            row += ",,,";
            sum.indices.push_back(-1);
            if (step.fresh()) {
                ++sum.free;
            } else if (step.port != batdeck::hal::PortStatus::ok) {
                ++sum.rejected[batdeck::hal::to_string(step.port)];
            } else if (step.stale) {
                ++sum.rejected["stale (repeated timestamp)"];
            } else {
                ++sum.rejected[batdeck::to_string(d.status)];
            }
        }
        row += fmt::format("{},{},{},{},{}\n", fixed(step.setpoint.forward_mps, 3),
                           fixed(step.setpoint.yaw_rate_dps, 2), status_id(step),
                           mode_id(step.mode), rule);
        std::fputs(row.c_str(), stdout);
        const std::optional<batdeck::host::LogTruth>& truth =
            static_truth ? static_truth : port.truth();
        if (step.fresh()) {
            sum.truth.add(truth, d);
            if (rule == "adaptive") { sum.truth_adaptive.add(truth, d); }
        } else if (truth) {
            ++sum.unprocessed_with_truth;
        }
        ++sum.frames;
        sum.forward_sum += static_cast<double>(step.setpoint.forward_mps);
        sum.last_t_s = t_s;

        // only a processed frame has fresh filter state (a rejected one touched none)
        const bool processed = step.fresh();
        if (dump != nullptr && processed) {
            for (const bool thresholds : {false, true}) {
                row = fmt::format("{},{},{}", port.frame().index, fixed(t_s, 3),
                                  thresholds ? "threshold" : "filtered");
                for (std::size_t k = 0; k < config.samples; ++k) {
                    row += fmt::format(",{}", thresholds ? threshold_at(pipeline, k)
                                                         : pipeline.filtered(k));
                }
                row += '\n';
                std::fputs(row.c_str(), dump);
            }
        }
        if (!opt.plot.empty()) {
            replay_picture::Step ps;
            ps.t_s = t_s;
            ps.processed = processed;
            ps.target = processed && d.has_target();
            ps.distance_m = static_cast<double>(d.distance_m);
            ps.forward_mps = static_cast<double>(step.setpoint.forward_mps);
            if (processed) {
                ps.threshold_lsb = static_cast<double>(threshold_at(pipeline, config.samples - 1));
                for (std::size_t k = 0; k < config.samples; ++k) {
                    picture.filtered.push_back(pipeline.filtered(k));
                }
            } else {
                picture.filtered.insert(picture.filtered.end(), config.samples, -1.0F);
            }
            picture.steps.push_back(ps);
        }
    }
    std::fflush(stdout);

    if (const auto& err = reader.error()) {
        using batdeck::host::ParseErrorKind;
        const bool parse = err->kind == ParseErrorKind::not_a_number ||
                           err->kind == ParseErrorKind::wrong_count ||
                           err->kind == ParseErrorKind::out_of_range;
        fmt::print(stderr, "batdeck-replay: {}{}\n", err->message(),
                   parse && !opt.csv_hint.empty() ? "; " + opt.csv_hint : std::string());
        return 1;
    }
    if (dump != nullptr && std::ferror(dump) != 0) {
        fmt::print(stderr, "batdeck-replay: {}: write failed\n", opt.dump);
        return 1;
    }
    fmt::print(stderr, "batdeck-replay: {} ({}, {} samples, {})\n", reader.name(),
               batdeck::host::to_string(reader.format()), config.samples, pipeline_name);
    fmt::print(stderr, "  frames {} over {:.2f} s: target {}, free {}, rejected {}\n", sum.frames,
               sum.last_t_s, sum.targets, sum.free, sum.frames - sum.targets - sum.free);
    for (const auto& [reason, n] : sum.rejected) { fmt::print(stderr, "    {}: {}\n", reason, n); }
    nlohmann::ordered_json json;
    json["input"] = reader.name();
    json["format"] = batdeck::host::to_string(reader.format());
    json["samples"] = config.samples;
    json["pipeline"] = pipeline_name;
    json["detector"] = opt.detector;
    json["frames"] = sum.frames;
    json["duration_s"] = std::round(sum.last_t_s * 1e6) / 1e6;  // the clock's microseconds
    json["targets"] = sum.targets;
    json["free"] = sum.free;
    json["rejected"] = sum.frames - sum.targets - sum.free;
    json["rejected_by_reason"] = sum.rejected;
    if (!sum.distances.empty()) {
        std::sort(sum.distances.begin(), sum.distances.end());
        fmt::print(stderr, "  distance min {:.3f} m, median {:.3f} m, max {:.3f} m\n",
                   sum.distances.front(), sum.distances[sum.distances.size() / 2],
                   sum.distances.back());
        json["distance_m"] = {{"min", rounded(sum.distances.front())},
                              {"median", rounded(sum.distances[sum.distances.size() / 2])},
                              {"max", rounded(sum.distances.back())}};
    }
    // False-alarm estimate without ground truth: an obstacle persists from one measurement to
    // the next (at 1.15 m/s the drone moves 3.5 cm, 2.5 samples, per period), noise does not.
    std::size_t isolated = 0;
    constexpr int near = 6;
    for (std::size_t n = 0; n < sum.indices.size(); ++n) {
        const int k = sum.indices[n];
        if (k < 0) { continue; }
        const auto close = [&](std::size_t m) {
            return m < sum.indices.size() && sum.indices[m] >= 0 &&
                   std::abs(sum.indices[m] - k) <= near;
        };
        if (!(n > 0 && close(n - 1)) && !close(n + 1)) { ++isolated; }
    }
    if (sum.frames > 0) {
        fmt::print(stderr,
                   "  false-alarm estimate: {} isolated detections ({:.1f} % of measurements; no "
                   "detection within {} samples in the previous or next measurement)\n",
                   isolated,
                   100.0 * static_cast<double>(isolated) / static_cast<double>(sum.frames), near);
        fmt::print(stderr, "  mean forward velocity {:.3f} m/s\n",
                   sum.forward_sum / static_cast<double>(sum.frames));
        json["isolated_detections"] = isolated;
        json["mean_forward_mps"] = rounded(sum.forward_sum / static_cast<double>(sum.frames));
    }
    if (reader.has_truth() || static_truth) {
        const batdeck::host::TruthScore& t = sum.truth;
        const std::string source =
            static_truth ? fmt::format("--truth-distance {:.3f} m, an echo at samples {}-{}",
                                       opt.truth_distance_m, *static_truth->first_index,
                                       *static_truth->last_index)
            : reader.truth_file().empty() ? std::string("its truth lines")
                                          : reader.truth_file();
        const auto pct = [](std::size_t n, std::size_t of) {
            return of > 0 ? 100.0 * static_cast<double>(n) / static_cast<double>(of) : 0.0;
        };
        fmt::print(stderr,
                   "  against the ground truth ({}, {} processed frames with truth): first "
                   "detection on the echo in {} of {} frames with an echo ({:.1f} %; within {} "
                   "samples of its half-height span), ahead of it in {} ({:.1f} %, false alarms), "
                   "behind it in {}, nothing in {}; a detection in {} of {} frames without an "
                   "echo\n",
                   source, t.frames, t.on_echo, t.with_echo, pct(t.on_echo, t.with_echo),
                   t.tolerance_samples, t.ahead, pct(t.ahead, t.frames), t.behind, t.missed,
                   t.detected_without_echo, t.without_echo);
        // a truth file may leave frames out (a frame without a row has no truth): say how many
        if (sum.with_truth() == sum.frames) {
            fmt::print(stderr, "  truth for all {}\n", batdeck::host::counted(sum.frames, "frame"));
        } else {
            fmt::print(stderr, "  truth for {} of {} frames: {} without a truth row, not scored\n",
                       sum.with_truth(), sum.frames, sum.frames - sum.with_truth());
        }
        const batdeck::host::TruthScore& a = sum.truth_adaptive;
        if (a.frames > 0) {
            fmt::print(stderr,
                       "  of them, once the adaptive rule was in use ({} frames): on the echo in "
                       "{} of {} ({:.1f} %), ahead of it in {} ({:.1f} %)\n",
                       a.frames, a.on_echo, a.with_echo, pct(a.on_echo, a.with_echo), a.ahead,
                       pct(a.ahead, a.frames));
            nlohmann::ordered_json adaptive_counts;
            for (const auto& f : batdeck::host::TruthScore::fields) {
                adaptive_counts[f.name] = a.*f.member;
            }
            json["truth_adaptive_rule"] = adaptive_counts;
        }
        nlohmann::ordered_json counts;
        for (const auto& f : batdeck::host::TruthScore::fields) { counts[f.name] = t.*f.member; }
        counts["unprocessed"] = sum.unprocessed_with_truth;
        counts["frames_with_truth"] = sum.with_truth();
        counts["frames_without_truth"] = sum.frames - sum.with_truth();
        counts["tolerance_samples"] = t.tolerance_samples;
        json["truth"] = counts;
    }
    if constexpr (requires { pipeline.ringdown_end(); }) {
        // what the self-calibrating detector learned from this recording
        const auto& peaks = pipeline.noise_peaks();
        std::size_t calibrated = 0;
        for (std::size_t b = 0; b < peaks.bands; ++b) {
            if (pipeline.band_calibrated(b * peaks.band_width)) { ++calibrated; }
        }

        const unsigned valid = pipeline.valid_frames();
        const unsigned amplitude = pipeline.amplitude_frames();
        const char* on = amplitude == 0
                             ? "I/Q frames"
                             : (amplitude == valid ? "amplitude frames" : "mixed frames");
        if (pipeline.calibrated()) {
            fmt::print(
                stderr,
                "  adaptive: calibrated on {} at valid frame {} (of {}), no free-space start: "
                "noise level {:.0f} LSB, spread {:.0f} LSB, level threshold {:.0f} LSB; "
                "detections from sample {}; {} of {} bands with a learned noise peak\n",
                on, pipeline.adaptive_settings().calibration_frames, valid,
                static_cast<double>(pipeline.noise_level()),
                static_cast<double>(pipeline.noise_spread()),
                static_cast<double>(pipeline.level_threshold()), pipeline.mask(), calibrated,
                peaks.bands);
            if (pipeline.ringdown_calibrated()) {
                fmt::print(stderr,
                           "  adaptive: ringdown template (I/Q) learned from {} frames, it sinks "
                           "below {:.0f} LSB at sample {} ({:.2f} m)\n",
                           pipeline.ringdown_template().frames(),
                           static_cast<double>(settings.threshold), pipeline.ringdown_end(),
                           static_cast<double>(settings.geometry.distance_m(
                               static_cast<float>(pipeline.ringdown_end()))));
            } else {
                fmt::print(
                    stderr,
                    "  adaptive: ringdown and blanking learned in the magnitude domain (band "
                    "peaks of samples 0-{})\n",
                    pipeline.template_window - 1);
            }
        } else {
            fmt::print(stderr,
                       "  adaptive: not calibrated ({} of {} valid frames): the reference rule "
                       "throughout\n",
                       valid, pipeline.adaptive_settings().calibration_frames);
        }
    }
    if constexpr (requires { pipeline.ringdown_calibrated(); }) {
        // what the text says, in the same terms (docs/tools.md lists the keys)
        const bool cal = pipeline.calibrated();
        const unsigned valid = pipeline.valid_frames();
        const unsigned amplitude = pipeline.amplitude_frames();
        const char* on = amplitude == 0 ? "iq" : (amplitude == valid ? "amp" : "mixed");
        const auto or_null = [cal](const auto& v) {
            return cal ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
        };
        std::size_t learned_bands = 0;
        const auto& peaks = pipeline.noise_peaks();
        for (std::size_t b = 0; b < peaks.bands; ++b) {
            if (pipeline.band_calibrated(b * peaks.band_width)) { ++learned_bands; }
        }
        json["adaptive"] = {
            {"calibrated", cal},
            {"calibration_frames", pipeline.adaptive_settings().calibration_frames},
            {"calibrated_at_valid_frame", or_null(pipeline.adaptive_settings().calibration_frames)},
            {"calibrated_on", or_null(std::string(on))},
            {"valid_frames", valid},
            {"amplitude_frames", amplitude},
            {"noise_level_lsb", or_null(rounded(pipeline.noise_level()))},
            {"noise_spread_lsb", or_null(rounded(pipeline.noise_spread()))},
            {"level_threshold_lsb", or_null(rounded(pipeline.level_threshold()))},
            {"ringdown_template_learned", cal && pipeline.ringdown_calibrated()},
            {"magnitude_tail_learned", cal && !pipeline.ringdown_calibrated()},
            {"ringdown_end", pipeline.ringdown_end()},
            {"mask", pipeline.mask()},
            {"bands_with_noise_peak", learned_bands},
            {"bands", peaks.bands}};
    }
    if (!opt.summary_json.empty()) {
        std::ofstream out(opt.summary_json, std::ios::binary);
        out << json.dump(2) << '\n';
        if (!out) {
            fmt::print(stderr, "batdeck-replay: {}: cannot write\n", opt.summary_json);
            return 1;
        }
    }
    if (!opt.plot.empty()) {
        const std::string title =
            fmt::format("{}: {} measurements, {}", reader.name(), sum.frames, pipeline_name);
        if (!replay_picture::draw(picture, title, opt.plot)) {
            fmt::print(stderr, "batdeck-replay: {}: cannot write the picture\n", opt.plot);
            return 1;
        }
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    Options opt;
    const CLI::Validator non_negative = tools_cli::non_negative();
    CLI::App app{"Replays an ICU-30201 recording through batdeck's sensing loop (pipeline + "
                 "obstacle-avoidance controller); one CSV row per measurement on stdout, a "
                 "summary on stderr."};
    app.set_version_flag("--version", "batdeck-replay " BATDECK_VERSION_STRING);
    app.add_option("FILE", opt.file,
                   "recording: amplitude CSV, IQ CSV or batdeck log; - reads standard input")
        ->required();
    app.add_option("--format", opt.format,
                   "recording format (auto: a log by its header, a CSV "
                   "by its value count)")
        ->check(CLI::IsMember({"auto", "amp", "iq", "log"}))
        ->capture_default_str();
    auto* fop = app.add_option("--fop-hz", opt.fop_hz, "operating frequency f_op in Hz")
                    ->check(tools_cli::finite_range(20000.0, 250000.0))
                    ->capture_default_str();
    auto* odr = app.add_option("--odr-div", opt.odr_div, "ODR divider N (ODR = f_op / N)")
                    ->check(CLI::IsMember({2U, 4U, 8U}))
                    ->capture_default_str();
    auto* samples = app.add_option("--samples", opt.samples, "samples per measurement")
                        ->check(tools_cli::finite_range(std::size_t{2}, std::size_t{340}))
                        ->capture_default_str();
    app.add_option("--ks", opt.ks,
                   "slow-time EMA length K_s (odd or a power of two; 1 = off; --detector adaptive "
                   "runs K_s 3, adaptive-static K_s 8)")
        ->check(tools_cli::finite_range(1U, 1024U))
        ->capture_default_str();
    app.add_option("--kf", opt.kf, "fast-time box length K_f (1 = off)")
        ->check(tools_cli::finite_range(1U, 64U))
        ->capture_default_str();
    app.add_option("--ringdown", opt.ringdown, "ringdown mask in samples")
        ->check(non_negative)
        ->capture_default_str();
    app.add_option("--threshold", opt.threshold,
                   "detection threshold in LSB (adaptive detectors: the reference rule's, until "
                   "they calibrate)")
        ->check(tools_cli::finite_range(0.5F, 32767.0F))
        ->capture_default_str();
    auto* period = app.add_option("--period-ms", opt.period_ms,
                                  "measurement period in ms of a CSV's frames without a time (a "
                                  "truth file's t_s, when present, are their times); fractional, "
                                  "e.g. 208.333 for 4.8 Hz")
                       ->check(tools_cli::finite_range(1.0, 10000.0))
                       ->capture_default_str();
    app.add_flag("--no-cic", opt.no_cic, "do not subtract the CIC filter delay from the range");
    app.add_flag("--refine", opt.refine, "distance from the interpolated threshold crossing");
    app.add_option("--magnitude", opt.magnitude,
                   "I/Q magnitude: sqrtf (reference), exact "
                   "(driver's integer root), fast (alpha-max-beta-min)")
        ->check(CLI::IsMember({"sqrtf", "exact", "fast"}))
        ->capture_default_str();
    app.add_option("--seed", opt.seed, "seed of the controller's random exploration")
        ->check(non_negative)
        ->capture_default_str();
    app.add_option("--detector", opt.detector,
                   "fixed: the paper's constant threshold; adaptive: learned ringdown and a "
                   "threshold that follows the noise (reference shape only); adaptive-static: "
                   "the same with K_s 8, for a sensor on a stand or a hovering drone")
        ->check(CLI::IsMember({"fixed", "adaptive", "adaptive-static"}))
        ->capture_default_str();
    // The adaptive detector's settings; named with the fixed detector they are refused (below).
    std::vector<std::string> adaptive_options;
    const auto add_adaptive = [&](const std::string& name, auto& setting, const std::string& what) {
        adaptive_options.push_back(name);
        return tools_cli::add_number(app, name, setting, "adaptive: " + what);
    };
    // the three noise-spread margins of the threshold: the same unit and range
    const auto add_spreads = [&](const std::string& name, float& setting, const char* over) {
        add_adaptive(name, setting, std::string("threshold in noise spreads over ") + over)
            ->check(tools_cli::finite_range(0.0F, 64.0F));
    };
    add_spreads("--level-spreads", opt.adaptive.level_spreads, "the frame's robust typical value");
    add_spreads("--peak-spreads", opt.adaptive.peak_spreads, "the tracked noise peak of each band");
    add_spreads("--cfar-spreads", opt.adaptive.cfar_spreads, "the mean of the 16 leading cells");
    add_adaptive("--min-threshold", opt.adaptive.min_threshold, "lowest threshold in LSB")
        ->check(tools_cli::finite_range(1.0F, 32767.0F));
    add_adaptive("--calibration-frames", opt.adaptive.calibration_frames,
                 "valid frames before the adaptive rule is used")
        ->check(tools_cli::finite_range(1, 65535));
    add_adaptive("--floor-frames", opt.adaptive.floor_frames,
                 "band updates before a band's noise peak is trusted")
        ->check(tools_cli::finite_range(1, 255));
    app.add_option("--dump", opt.dump,
                   "write the filtered magnitude and the detection threshold of every sample of "
                   "every processed frame (CSV: frame,t_s,row,0..N-1; row is filtered or "
                   "threshold)");
    app.add_option("--summary-json", opt.summary_json, "write the summary as JSON");
    app.add_option("--truth", opt.truth,
                   "ground truth of a CSV recording (the FILE.truth.csv that batdeck-sim record "
                   "writes; default: the one beside FILE when present): the summary scores the "
                   "first detections against it");
    app.add_option("--truth-distance", opt.truth_distance_m,
                   "metres: the ground truth of a static scene (a sensor before a wall at a "
                   "measured distance), the same for every frame: an echo there, 13 samples wide "
                   "(SPEC: 9-13 at half height); the summary scores the first detections against "
                   "it, whatever truth the recording carries; refused when that echo does not fit "
                   "the frame")
        ->check(tools_cli::finite_range(0.05, 50.0));
    app.add_option("--plot", opt.plot,
                   "draw a range-time image of the filtered magnitude with the detections, and "
                   "distance and velocity against time (PNG)");
    add_adaptive("--min-mask", opt.adaptive.min_mask,
                 "samples never detected once calibrated (transmit + damping)")
        ->check(tools_cli::finite_range(0, 339));
    CLI11_PARSE(app, argc, argv);
    // An adaptive detector's option with the fixed detector would change nothing: refuse it.
    if (opt.detector == "fixed") {
        for (const std::string& o : adaptive_options) {
            if (app.count(o) != 0) {
                fmt::print(stderr,
                           "batdeck-replay: {} sets the adaptive detector; add --detector "
                           "adaptive or adaptive-static\n",
                           o);
                return 2;
            }
        }
    }

    if (app.count("--truth") != 0 && app.count("--truth-distance") != 0) {
        fmt::print(stderr, "batdeck-replay: --truth and --truth-distance name two ground truths; "
                           "give one\n");
        return 2;
    }

    // "-": standard input, read whole (it is sniffed, then read)
    std::istringstream stdin_text;
    const bool from_stdin = opt.file == "-";
    if (from_stdin) { stdin_text.str(std::string(std::istreambuf_iterator<char>(std::cin), {})); }
    const std::string input_name = from_stdin ? std::string("<stdin>") : opt.file;
    std::ifstream file_text;
    if (!from_stdin) {
        std::error_code ec;
        if (std::filesystem::is_directory(opt.file, ec)) {  // opens on Linux, then fails to read
            fmt::print(stderr, "batdeck-replay: {}: cannot open: is a directory\n", opt.file);
            return 1;
        }
        file_text.open(opt.file, std::ios::binary);
        if (!file_text) {
            fmt::print(stderr, "batdeck-replay: {}: cannot open the file\n", opt.file);
            return 1;
        }
    }
    std::istream& text = from_stdin ? static_cast<std::istream&>(stdin_text) : file_text;

    std::string why;
    RecordingFormat format = RecordingFormat::amplitude_csv;
    if (opt.format == "auto") {
        const auto sniffed = sniff(text, input_name, opt.samples, why);
        if (!sniffed) {
            fmt::print(stderr, "batdeck-replay: {}\n", why);
            return 1;
        }
        format = *sniffed;
    } else {
        (void)batdeck::host::recording_format_from(opt.format, format);
    }
    if (format != RecordingFormat::batdeck_log) {
        text.clear();
        text.seekg(0);
        opt.csv_hint = format_hint(text, opt.samples);
    }
    text.clear();
    text.seekg(0);

    batdeck::host::RecordingReader reader(text, input_name, format, opt.samples);
    if (format == RecordingFormat::batdeck_log && !opt.truth.empty()) {
        fmt::print(stderr,
                   "batdeck-replay: --truth names a CSV recording's truth file; a batdeck log "
                   "carries its own truth lines (or give --truth-distance)\n");
        return 2;
    }
    if (format != RecordingFormat::batdeck_log && !reader.error()) {
        // the ground truth of a CSV: --truth FILE, else FILE.truth.csv beside it when present
        std::error_code ec;
        const std::filesystem::path beside = batdeck::host::truth_csv_path(opt.file);
        if (!opt.truth.empty()) {
            (void)reader.read_truth_csv(opt.truth);
        } else if (!from_stdin && std::filesystem::is_regular_file(beside, ec)) {
            // With --truth-distance its echo is scored instead, but the file's t_s are still the
            // CSV's frame times (ignored, a 4.8 Hz recording's frames were 30 ms apart: the
            // controller's steps and the duration wrong); one whose header does not read is
            // left out, as before, with a note.
            if (opt.truth_distance_m <= 0.0 ||
                !batdeck::host::TruthCsvReader::open(beside).error()) {
                (void)reader.read_truth_csv(beside);
            } else {
                fmt::print(stderr,
                           "batdeck-replay: note: {} left out (--truth-distance; its header does "
                           "not read): the frames are --period-ms apart\n",
                           beside.string());
            }
        }
    }
    if (const auto& err = reader.error()) {
        fmt::print(stderr, "batdeck-replay: {}\n", err->message());
        return 1;
    }

    batdeck::hal::MeasurementConfig config;
    config.f_op_hz = static_cast<float>(opt.fop_hz);
    batdeck::OdrDivider divider = batdeck::OdrDivider::div4;
    (void)batdeck::odr_divider_from(opt.odr_div, divider);
    config.odr = divider;
    config.samples = static_cast<std::uint16_t>(opt.samples);
    // whole ms for the loop's configuration; the port's clock keeps opt.period_ms exact
    config.period_ms =
        static_cast<std::uint16_t>(std::clamp(std::lround(opt.period_ms), 1L, 65535L));
    config.format = reader.kind() == batdeck::host::SampleKind::iq
                        ? batdeck::hal::SampleFormat::iq
                        : batdeck::hal::SampleFormat::amplitude;
    if (const auto* h = reader.log_header()) {
        for (const CLI::Option* o : {fop, odr, samples, period}) {
            if (o->count() > 0) {
                fmt::print(stderr, "batdeck-replay: note: {} ignored, the log header sets it\n",
                           o->get_name());
            }
        }
        config.f_op_hz = static_cast<float>(h->f_op_hz);
        config.odr = h->odr;
        if (h->samples > batdeck::hal::icu30201_max_samples) {
            fmt::print(stderr,
                       "batdeck-replay: {}: {} samples per frame; the ICU-30201 "
                       "delivers at most 340\n",
                       reader.name(), h->samples);
            return 1;
        }
        config.samples = static_cast<std::uint16_t>(h->samples);
        config.period_ms =
            static_cast<std::uint16_t>(std::clamp(std::lround(h->period_s * 1000.0), 1L, 65535L));
        opt.period_ms = h->period_s * 1000.0;
    }

    batdeck::PipelineSettings settings;
    settings.threshold = opt.threshold;
    settings.geometry.cic_correction = !opt.no_cic;
    settings.refine = opt.refine;

    batdeck::host::PipelineShape shape;
    shape.samples = config.samples;
    shape.ringdown = opt.ringdown;
    shape.ks = opt.ks;
    shape.kf = opt.kf;
    shape.magnitude = opt.magnitude == "exact"  ? batdeck::host::MagnitudeKind::exact
                      : opt.magnitude == "fast" ? batdeck::host::MagnitudeKind::alpha_max_beta_min
                                                : batdeck::host::MagnitudeKind::sqrtf;
    if (const batdeck::ShapeStatus problem = shape.validate();
        problem != batdeck::ShapeStatus::ok) {
        // with the numbers: a short recording's frame is below the default --ringdown 20
        fmt::print(stderr,
                   "batdeck-replay: {}: {}: --ks {}, --kf {}, --ringdown {}, {} samples per "
                   "frame\n",
                   input_name, batdeck::to_string(problem), shape.ks, shape.kf, shape.ringdown,
                   shape.samples);
        return 1;
    }

    // --truth-distance: the same echo in every frame; its span must lie inside the frame
    if (opt.truth_distance_m > 0.0) {
        batdeck::SampleGeometry g = settings.geometry;
        g.f_op_hz = config.f_op_hz;
        g.odr = config.odr;
        opt.static_truth = static_echo(g, opt.truth_distance_m, config.samples, why);
        if (!opt.static_truth) {
            fmt::print(stderr, "batdeck-replay: {}\n", why);
            return 2;
        }
    }

    const bool iq = config.format == batdeck::hal::SampleFormat::iq;
    const bool adaptive_static = opt.detector == "adaptive-static";
    // adaptive-static runs K_s 8: --ks may name it (8), or be left at the default
    const std::uint32_t reference_ks = adaptive_static && app.count("--ks") != 0 ? 8U : 3U;
    const bool reference = shape.samples == 340 && shape.ringdown == 20 &&
                           shape.ks == reference_ks && shape.kf == 1 &&
                           shape.magnitude == batdeck::host::MagnitudeKind::sqrtf;
    if (opt.detector == "adaptive" || adaptive_static) {
        if (app.count("--ks") != 0 && shape.ks != reference_ks) {
            fmt::print(stderr,
                       "batdeck-replay: --detector {} runs K_s {} (--ks {} refused; give --ks {} "
                       "or leave it out{})\n",
                       opt.detector, adaptive_static ? 8 : 3, shape.ks, adaptive_static ? 8 : 3,
                       adaptive_static ? "" : "; adaptive-static runs K_s 8");
            return 2;
        }
        if (!reference) {
            fmt::print(stderr,
                       "batdeck-replay: --detector {} runs the reference shape only "
                       "(340 samples, K_f 1, ringdown 20, sqrtf magnitude; K_s {})\n",
                       opt.detector, adaptive_static ? 8 : 3);
            return 1;
        }
        const auto run = [&]<class Adaptive>(Adaptive& pipeline, const std::string& name) {
            if (const batdeck::ConfigStatus st = pipeline.configure(opt.adaptive);
                st != batdeck::ConfigStatus::ok) {
                // bad_timing's own words are the controller's: say which options disagree
                if (st == batdeck::ConfigStatus::bad_timing) {
                    fmt::print(stderr,
                               "batdeck-replay: invalid adaptive settings: --calibration-frames "
                               "({}) must exceed --floor-frames ({})\n",
                               opt.adaptive.calibration_frames, opt.adaptive.floor_frames);
                } else {
                    fmt::print(stderr, "batdeck-replay: invalid adaptive settings: {}\n",
                               batdeck::to_string(st));
                }
                return 1;
            }
            return iq ? replay<Adaptive, batdeck::IqSample>(reader, pipeline, config, settings, opt,
                                                            name)
                      : replay<Adaptive, std::uint16_t>(reader, pipeline, config, settings, opt,
                                                        name);
        };
        if (opt.detector == "adaptive-static") {
            batdeck::adaptive_static_pipeline pipeline;
            return run(pipeline, "adaptive_static_pipeline (K_s 8: a stand or a hover)");
        }
        batdeck::adaptive_pipeline pipeline;
        return run(pipeline, "adaptive_pipeline (learned ringdown, noise-following threshold)");
    }
    if (reference) {
        batdeck::reference_pipeline pipeline;
        const std::string name = "reference_pipeline, the firmware's code";
        return iq ? replay<batdeck::reference_pipeline, batdeck::IqSample>(reader, pipeline, config,
                                                                           settings, opt, name)
                  : replay<batdeck::reference_pipeline, std::uint16_t>(reader, pipeline, config,
                                                                       settings, opt, name);
    }
    batdeck::host::DynamicEchoPipeline pipeline(shape);
    const std::string name = fmt::format("runtime pipeline: K_s {}, K_f {}, ringdown {}, {}",
                                         shape.ks, shape.kf, shape.ringdown, opt.magnitude);
    return iq ? replay<batdeck::host::DynamicEchoPipeline, batdeck::IqSample>(
                    reader, pipeline, config, settings, opt, name)
              : replay<batdeck::host::DynamicEchoPipeline, std::uint16_t>(reader, pipeline, config,
                                                                          settings, opt, name);
}

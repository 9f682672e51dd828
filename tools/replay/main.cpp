// SPDX-License-Identifier: Apache-2.0
// batdeck-replay: runs a recording through the sensing loop the firmware runs (replay port ->
// pipeline -> obstacle-avoidance controller) and prints one CSV row per measurement.
//
//   batdeck-replay [--format auto|amp|iq|log] [--fop-hz 50000] [--odr-div 4] [--samples 340]
//                  [--ks 3] [--kf 1] [--ringdown 20] [--threshold 6000] [--period-ms 30]
//                  [--no-cic] [--refine] [--magnitude sqrtf|exact|fast] [--seed 1] FILE
//
// Defaults are the paper's reference pipeline; with them the firmware's own
// batdeck::reference_pipeline runs. A batdeck log carries f_op, ODR divider, sample count,
// period and sample kind in its header, which win over the options.

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <batdeck/batdeck.hpp>
#include <batdeck/dsp/adaptive_pipeline.hpp>
#include <batdeck/host/dynamic_pipeline.hpp>
#include <batdeck/host/recording.hpp>
#include <batdeck/host/replay_port.hpp>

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
    unsigned period_ms = 30;
    bool no_cic = false;
    bool refine = false;
    std::string magnitude = "sqrtf";
    std::uint64_t seed = 1;
    std::string detector = "fixed";
    batdeck::AdaptiveSettings adaptive{};
};

// Counts the values of the first data row; tells a log by its first line.
std::optional<RecordingFormat> sniff(const std::string& path, std::size_t samples,
                                     std::string& why) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        why = fmt::format("{}: cannot open the file", path);
        return std::nullopt;
    }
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
        why = fmt::format("{}: cannot tell the format: the first row holds {} values, neither "
                          "{} (amp) nor {} (iq); use --format and --samples",
                          path, values, samples, 2 * samples);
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
};

std::string fixed(double v, int digits) { return fmt::format("{:.{}f}", v, digits); }

template <class Pipeline, class Sample>
int replay(batdeck::host::RecordingReader& reader, Pipeline& pipeline,
           const batdeck::hal::MeasurementConfig& config, const batdeck::PipelineSettings& settings,
           const Options& opt, const std::string& pipeline_name) {
    batdeck::host::ReplayPort port(reader);
    batdeck::control::OaController controller(opt.seed);
    std::vector<Sample> buffer(config.samples);
    batdeck::hal::SensingLoop<batdeck::host::ReplayPort, Pipeline, batdeck::control::OaController,
                              Sample>
        loop(port, pipeline, controller, buffer);
    if (const auto s = loop.start(config, settings); !s.ok()) {
        fmt::print(stderr, "batdeck-replay: {}: cannot start: {}\n", reader.name(),
                   batdeck::hal::to_string(s));
        return 1;
    }

    Summary sum;
    std::string row;
    std::fputs("frame,t_s,index,distance_m,amplitude,v_mps,yaw_dps\n", stdout);
    for (;;) {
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
        row += fmt::format("{},{}\n", fixed(step.setpoint.forward_mps, 3),
                           fixed(step.setpoint.yaw_rate_dps, 2));
        std::fputs(row.c_str(), stdout);
        ++sum.frames;
        sum.forward_sum += static_cast<double>(step.setpoint.forward_mps);
        sum.last_t_s = t_s;
    }
    std::fflush(stdout);

    if (const auto& err = reader.error()) {
        fmt::print(stderr, "batdeck-replay: {}\n", err->message());
        return 1;
    }
    fmt::print(stderr, "batdeck-replay: {} ({}, {} samples, {})\n", reader.name(),
               batdeck::host::to_string(reader.format()), config.samples, pipeline_name);
    fmt::print(stderr, "  frames {} over {:.2f} s: target {}, free {}, rejected {}\n", sum.frames,
               sum.last_t_s, sum.targets, sum.free, sum.frames - sum.targets - sum.free);
    for (const auto& [reason, n] : sum.rejected) { fmt::print(stderr, "    {}: {}\n", reason, n); }
    if (!sum.distances.empty()) {
        std::sort(sum.distances.begin(), sum.distances.end());
        fmt::print(stderr, "  distance min {:.3f} m, median {:.3f} m, max {:.3f} m\n",
                   sum.distances.front(), sum.distances[sum.distances.size() / 2],
                   sum.distances.back());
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
    }
    if constexpr (requires { pipeline.ringdown_end(); }) {
        // what the self-calibrating detector learned from this recording
        const auto& peaks = pipeline.noise_peaks();
        std::size_t calibrated = 0;
        for (std::size_t b = 0; b < peaks.bands; ++b) {
            if (pipeline.band_calibrated(b * peaks.band_width)) { ++calibrated; }
        }

        if (pipeline.ringdown_calibrated()) {
            fmt::print(stderr,
                       "  adaptive: ringdown learned from {} frames, it sinks below {:.0f} LSB "
                       "at sample {} ({:.2f} m); detections from sample {}; {} of {} bands "
                       "calibrated\n",
                       pipeline.ringdown_template().frames(),
                       static_cast<double>(settings.threshold), pipeline.ringdown_end(),
                       static_cast<double>(settings.geometry.distance_m(
                           static_cast<float>(pipeline.ringdown_end()))),
                       pipeline.mask(), calibrated, peaks.bands);
        } else {
            fmt::print(stderr,
                       "  adaptive: not calibrated ({} of {} ringdown frames): the reference "
                       "rule throughout\n",
                       pipeline.ringdown_template().frames(),
                       pipeline.adaptive_settings().calibration_frames);
        }
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    Options opt;
    CLI::App app{"Replays an ICU-30201 recording through batdeck's sensing loop (pipeline + "
                 "obstacle-avoidance controller); one CSV row per measurement on stdout, a "
                 "summary on stderr."};
    app.add_option("FILE", opt.file, "recording: amplitude CSV, IQ CSV or batdeck log")->required();
    app.add_option("--format", opt.format,
                   "recording format (auto: a log by its header, a CSV "
                   "by its value count)")
        ->check(CLI::IsMember({"auto", "amp", "iq", "log"}))
        ->capture_default_str();
    auto* fop = app.add_option("--fop-hz", opt.fop_hz, "operating frequency f_op in Hz")
                    ->check(CLI::Range(20000.0, 250000.0))
                    ->capture_default_str();
    auto* odr = app.add_option("--odr-div", opt.odr_div, "ODR divider N (ODR = f_op / N)")
                    ->check(CLI::IsMember({2U, 4U, 8U}))
                    ->capture_default_str();
    auto* samples = app.add_option("--samples", opt.samples, "samples per measurement")
                        ->check(CLI::Range(std::size_t{2}, std::size_t{340}))
                        ->capture_default_str();
    app.add_option("--ks", opt.ks, "slow-time EMA length K_s (odd or a power of two; 1 = off)")
        ->check(CLI::Range(1U, 1024U))
        ->capture_default_str();
    app.add_option("--kf", opt.kf, "fast-time box length K_f (1 = off)")
        ->check(CLI::Range(1U, 64U))
        ->capture_default_str();
    app.add_option("--ringdown", opt.ringdown, "ringdown mask in samples")->capture_default_str();
    app.add_option("--threshold", opt.threshold, "detection threshold in LSB")
        ->check(CLI::Range(0.5F, 32767.0F))
        ->capture_default_str();
    auto* period = app.add_option("--period-ms", opt.period_ms, "measurement period in ms")
                       ->check(CLI::Range(1U, 10000U))
                       ->capture_default_str();
    app.add_flag("--no-cic", opt.no_cic, "do not subtract the CIC filter delay from the range");
    app.add_flag("--refine", opt.refine, "distance from the interpolated threshold crossing");
    app.add_option("--magnitude", opt.magnitude,
                   "I/Q magnitude: sqrtf (reference), exact "
                   "(driver's integer root), fast (alpha-max-beta-min)")
        ->check(CLI::IsMember({"sqrtf", "exact", "fast"}))
        ->capture_default_str();
    app.add_option("--seed", opt.seed, "seed of the controller's random exploration")
        ->capture_default_str();
    app.add_option("--detector", opt.detector,
                   "fixed: the paper's constant threshold; adaptive: learned ringdown and a "
                   "threshold that follows the noise (reference shape only)")
        ->check(CLI::IsMember({"fixed", "adaptive"}))
        ->capture_default_str();
    app.add_option("--peak-margin", opt.adaptive.peak_margin,
                   "adaptive: threshold over the tracked noise peak of each band")
        ->check(CLI::Range(1.0F, 64.0F))
        ->capture_default_str();
    app.add_option("--cfar-factor", opt.adaptive.cfar_factor,
                   "adaptive: threshold over the mean of the 16 leading cells")
        ->check(CLI::Range(1.0F, 64.0F))
        ->capture_default_str();
    app.add_option("--min-threshold", opt.adaptive.min_threshold,
                   "adaptive: lowest threshold in LSB")
        ->check(CLI::Range(1.0F, 32767.0F))
        ->capture_default_str();
    app.add_option("--calibration-frames", opt.adaptive.calibration_frames,
                   "adaptive: start-up frames that learn the ringdown")
        ->check(CLI::Range(1, 65535))
        ->capture_default_str();
    app.add_option("--floor-frames", opt.adaptive.floor_frames,
                   "adaptive: target-free frames before a band's noise is trusted")
        ->check(CLI::Range(1, 255))
        ->capture_default_str();
    app.add_option("--min-mask", opt.adaptive.min_mask,
                   "adaptive: samples never detected once calibrated (transmit + damping)")
        ->check(CLI::Range(0, 339))
        ->capture_default_str();
    CLI11_PARSE(app, argc, argv);

    std::string why;
    RecordingFormat format = RecordingFormat::amplitude_csv;
    if (opt.format == "auto") {
        const auto sniffed = sniff(opt.file, opt.samples, why);
        if (!sniffed) {
            fmt::print(stderr, "batdeck-replay: {}\n", why);
            return 1;
        }
        format = *sniffed;
    } else {
        (void)batdeck::host::recording_format_from(opt.format, format);
    }

    auto reader = batdeck::host::RecordingReader::open(opt.file, format, opt.samples);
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
    config.period_ms = static_cast<std::uint16_t>(opt.period_ms);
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
        config.period_ms = static_cast<std::uint16_t>(std::lround(h->period_s * 1000.0));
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
        fmt::print(stderr, "batdeck-replay: {}\n", batdeck::to_string(problem));
        return 1;
    }

    const bool iq = config.format == batdeck::hal::SampleFormat::iq;
    const bool reference = shape.samples == 340 && shape.ringdown == 20 && shape.ks == 3 &&
                           shape.kf == 1 && shape.magnitude == batdeck::host::MagnitudeKind::sqrtf;
    if (opt.detector == "adaptive") {
        if (!reference) {
            fmt::print(stderr, "batdeck-replay: --detector adaptive runs the reference shape only "
                               "(340 samples, K_s 3, K_f 1, ringdown 20, sqrtf magnitude)\n");
            return 1;
        }
        batdeck::adaptive_pipeline pipeline;
        if (pipeline.configure(opt.adaptive) != batdeck::ConfigStatus::ok) {
            fmt::print(stderr, "batdeck-replay: invalid adaptive settings\n");
            return 1;
        }
        const std::string name = "adaptive_pipeline (learned ringdown, noise-following threshold)";
        return iq ? replay<batdeck::adaptive_pipeline, batdeck::IqSample>(reader, pipeline, config,
                                                                          settings, opt, name)
                  : replay<batdeck::adaptive_pipeline, std::uint16_t>(reader, pipeline, config,
                                                                      settings, opt, name);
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

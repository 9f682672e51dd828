// SPDX-License-Identifier: Apache-2.0
// batdeck-make-recording: writes the synthetic recording bundled in examples/data/ (a batdeck
// log of I/Q frames), so the demo replays data the project can regenerate bit for bit.
//
//   batdeck-make-recording [--seed 7] [--kind iq|amp] OUT.log
//
// Scenario (33 Hz, 30 ms per frame): the drone approaches a wall from 3.0 m at 0.8 m/s, the
// wall leaves the beam after it turned at ~0.3 m, it flies into free space, meets a cupboard
// at 1.6 m, passes it; one measurement comes back all zero (a dead bus) and one repeats its
// timestamp (a stale frame), to show how the loop treats them.

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <string>

#include <batdeck/host/batdeck_log.hpp>
#include <batdeck/host/synthetic_echo.hpp>
#include <batdeck/version.hpp>

namespace {

// Distance of the closest reflector at frame n, or <= 0 for none.
float scenario_distance_m(int n) {
    const float t = 0.030F * static_cast<float>(n);
    if (n < 114) { return 3.0F - 0.8F * t; }           // approach: 3.0 m -> 0.30 m
    if (n < 125) { return -1.0F; }                     // turned away, nothing in the beam
    if (n < 150) { return -1.0F; }                     // free flight
    if (n < 200) { return 1.6F - 0.4F * (t - 4.5F); }  // a cupboard ahead, slowing down
    return -1.0F;                                      // passed it
}

}  // namespace

int main(int argc, char** argv) {
    std::string out_path;
    std::uint32_t seed = 7;
    std::string kind = "iq";
    int frames = 200;
    CLI::App app{"Writes batdeck's bundled synthetic recording (a batdeck log)."};
    app.set_version_flag("--version", "batdeck-make-recording " BATDECK_VERSION_STRING);
    app.add_option("OUT", out_path, "output file (batdeck log)")->required();
    app.add_option("--seed", seed, "noise seed")->capture_default_str();
    app.add_option("--kind", kind, "sample kind")
        ->check(CLI::IsMember({"iq", "amp"}))
        ->capture_default_str();
    app.add_option("--frames", frames, "measurements")
        ->check(CLI::Range(1, 100000))
        ->capture_default_str();
    CLI11_PARSE(app, argc, argv);

    batdeck::host::LogHeader header;
    header.f_op_hz = 50000.0;
    header.odr = batdeck::OdrDivider::div4;
    header.samples = 340;
    header.period_s = 0.030;
    header.kind =
        kind == "iq" ? batdeck::host::SampleKind::iq : batdeck::host::SampleKind::amplitude;
    header.extra = {{"source", "batdeck-make-recording"}, {"seed", std::to_string(seed)}};

    std::ofstream out(out_path, std::ios::binary);
    if (!out) {
        fmt::print(stderr, "batdeck-make-recording: {}: cannot open for writing\n", out_path);
        return 1;
    }
    batdeck::host::BatdeckLogWriter writer(out, header);
    batdeck::host::SyntheticEcho echo(seed);
    std::array<batdeck::IqSample, 340> frame{};
    std::array<std::uint16_t, 340> amplitudes{};
    double t_s = 0.0;
    for (int n = 0; n < frames; ++n) {
        echo(frame, scenario_distance_m(n));
        if (n == 60) { frame.fill(batdeck::IqSample{0, 0}); }  // dead bus
        if (n != 90) { t_s = 0.030 * n; }                      // frame 90 repeats 89's time
        batdeck::host::WriteStatus s;
        if (header.kind == batdeck::host::SampleKind::iq) {
            s = writer.write(t_s, frame);
        } else {
            // On-sensor amplitudes: the sensor's CORDIC magnitude has a gain of ~0.82.
            std::transform(frame.begin(), frame.end(), amplitudes.begin(), [](batdeck::IqSample v) {
                const float m = std::sqrt(static_cast<float>(batdeck::squared_magnitude(v)));
                return static_cast<std::uint16_t>(std::min(65535.0F, 0.82F * m));
            });
            s = writer.write(t_s, amplitudes);
        }
        if (s != batdeck::host::WriteStatus::ok) {
            fmt::print(stderr, "batdeck-make-recording: {}: {}\n", out_path,
                       batdeck::host::to_string(s));
            return 1;
        }
    }
    out.flush();
    if (!out) {
        fmt::print(stderr, "batdeck-make-recording: {}: write failed\n", out_path);
        return 1;
    }
    fmt::print(stderr, "batdeck-make-recording: wrote {} frames to {}\n", frames, out_path);
    return 0;
}

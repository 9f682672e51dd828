// SPDX-License-Identifier: Apache-2.0
// batdeck-demo: the paper's reference pipeline over a synthetic recording of a drone flying
// towards a wall and turning away. Prints one line per measurement: the true distance, what
// the pipeline detected, and the error.

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <batdeck/batdeck.hpp>
#include <batdeck/host/synthetic_echo.hpp>

int main(int argc, char** argv) {
    const unsigned seed = argc > 1 ? static_cast<unsigned>(std::strtoul(argv[1], nullptr, 10)) : 1U;
    batdeck::reference_pipeline pipeline;  // K_s = 3, K_f = 1, ringdown 20, threshold 6000
    batdeck::host::SyntheticEcho echo(seed);
    std::array<batdeck::IqSample, batdeck::reference_pipeline::samples> frame{};

    const auto& g = pipeline.settings().geometry;
    std::printf("batdeck %s: reference pipeline, %zu samples, %.2f mm/sample, range %.2f m, "
                "state %zu bytes\n",
                "demo", frame.size(), static_cast<double>(g.metres_per_sample() * 1000.0F),
                static_cast<double>(g.range_m(frame.size())), sizeof(pipeline));
    std::printf("%5s %8s %8s %6s %10s %9s %9s\n", "frame", "t_s", "true_m", "index", "detected_m",
                "error_cm", "amp_lsb");

    constexpr int frames = 90;
    int detected = 0;
    float worst_error_m = 0.0F;
    for (int n = 0; n < frames; ++n) {
        // 0.85 m/s towards a wall from 2.4 m down to 0.36 m, then a turn: the wall leaves the
        // beam for the last 10 frames (the slow-time filter still sees it for one frame).
        const float t_s = 0.03F * static_cast<float>(n);
        const float wall_m = n < 80 ? 2.4F - 0.85F * t_s : -1.0F;
        echo(frame, wall_m);
        const batdeck::Detection d = pipeline.process(frame);
        if (d.has_target()) {
            ++detected;
            const float err = wall_m > 0.0F ? d.distance_m - wall_m : 0.0F;
            if (wall_m > 0.0F && std::fabs(err) > std::fabs(worst_error_m)) { worst_error_m = err; }
            if (wall_m > 0.0F) {
                std::printf("%5d %8.3f %8.3f %6u %10.3f %9.1f %9.0f\n", n, static_cast<double>(t_s),
                            static_cast<double>(wall_m), d.index, static_cast<double>(d.distance_m),
                            static_cast<double>(err * 100.0F), static_cast<double>(d.amplitude));
            } else {
                std::printf("%5d %8.3f %8s %6u %10.3f %9s %9.0f  (filter memory)\n", n,
                            static_cast<double>(t_s), "gone", d.index,
                            static_cast<double>(d.distance_m), "-",
                            static_cast<double>(d.amplitude));
            }
        } else {
            std::printf("%5d %8.3f %8s %6s %10s %9s %9s  (%s)\n", n, static_cast<double>(t_s),
                        wall_m > 0.0F ? "wall" : "-", "-", "free", "-", "-",
                        d.valid() ? "no target" : batdeck::to_string(d.status));
        }
    }
    std::printf("detections: %d of %d frames, worst range error %.1f cm\n", detected, frames,
                static_cast<double>(worst_error_m * 100.0F));
    return 0;
}

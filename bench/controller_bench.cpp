// SPDX-License-Identifier: Apache-2.0
// One obstacle-avoidance controller step, and one adaptive pipeline frame next to the
// reference pipeline (host).

#include <batdeck/batdeck.hpp>
#include <batdeck/dsp/adaptive_pipeline.hpp>
#include <batdeck/host/synthetic_echo.hpp>
#include <benchmark/benchmark.h>

#include <array>
#include <cstdint>
#include <random>
#include <vector>

namespace {

// Distances cycling through every band of the controller (blocked, turning, cruising, free)
// plus dropouts, so every branch is taken in a realistic mix.
std::vector<batdeck::control::RangeMeasurement> measurements() {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> d(0.1F, 5.0F);
    std::vector<batdeck::control::RangeMeasurement> m(1024);
    for (std::size_t k = 0; k < m.size(); ++k) {
        m[k] = k % 17 == 0  ? batdeck::control::RangeMeasurement::missing()
               : k % 5 == 0 ? batdeck::control::RangeMeasurement::free_range()
                            : batdeck::control::RangeMeasurement::obstacle_at(d(rng));
    }
    return m;
}

void BM_OaControllerStep(benchmark::State& state) {
    const auto m = measurements();
    batdeck::control::OaController controller(1);
    std::size_t k = 0;
    for (auto _ : state) {
        const batdeck::control::Setpoint sp = controller(m[k++ & 1023U], 0.030F);
        benchmark::DoNotOptimize(sp);
    }
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_OaControllerStep);

template <class Pipeline>
void run_pipeline(benchmark::State& state) {
    batdeck::host::SyntheticEcho echo(3);
    std::vector<std::array<batdeck::IqSample, 340>> frames(64);
    for (std::size_t n = 0; n < frames.size(); ++n) {
        echo(frames[n], 0.5F + 0.05F * static_cast<float>(n));
    }
    Pipeline p;
    for (int n = 0; n < 100; ++n) { (void)p.process(frames[static_cast<std::size_t>(n) & 63U]); }
    std::size_t k = 0;
    for (auto _ : state) {
        const batdeck::Detection d = p.process(frames[k++ & 63U]);
        benchmark::DoNotOptimize(d);
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(state.iterations() * 340);
}

void BM_ReferencePipelineFrame(benchmark::State& state) {
    run_pipeline<batdeck::reference_pipeline>(state);
}
void BM_AdaptivePipelineFrame(benchmark::State& state) {
    run_pipeline<batdeck::adaptive_pipeline>(state);
}
BENCHMARK(BM_ReferencePipelineFrame);
BENCHMARK(BM_AdaptivePipelineFrame);

}  // namespace

// SPDX-License-Identifier: Apache-2.0
// Per-component benchmarks: each stage of the chain run over one whole frame per iteration,
// on the same synthetic frames as pipeline_bench.cpp (cycled through the whole set). "Time" is
// nanoseconds per frame; items = samples per frame; `per_sample` is the time per sample.

#include <benchmark/benchmark.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>
#include <utility>
#include <vector>

#include "batdeck/batdeck.hpp"

namespace batdeck_bench {

// Defined in pipeline_bench.cpp: frames of `samples` I/Q pairs, one after the other; the
// number of frames is a power of two.
std::span<const batdeck::IqSample> iq_frames(std::size_t samples);

namespace {

constexpr std::size_t ringdown = batdeck::paper_ringdown_samples;

template <class Body>
void for_size(benchmark::State& state, Body&& body) {
    switch (state.range(0)) {  // NOLINT(bugprone-branch-clone): one instantiation each
        case 85: body(std::integral_constant<std::size_t, 85>{}); break;
        case 170: body(std::integral_constant<std::size_t, 170>{}); break;
        case 340: body(std::integral_constant<std::size_t, 340>{}); break;
        case 680: body(std::integral_constant<std::size_t, 680>{}); break;
        case 1360: body(std::integral_constant<std::size_t, 1360>{}); break;
        default: state.SkipWithError("no instantiation for this frame size"); break;
    }
}

void frame_sizes(benchmark::internal::Benchmark* b) {
    b->ArgName("N");
    for (const std::int64_t n : {85, 170, 340, 680, 1360}) { b->Arg(n); }
    b->Complexity(benchmark::oN);
}

void count_samples(benchmark::State& state, std::size_t n) {
    const auto samples = static_cast<std::int64_t>(n);
    state.SetComplexityN(samples);
    state.SetItemsProcessed(state.iterations() * samples);
    state.counters["per_sample"] =
        benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate |
                                                       benchmark::Counter::kInvert);
}

/// The stage inputs derived from the I/Q frames: what each component sees inside the
/// reference chain.
template <std::size_t N>
struct Inputs {
    std::span<const batdeck::IqSample> iq;
    std::vector<batdeck::Mag16> mag16;     // to_mag16(sqrtf magnitude), the EMA's input
    std::vector<float> mag;                // sqrtf magnitude in LSB
    std::vector<batdeck::Mag16> filtered;  // reference pipeline output, 0 inside the mask

    Inputs() : iq(iq_frames(N)), mag16(iq.size()), mag(iq.size()), filtered(iq.size()) {
        const batdeck::SqrtfMagnitude m{};
        for (std::size_t k = 0; k < iq.size(); ++k) {
            mag[k] = m(iq[k]);
            mag16[k] = batdeck::to_mag16(mag[k]);
        }
        // Two passes over the set so the slow-time state is settled, keep the second.
        batdeck::EchoPipeline<N> p;
        for (int pass = 0; pass < 2; ++pass) {
            for (std::size_t f = 0; f < iq.size() / N; ++f) {
                (void)p.process(iq.subspan(f * N, N));
                const auto v = p.tracked_values();
                for (std::size_t k = 0; k < v.size(); ++k) {
                    filtered[f * N + ringdown + k] = v[k];
                }
            }
        }
    }
};

template <std::size_t N>
const Inputs<N>& inputs() {
    static const Inputs<N> in;
    return in;
}

// ---------------------------------------------------------------------------------------
// IQ -> magnitude over a frame, written to an output array.

template <class Magnitude>
void magnitude(benchmark::State& state) {
    for_size(state, [&state](auto size) {
        constexpr std::size_t n = decltype(size)::value;
        const auto& in = inputs<n>();
        const std::size_t wrap = in.iq.size() / n - 1;
        const Magnitude mag{};
        std::array<typename Magnitude::value_type, n> out{};
        std::size_t f = 0;
        for (auto _ : state) {
            const batdeck::IqSample* frame = in.iq.data() + f * n;
            for (std::size_t k = 0; k < n; ++k) { out[k] = mag(frame[k]); }
            benchmark::DoNotOptimize(out.data());
            benchmark::ClobberMemory();
            f = (f + 1) & wrap;
        }
        count_samples(state, n);
    });
}

void BM_ExactMagnitude(benchmark::State& state) { magnitude<batdeck::ExactMagnitude>(state); }
void BM_SqrtfMagnitude(benchmark::State& state) { magnitude<batdeck::SqrtfMagnitude>(state); }
void BM_AlphaMaxBetaMin(benchmark::State& state) { magnitude<batdeck::AlphaMaxBetaMin>(state); }

// ---------------------------------------------------------------------------------------
// Fast-time box K_f = 3 over a frame of magnitudes (reset at the start of each frame, as the
// pipeline does).

template <class T>
void box(benchmark::State& state) {
    for_size(state, [&state](auto size) {
        constexpr std::size_t n = decltype(size)::value;
        const auto& in = inputs<n>();
        const std::size_t wrap = in.iq.size() / n - 1;
        const T* src = nullptr;
        if constexpr (std::is_same_v<T, float>) {
            src = in.mag.data();
        } else {
            src = in.mag16.data();
        }
        batdeck::FastTimeBox<T, 3> filter;
        std::array<T, n> out{};
        std::size_t f = 0;
        for (auto _ : state) {
            const T* x = src + f * n;
            filter.reset();
            for (std::size_t k = 0; k < n; ++k) { out[k] = filter(x[k]); }
            benchmark::DoNotOptimize(out.data());
            benchmark::ClobberMemory();
            f = (f + 1) & wrap;
        }
        count_samples(state, n);
    });
}

void BM_FastTimeBoxMag16(benchmark::State& state) { box<batdeck::Mag16>(state); }
void BM_FastTimeBoxFloat(benchmark::State& state) { box<float>(state); }

// ---------------------------------------------------------------------------------------
// Slow-time EMA K_s = 3 over a frame (state of N values persisting across frames).

template <class T>
void ema(benchmark::State& state) {
    for_size(state, [&state](auto size) {
        constexpr std::size_t n = decltype(size)::value;
        const auto& in = inputs<n>();
        const std::size_t wrap = in.iq.size() / n - 1;
        const T* src = nullptr;
        if constexpr (std::is_same_v<T, float>) {
            src = in.mag.data();
        } else {
            src = in.mag16.data();
        }
        batdeck::SlowTimeEma<T, n, 3> filter;
        benchmark::DoNotOptimize(&filter);
        std::size_t f = 0;
        for (auto _ : state) {
            const T* x = src + f * n;
            for (std::size_t k = 0; k < n; ++k) { (void)filter(k, x[k]); }
            filter.end_frame();
            benchmark::DoNotOptimize(filter.data());
            benchmark::ClobberMemory();
            f = (f + 1) & wrap;
        }
        count_samples(state, n);
    });
}

void BM_SlowTimeEmaMag16(benchmark::State& state) { ema<batdeck::Mag16>(state); }
void BM_SlowTimeEmaFloat(benchmark::State& state) { ema<float>(state); }

// ---------------------------------------------------------------------------------------
// First-peak scan over a filtered frame from sample 20. With the real threshold (6000 LSB)
// it stops at the echo, which sweeps over the frame; "FullScan" uses a threshold nothing
// exceeds, the cost of a "no target" frame.

template <bool FullScan>
void ranger(benchmark::State& state) {
    for_size(state, [&state](auto size) {
        constexpr std::size_t n = decltype(size)::value;
        const auto& in = inputs<n>();
        const std::size_t wrap = in.iq.size() / n - 1;
        batdeck::FirstPeakRanger<batdeck::Mag16> scan{
            FullScan ? static_cast<batdeck::Mag16>(0xFFFFU)
                     : batdeck::to_mag16(batdeck::paper_threshold)};
        benchmark::DoNotOptimize(&scan);
        std::size_t f = 0;
        for (auto _ : state) {
            const std::span<const batdeck::Mag16> frame(in.filtered.data() + f * n, n);
            std::size_t first = scan(frame, ringdown);
            benchmark::DoNotOptimize(first);
            benchmark::ClobberMemory();
            f = (f + 1) & wrap;
        }
        count_samples(state, n);
    });
}

void BM_FirstPeakRanger(benchmark::State& state) { ranger<false>(state); }
void BM_FirstPeakRangerFullScan(benchmark::State& state) { ranger<true>(state); }

}  // namespace
}  // namespace batdeck_bench

using namespace batdeck_bench;  // NOLINT(google-build-using-namespace): registration only
BENCHMARK(BM_ExactMagnitude)->Apply(frame_sizes);
BENCHMARK(BM_SqrtfMagnitude)->Apply(frame_sizes);
BENCHMARK(BM_AlphaMaxBetaMin)->Apply(frame_sizes);
BENCHMARK(BM_FastTimeBoxMag16)->Apply(frame_sizes);
BENCHMARK(BM_FastTimeBoxFloat)->Apply(frame_sizes);
BENCHMARK(BM_SlowTimeEmaMag16)->Apply(frame_sizes);
BENCHMARK(BM_SlowTimeEmaFloat)->Apply(frame_sizes);
BENCHMARK(BM_FirstPeakRanger)->Apply(frame_sizes);
BENCHMARK(BM_FirstPeakRangerFullScan)->Apply(frame_sizes);

// SPDX-License-Identifier: Apache-2.0
// Whole-chain benchmarks: the reference pipeline (SIMD kernel and portable loop), its kernels
// on their own, other pipeline configurations, and the plain hand-written loop of the same
// chain they are compared with. Also the synthetic frames every benchmark of this binary uses.
//
// Every benchmark processes one frame per iteration, cycling through a fixed set of
// pre-generated frames (174080 samples per set: 2048 frames of 85 samples ... 128 of 1360),
// so "Time" is nanoseconds per frame; items = samples per frame, and the `per_sample`
// counter is the time per sample. See bench/README.md.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <map>
#include <numbers>
#include <random>
#include <span>
#include <type_traits>
#include <utility>
#include <vector>

#include "batdeck/batdeck.hpp"

namespace batdeck_bench {

/// Consecutive synthetic measurements of `samples` I/Q pairs each, generated once per size
/// with a fixed seed; the number of frames (size() / samples) is a power of two, at least 64.
/// Used by components_bench.cpp as well.
std::span<const batdeck::IqSample> iq_frames(std::size_t samples);

namespace {

constexpr std::size_t ringdown = batdeck::paper_ringdown_samples;

/// Gaussian numbers from std::mt19937 (whose output the standard fixes) with our own
/// Box-Muller, so the frames are the same with every standard library.
class Gauss {
public:
    explicit Gauss(std::uint32_t seed) : gen_(seed) {}
    /// Uniform in (0, 1).
    double uniform() { return (static_cast<double>(gen_() >> 8U) + 0.5) * (1.0 / 16777216.0); }
    double normal() {
        const double r = std::sqrt(-2.0 * std::log(uniform()));
        return r * std::cos(2.0 * std::numbers::pi * uniform());
    }

private:
    std::mt19937 gen_;
};

/// Frames per set: a power of two (the frame index wraps with a mask), at least 64, and at
/// least 2^17 samples in all. Cycling through fewer samples lets the branch predictor learn
/// the whole set by heart at small N, which no drone ever sees (measured with 64 frames: the
/// alpha-max-beta-min pipeline's data-dependent branch cost 2.4 ns per sample at N = 85 and
/// 6.1 ns at N = 1360). 2048 * 85 = ... = 128 * 1360 = 174080 samples, 680 KiB of I/Q, so
/// every size also sees the same cache footprint (L2).
std::size_t frames_for(std::size_t n) {
    return std::max<std::size_t>(64, std::bit_ceil((std::size_t{1} << 17U) / n));
}

std::int16_t to_int16(double v) {
    const double r = std::round(v);
    // +-32767: keeps (-32768)² + (-32768)² (the only int32 overflow of i² + q²) out of the
    // plain loop, which squares in int as hand-written code does.
    return static_cast<std::int16_t>(r > 32767.0 ? 32767.0 : (r < -32767.0 ? -32767.0 : r));
}

/// The synthetic recording (see bench/README.md, "Input"):
/// - noise: I and Q Gaussian with sigma = 1700 / sqrt(pi / 2), so the magnitude is Rayleigh
///   with mean 1700 LSB (the paper's noise floor);
/// - ringdown: a coherent tone of 30000 LSB decaying with tau = 6.7 samples (about 1500 LSB,
///   i.e. inside the noise, at sample 20), clipping at full scale in the first samples;
/// - one echo per frame: Gaussian envelope (sigma 2.5 samples, about the 8-sample transmit
///   burst at N = 4), peak 16000 .. 26000 LSB, random carrier phase, its centre sweeping from
///   sample R + 8 to N - 10 and back over the set (an obstacle approaching and receding;
///   about 1.2 samples per frame at N = 340, i.e. 1.6 cm per measurement, well within a
///   Crazyflie's speed), so the first crossing lands everywhere in the frame.
std::vector<batdeck::IqSample> generate(std::size_t n) {
    Gauss rng(0xBA7DECU + static_cast<std::uint32_t>(n));
    const double sigma = 1700.0 / std::sqrt(std::numbers::pi / 2.0);
    const auto lo = static_cast<double>(ringdown + 8);
    const auto hi = static_cast<double>(n - 10);
    const std::size_t frames = frames_for(n);
    std::vector<batdeck::IqSample> out(frames * n);
    for (std::size_t f = 0; f < frames; ++f) {
        const double half = static_cast<double>(frames) / 2.0;
        const auto ff = static_cast<double>(f);
        const double sweep = f < frames / 2 ? ff / half : (2.0 * half - ff) / half;
        const double centre = lo + (hi - lo) * sweep;
        const double peak = 16000.0 + 10000.0 * rng.uniform();
        const double echo_phase = 2.0 * std::numbers::pi * rng.uniform();
        const double ring_phase = 0.3 + 0.2 * rng.uniform();
        for (std::size_t k = 0; k < n; ++k) {
            const auto t = static_cast<double>(k);
            const double ring = 30000.0 * std::exp(-t / 6.7);
            const double u = (t - centre) / 2.5;
            const double echo = peak * std::exp(-0.5 * u * u);
            const double pr = ring_phase + 0.4 * t;
            const double pe = echo_phase + 0.6 * t;
            const double i = sigma * rng.normal() + ring * std::cos(pr) + echo * std::cos(pe);
            const double q = sigma * rng.normal() + ring * std::sin(pr) + echo * std::sin(pe);
            out[f * n + k] = batdeck::IqSample{to_int16(q), to_int16(i)};
        }
    }
    return out;
}

// ---------------------------------------------------------------------------------------
// Sizes: every benchmark is one family with Args 85 .. 1360, so Google Benchmark fits the
// complexity over them; each Arg runs its own template instantiation (sizes are template
// parameters of the library).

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

/// Items = samples (items_per_second), and the time per sample as its own column.
void count_samples(benchmark::State& state, std::size_t n) {
    const auto samples = static_cast<std::int64_t>(n);
    state.SetComplexityN(samples);
    state.SetItemsProcessed(state.iterations() * samples);
    state.counters["per_sample"] =
        benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate |
                                                       benchmark::Counter::kInvert);
}

template <std::size_t N>
std::span<const batdeck::IqSample, N> frame(std::span<const batdeck::IqSample> set, std::size_t f) {
    return set.subspan(f * N).template first<N>();
}

// ---------------------------------------------------------------------------------------
// The plain hand-written loop of the same chain: what one writes without the library.
// float sqrt of (float)(i*i + q*q) through std::sqrt (with errno semantics, as default
// flags give), float EMA state updated with a division y = ((K - 1) y + x) / K, and the
// first crossing above 6000 LSB after the 20-sample ringdown. `Begin` = 0 runs the whole
// frame (state for every sample); `Begin` = 20 skips the masked samples as the library does.

template <std::size_t N, std::size_t Begin>
class PlainChain {
public:
    struct Result {
        int index;
        float distance_m;
    };

    Result process(const batdeck::IqSample* frame) noexcept {
        constexpr float k = 3.0F;
        int first = -1;
        for (std::size_t s = Begin; s < N; ++s) {
            const int i = frame[s].i;
            const int q = frame[s].q;
            const float m = std::sqrt(static_cast<float>(i * i + q * q));
            y_[s] = ((k - 1.0F) * y_[s] + m) / k;
            if (first < 0 && s >= 20 && y_[s] > 6000.0F) { first = static_cast<int>(s); }
        }
        // 13.72 mm per sample, minus the 4-sample CIC delay (50 kHz, N = 4, 343 m/s).
        const float d = first < 0 ? 0.0F : static_cast<float>(first - 4) * 0.01372F;
        return {first, d};
    }

private:
    std::array<float, N> y_{};
};

template <std::size_t Begin>
void plain_loop(benchmark::State& state) {
    for_size(state, [&state](auto size) {
        constexpr std::size_t n = decltype(size)::value;
        const auto set = iq_frames(n);
        const std::size_t wrap = set.size() / n - 1;
        PlainChain<n, Begin> chain;
        benchmark::DoNotOptimize(&chain);
        std::size_t f = 0;
        for (auto _ : state) {
            auto r = chain.process(set.data() + f * n);
            benchmark::DoNotOptimize(r);
            benchmark::ClobberMemory();
            f = (f + 1) & wrap;
        }
        count_samples(state, n);
    });
}

void BM_PlainLoop(benchmark::State& state) { plain_loop<0>(state); }
void BM_PlainLoopSkipMask(benchmark::State& state) { plain_loop<ringdown>(state); }

// ---------------------------------------------------------------------------------------
// Library pipelines. The object persists across iterations: the slow-time EMA carries from
// one frame to the next, as on the drone.

template <std::size_t N, class Magnitude, class Value, std::size_t Ks, std::size_t Kf>
using Pipeline = batdeck::EchoPipeline<N, Magnitude, Value, Ks, Kf, ringdown>;

template <template <std::size_t> class Make, bool Portable>
void pipeline(benchmark::State& state) {
    for_size(state, [&state](auto size) {
        constexpr std::size_t n = decltype(size)::value;
        const auto set = iq_frames(n);
        const std::size_t wrap = set.size() / n - 1;
        typename Make<n>::type p;
        benchmark::DoNotOptimize(&p);
        std::size_t f = 0;
        for (auto _ : state) {
            batdeck::Detection d =
                Portable ? p.process_portable(frame<n>(set, f)) : p.process(frame<n>(set, f));
            benchmark::DoNotOptimize(d);
            benchmark::ClobberMemory();
            f = (f + 1) & wrap;
        }
        count_samples(state, n);
    });
}

template <std::size_t N>
struct Reference {  // batdeck::reference_pipeline for N = 340
    using type = Pipeline<N, batdeck::SqrtfMagnitude, batdeck::Mag16, 3, 1>;
};
static_assert(std::is_same_v<Reference<340>::type, batdeck::reference_pipeline>);
template <std::size_t N>
struct ReferenceFloat {  // batdeck::reference_float_pipeline for N = 340
    using type = Pipeline<N, batdeck::SqrtfMagnitude, float, 3, 1>;
};
static_assert(std::is_same_v<ReferenceFloat<340>::type, batdeck::reference_float_pipeline>);
template <std::size_t N>
struct Box3 {  // the paper's evaluated K_f = 3
    using type = Pipeline<N, batdeck::SqrtfMagnitude, batdeck::Mag16, 3, 3>;
};
template <std::size_t N>
struct Exact {  // driver-exact magnitude
    using type = Pipeline<N, batdeck::ExactMagnitude, batdeck::Mag16, 3, 1>;
};
template <std::size_t N>
struct Amb {  // alpha-max-beta-min magnitude
    using type = Pipeline<N, batdeck::AlphaMaxBetaMin, batdeck::Mag16, 3, 1>;
};

// The reference pipeline on on-sensor amplitudes (floor |iq| of the same 340-sample frames, what
// CH_OUTPUT_AMP delivers): its kernel and its portable loop.
template <bool Portable>
void amplitude_pipeline(benchmark::State& state) {
    constexpr std::size_t n = 340;
    static const std::vector<std::uint16_t> set = [] {
        const auto iq = iq_frames(n);
        std::vector<std::uint16_t> a(iq.size());
        const batdeck::ExactMagnitude magnitude{};
        for (std::size_t k = 0; k < iq.size(); ++k) { a[k] = magnitude(iq[k]); }
        return a;
    }();
    const std::size_t wrap = set.size() / n - 1;
    batdeck::reference_pipeline p;
    benchmark::DoNotOptimize(&p);
    std::size_t f = 0;
    for (auto _ : state) {
        const std::span<const std::uint16_t> frame(set.data() + f * n, n);
        batdeck::Detection d = Portable ? p.process_portable(frame) : p.process(frame);
        benchmark::DoNotOptimize(d);
        benchmark::ClobberMemory();
        f = (f + 1) & wrap;
    }
    count_samples(state, n);
}

void BM_ReferencePipeline(benchmark::State& state) { pipeline<Reference, false>(state); }
void BM_ReferencePipelineAmplitudes(benchmark::State& state) { amplitude_pipeline<false>(state); }
void BM_ReferencePipelineAmplitudesPortable(benchmark::State& state) {
    amplitude_pipeline<true>(state);
}
void BM_ReferencePipelinePortable(benchmark::State& state) { pipeline<Reference, true>(state); }
void BM_FloatPipeline(benchmark::State& state) { pipeline<ReferenceFloat, false>(state); }
void BM_PipelineBox3(benchmark::State& state) { pipeline<Box3, false>(state); }
void BM_PipelineExactMagnitude(benchmark::State& state) { pipeline<Exact, false>(state); }
void BM_PipelineAlphaMaxBetaMin(benchmark::State& state) { pipeline<Amb, false>(state); }

// ---------------------------------------------------------------------------------------
// The x86 kernels of the reference chain on their own (no frame checks, no Detection):
// `process()` picks AVX2 at run time when the CPU has it, else SSE2.

#if defined(BATDECK_ARCH_SSE2)
enum class Kernel { sse2, avx2 };

template <Kernel K>
void kernel(benchmark::State& state) {
#if defined(BATDECK_HAS_AVX2_KERNEL)
    if (K == Kernel::avx2 && !batdeck::kernel_sse2::cpu_has_avx2()) {
        state.SkipWithError("this CPU has no AVX2");
        return;
    }
#else
    if (K == Kernel::avx2) {
        state.SkipWithError("built without the AVX2 kernel");
        return;
    }
#endif
    for_size(state, [&state](auto size) {
        constexpr std::size_t n = decltype(size)::value;
        constexpr std::size_t tracked = n - ringdown;
        const auto set = iq_frames(n);
        const std::size_t wrap = set.size() / n - 1;
        const batdeck::Mag16 threshold = batdeck::to_mag16(batdeck::paper_threshold);
        std::array<batdeck::Mag16, tracked> ema{};
        benchmark::DoNotOptimize(ema.data());
        std::size_t f = 0;
        for (auto _ : state) {
            const batdeck::IqSample* in = set.data() + f * n + ringdown;
            std::size_t first = 0;
            if constexpr (K == Kernel::sse2) {
                first =
                    batdeck::kernel_sse2::sqrtf_ema<3, tracked>(in, ema.data(), true, threshold);
            } else {
#if defined(BATDECK_HAS_AVX2_KERNEL)
                first = batdeck::kernel_sse2::sqrtf_ema_avx2<3, tracked>(in, ema.data(), true,
                                                                         threshold);
#endif
            }
            benchmark::DoNotOptimize(first);
            benchmark::ClobberMemory();
            f = (f + 1) & wrap;
        }
        count_samples(state, n);
    });
}

void BM_KernelSse2(benchmark::State& state) { kernel<Kernel::sse2>(state); }
void BM_KernelAvx2(benchmark::State& state) { kernel<Kernel::avx2>(state); }
#endif

// ---------------------------------------------------------------------------------------
// The target check in one benchmark: batches of 64 frames through the reference pipeline
// and then the same 64 frames through the plain loop, interleaved and timed separately, so
// clock changes and other load during the run hit both alike. The batches walk through the
// whole frame set. Counters: mean ns per frame of each and their ratio plain / reference;
// and the ratio of the fastest batch of each (`best_plain_over_ref`), which a preempted
// batch on a busy machine cannot distort.

void BM_ReferenceVsPlain_340(benchmark::State& state) {
    constexpr std::size_t n = 340;
    constexpr std::size_t batch = 64;
    using clock = std::chrono::steady_clock;
    const auto set = iq_frames(n);
    const std::size_t batches = set.size() / n / batch;
    batdeck::reference_pipeline p;
    PlainChain<n, 0> plain;
    benchmark::DoNotOptimize(&p);
    benchmark::DoNotOptimize(&plain);
    clock::duration ref_time{};
    clock::duration plain_time{};
    clock::duration ref_best = clock::duration::max();
    clock::duration plain_best = clock::duration::max();
    std::size_t b = 0;
    for (auto _ : state) {
        const std::size_t first = b * batch;
        const auto t0 = clock::now();
        for (std::size_t f = first; f < first + batch; ++f) {
            batdeck::Detection d = p.process(frame<n>(set, f));
            benchmark::DoNotOptimize(d);
            benchmark::ClobberMemory();
        }
        const auto t1 = clock::now();
        for (std::size_t f = first; f < first + batch; ++f) {
            auto r = plain.process(set.data() + f * n);
            benchmark::DoNotOptimize(r);
            benchmark::ClobberMemory();
        }
        const auto t2 = clock::now();
        ref_time += t1 - t0;
        plain_time += t2 - t1;
        ref_best = std::min(ref_best, t1 - t0);
        plain_best = std::min(plain_best, t2 - t1);
        b = b + 1 == batches ? 0 : b + 1;
    }
    const double frames = static_cast<double>(state.iterations()) * static_cast<double>(batch);
    const double ref_ns = std::chrono::duration<double, std::nano>(ref_time).count() / frames;
    const double plain_ns = std::chrono::duration<double, std::nano>(plain_time).count() / frames;
    state.counters["ref_ns_per_frame"] = ref_ns;
    state.counters["plain_ns_per_frame"] = plain_ns;
    state.counters["plain_over_ref"] = ref_ns > 0.0 ? plain_ns / ref_ns : 0.0;
    if (state.iterations() > 0 && ref_best.count() > 0) {
        state.counters["best_plain_over_ref"] =
            static_cast<double>(plain_best.count()) / static_cast<double>(ref_best.count());
    }
    state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(2 * batch * n));
}

}  // namespace

std::span<const batdeck::IqSample> iq_frames(std::size_t samples) {
    static std::map<std::size_t, std::vector<batdeck::IqSample>> cache;
    std::vector<batdeck::IqSample>& set = cache[samples];
    if (set.empty()) { set = generate(samples); }
    return set;
}

}  // namespace batdeck_bench

// Registration order is the report order (after components_bench.cpp, which links first):
// the reference pipeline, then what it is compared with.
using namespace batdeck_bench;  // NOLINT(google-build-using-namespace): registration only
BENCHMARK(BM_ReferencePipeline)->Apply(frame_sizes);
BENCHMARK(BM_ReferencePipelinePortable)->Apply(frame_sizes);
BENCHMARK(BM_ReferencePipelineAmplitudes);
BENCHMARK(BM_ReferencePipelineAmplitudesPortable);
#if defined(BATDECK_ARCH_SSE2)
BENCHMARK(BM_KernelSse2)->Apply(frame_sizes);
BENCHMARK(BM_KernelAvx2)->Apply(frame_sizes);
#endif
BENCHMARK(BM_PlainLoop)->Apply(frame_sizes);
BENCHMARK(BM_PlainLoopSkipMask)->Apply(frame_sizes);
BENCHMARK(BM_FloatPipeline)->Apply(frame_sizes);
BENCHMARK(BM_PipelineBox3)->Apply(frame_sizes);
BENCHMARK(BM_PipelineExactMagnitude)->Apply(frame_sizes);
BENCHMARK(BM_PipelineAlphaMaxBetaMin)->Apply(frame_sizes);
BENCHMARK(BM_ReferenceVsPlain_340);

// SPDX-License-Identifier: Apache-2.0
// A whole recording through a pipeline in C++: the baseline of the Python module's
// process_recording (bench/python_recording_bench.py runs these and compares). The bundled
// recording (examples/data/synthetic-flight.log, 200 I/Q frames) is repeated 50 times, 10,000
// frames per iteration, frame after frame as batdeck.ReferencePipeline().process_recording does;
// "Time" is per recording, the `per_frame` counter per frame.

#include <benchmark/benchmark.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "batdeck/batdeck.hpp"

namespace {

constexpr std::size_t repeats = 50;

const std::vector<batdeck::IqSample>& recording() {
    static const std::vector<batdeck::IqSample> frames = [] {
        std::vector<batdeck::IqSample> all;
        const auto path = std::filesystem::path(__FILE__).parent_path().parent_path() / "examples" /
                          "data" / "synthetic-flight.log";
        // the rows of the I/Q log: t_s,q0,i0,q1,i1,... (the module reads it with the host's
        // reader; the frames are the same)
        std::ifstream in(path);
        std::vector<batdeck::IqSample> one;
        for (std::string line; std::getline(in, line);) {
            if (line.empty() || line[0] == '#') { continue; }
            std::istringstream row(line);
            std::string field;
            std::getline(row, field, ',');  // the timestamp
            std::vector<std::int16_t> v;
            while (std::getline(row, field, ',')) {
                v.push_back(static_cast<std::int16_t>(std::stoi(field)));
            }
            for (std::size_t k = 0; k + 1 < v.size(); k += 2) { one.push_back({v[k], v[k + 1]}); }
        }
        for (std::size_t r = 0; r < repeats; ++r) { all.insert(all.end(), one.begin(), one.end()); }
        return all;
    }();
    return frames;
}

template <class Pipeline>
void BM_Recording(benchmark::State& state) {
    const auto& all = recording();
    const std::size_t n = Pipeline::sample_count();
    const std::size_t frames = all.size() / n;
    if (frames == 0) {
        state.SkipWithError("examples/data/synthetic-flight.log not found");
        return;
    }
    for (auto _ : state) {
        Pipeline p;
        std::size_t targets = 0;
        for (std::size_t f = 0; f < frames; ++f) {
            const batdeck::Detection d =
                p.process(std::span<const batdeck::IqSample>(all.data() + f * n, n));
            targets += d.has_target() ? 1U : 0U;
        }
        benchmark::DoNotOptimize(targets);
    }
    state.counters["frames"] = static_cast<double>(frames);
    state.counters["per_frame"] = benchmark::Counter(static_cast<double>(frames),
                                                     benchmark::Counter::kIsIterationInvariantRate |
                                                         benchmark::Counter::kInvert);
}

BENCHMARK_TEMPLATE(BM_Recording, batdeck::reference_pipeline)->Name("BM_RecordingReference");
BENCHMARK_TEMPLATE(BM_Recording, batdeck::adaptive_pipeline)->Name("BM_RecordingAdaptive");

}  // namespace

#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""The Python module's whole-recording call against the same loop in C++, in one run.

    PYTHONPATH=build/dev/python /usr/bin/python3 bench/python_recording_bench.py \\
        build/dev/bench/batdeck_bench

Runs the C++ baseline (bench/recording_bench.cpp: the bundled recording repeated 50 times, 10,000
I/Q frames, through reference_pipeline and adaptive_pipeline) with Google Benchmark, then times
batdeck.ReferencePipeline().process_recording and batdeck.AdaptivePipeline().process_recording on
the same frames (the least CPU time of several runs, against the least of Google Benchmark's
repetitions), and frame-by-frame process() calls. Prints nanoseconds per frame and the ratios to C++. A measurement, not a test.
"""

import json
import pathlib
import subprocess
import sys
import time

import numpy as np

import batdeck

ROOT = pathlib.Path(__file__).resolve().parents[1]
REPEATS = 50  # as recording_bench.cpp


def best_ns_per_frame(call, frames, runs=5):
    best = float("inf")
    for _ in range(runs):
        t0 = time.thread_time_ns()  # CPU time, as Google Benchmark's rates (a shared machine)
        call()
        best = min(best, time.thread_time_ns() - t0)
    return best / frames


def main(argv):
    if len(argv) != 2:
        sys.exit(__doc__)
    bench = argv[1]
    raw = subprocess.run([bench, "--benchmark_filter=BM_Recording", "--benchmark_format=json",
                          "--benchmark_repetitions=5"],
                         check=True, capture_output=True, text=True).stdout
    cpp = {}  # the least CPU time per frame of the repetitions, ns
    for b in json.loads(raw)["benchmarks"]:
        if b.get("run_type") == "iteration":
            ns = b["per_frame"] * 1e9
            cpp[b["run_name"]] = min(cpp.get(b["run_name"], ns), ns)
    rec = batdeck.read_recording(ROOT / "examples" / "data" / "synthetic-flight.log")
    frames = np.ascontiguousarray(np.tile(rec.frames, (REPEATS, 1, 1)))
    n = len(frames)
    rows = []
    for name, cls, key in (("reference", batdeck.ReferencePipeline, "BM_RecordingReference"),
                           ("adaptive", batdeck.AdaptivePipeline, "BM_RecordingAdaptive")):
        whole = best_ns_per_frame(lambda: cls().process_recording(frames), n)

        def one_by_one():
            p = cls()
            for f in frames:
                p.process(f)

        single = best_ns_per_frame(one_by_one, n, runs=3)
        rows.append((name, cpp[key], whole, single))
    print(f"{n} frames of 340 I/Q pairs (the bundled recording x {REPEATS})")
    print(f"{'pipeline':<10} {'C++ ns/frame':>13} {'process_recording':>18} {'ratio':>6} "
          f"{'process() per frame':>20} {'ratio':>6}")
    for name, c, whole, single in rows:
        print(f"{name:<10} {c:>13.0f} {whole:>18.0f} {whole / c:>6.2f} {single:>20.0f} "
              f"{single / c:>6.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))

#!/usr/bin/env bash
# Measures batdeck's figures and writes them into docs/results.md, each between its markers
#   <!-- results: NAME begin ... -->  ...  <!-- results: NAME end -->
# (the Cortex-M4 section between the cost report's own markers, written by scripts/m4-cost.sh)
# with the command that produced it and the machine it ran on, so that the page cannot go stale
# and no other file needs to repeat a figure.
#
#   scripts/results.sh            host benchmarks and simulator speed (a few minutes)
#   scripts/results.sh m4         the Cortex-M4 cost report (scripts/m4-cost.sh, deterministic)
#   scripts/results.sh host sim   any of: m4, host, sim (simulator speed), python (the Python
#                                 module against the same loop in C++), explore (the paper's
#                                 Table I: 100 flights x 2 sensors x 2 detectors x 3 seeds, and
#                                 the README's in-flight line from it;
#                                 about 13 min on one core), detectors (what the seeded tests
#                                 print: the detectors' rates, here and in the README, the
#                                 real-sensor profile, the cross-talk phantoms; ctest
#                                 results.tests_current checks them), spatial (100 flights x 3
#                                 seeds x 4 sensor configurations, the README's line, the
#                                 paths; about 40 min on one core)
#
# BATDECK_JOBS (default 2) sets the build's and explore's threads.
#
# Timed figures (host, sim) are benchmark runs (Google Benchmark, Release, no -march flags); on a
# shared machine read the ratios, which are measured in the same run.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
JOBS="${BATDECK_JOBS:-2}"
PY=/usr/bin/python3
[ -x "$PY" ] || PY=python3
PAGE=docs/results.md
OUT=build/dev/results
mkdir -p "$OUT"

sections=("$@")
[ "${#sections[@]}" -eq 0 ] && sections=(host sim)

machine() {
    local cpu rev
    cpu=$(lscpu 2>/dev/null | sed -n 's/^Model name:[[:space:]]*//p' | head -n 1)
    rev=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
    if ! git diff --quiet HEAD -- include host sim tools bench python 2>/dev/null; then
        rev="$rev + local changes"
    fi
    printf '%s, %s cores, %s, load average %s; batdeck %s (commit %s)' "${cpu:-unknown CPU}" \
        "$(nproc)" "$(${CXX:-g++} --version | head -n 1)" "$(cut -d' ' -f1-3 /proc/loadavg)" \
        "$(sed -n 's/^#define BATDECK_VERSION_STRING "\(.*\)"/\1/p' include/batdeck/version.hpp)" \
        "$rev"
}

# write_section NAME FILE: replaces the text between NAME's markers in the page with FILE
write_section() {
    "$PY" scripts/results_pages.py write "$PAGE" "$1" "$2"
}

bench_build() {
    cmake --preset dev >/dev/null
    cmake --build --preset dev --target "$@" -j "$JOBS" >/dev/null
}

# bench_table JSON BASELINE: a Markdown table of the benchmarks (smallest CPU time over the
# repetitions, which interference can only increase) with the ratio to the BASELINE row of the
# same run; benchmarks that report ratio counters show those instead of a time
bench_table() {
    "$PY" - "$1" "$2" <<'EOF'
import json, sys
data = json.load(open(sys.argv[1]))
baseline = sys.argv[2]
to_ns = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}


def ns(b):
    return b["cpu_time"] * to_ns[b.get("time_unit", "ns")]


best, order = {}, []
for b in data["benchmarks"]:
    if b.get("run_type") == "aggregate":
        continue
    name = b.get("run_name", b["name"])
    if name not in best:
        order.append(name)
        best[name] = b
    elif ns(b) < ns(best[name]):
        best[name] = b
ratio_keys = ("plain_over_ref", "best_plain_over_ref")

base = next((best[n] for n in order if n == baseline or n.startswith(baseline + "/")), None)
print(f"| benchmark | CPU time | / `{baseline}` |" if base else "| benchmark | CPU time |")
print("|---|---:|---:|" if base else "|---|---:|")
notes = []
for n in order:
    b = best[n]
    counters = [(k, b[k]) for k in ratio_keys if k in b]
    if counters:
        notes.append(f"`{n}`: " + ", ".join(f"{k} = {v:.2f}" for k, v in counters))
        continue
    t, unit = b["cpu_time"], b.get("time_unit", "ns")
    cell = f"| `{n}` | {t:,.1f} {unit} |"
    if base:
        r = ns(b) / ns(base)
        cell += f" {r:.2f} |" if r >= 0.01 else f" {r:.1e} |"
    print(cell)
if notes:
    print()
    print("Ratios measured inside one benchmark (interleaved batches): " + "; ".join(notes) + ".")
EOF
}

run_bench() {  # run_bench NAME EXECUTABLE FILTER BASELINE DESCRIPTION
    local name=$1 exe=$2 filter=$3 baseline=$4 what=$5
    local json="$OUT/$name.json" body="$OUT/$name.md"
    "$exe" --benchmark_filter="$filter" --benchmark_repetitions=3 \
        --benchmark_format=json --benchmark_out="$json" --benchmark_out_format=json >/dev/null
    {
        echo "$what"
        echo
        echo "Command: \`scripts/results.sh $name\`, i.e. \`$exe\` with"
        echo "\`--benchmark_filter='$filter' --benchmark_repetitions=3\`"
        echo "(the smallest CPU time of the three). Machine: $(machine); $(date -u +%Y-%m-%d)."
        echo
        bench_table "$json" "$baseline"
    } >"$body"
    write_section "$name" "$body"
}

for section in "${sections[@]}"; do
    case "$section" in
        m4)
            # the cost report writes its own section of the page (deterministic counts)
            bash scripts/m4-cost.sh
            ;;
        host)
            bench_build batdeck_bench
            run_bench host build/dev/bench/batdeck_bench \
                'BM_ReferencePipeline/N:340$|BM_KernelAvx2/N:340$|BM_KernelSse2/N:340$|BM_ReferencePipelinePortable/N:340$|BM_PlainLoop/N:340$|BM_ReferencePipelineFrame|BM_AdaptivePipelineFrame|BM_OaControllerStep|BM_ReferenceVsPlain_340' \
                'BM_ReferencePipeline/N:340' \
                "One 340-sample frame per iteration (the synthetic frames of \`bench/pipeline_bench.cpp\` and \`bench/controller_bench.cpp\`, [bench/README.md](../bench/README.md)); ratios against the reference pipeline of the same run."
            ;;
        sim)
            bench_build batdeck_bench
            run_bench sim build/dev/bench/batdeck_bench 'SimFlightMinute|SimEchoFrame' 'SimFlightMinute/0' \
                "One simulated flight minute at 33 Hz with the full echo model in the built-in office (\`SimFlightMinute/0\`: ultrasound, \`/1\`: laser ToF) and one ultrasound measurement (\`SimEchoFrame\`), on one core; the target is a flight minute in at most 1 s."
            ;;
        python)
            bench_build batdeck_bench batdeck_python
            body="$OUT/python.md"
            PYTHONPATH=build/dev/python "$PY" bench/python_recording_bench.py \
                build/dev/bench/batdeck_bench >"$OUT/python.txt"
            {
                echo "The Python module's calls against the same loop in C++ (\`bench/recording_bench.cpp\`,"
                echo "Google Benchmark) on the same frames, CPU time against CPU time."
                echo
                echo "Command: \`scripts/results.sh python\`, i.e. \`PYTHONPATH=build/dev/python $PY"
                echo "bench/python_recording_bench.py build/dev/bench/batdeck_bench\` (the least CPU time of"
                echo "several runs). Machine: $(machine); $(date -u +%Y-%m-%d)."
                echo
                "$PY" - "$OUT/python.txt" <<'EOF'
import sys
lines = open(sys.argv[1], encoding="utf-8").read().splitlines()
print(lines[0] + ".")
print()
print("| pipeline | C++ ns/frame | `process_recording` ns/frame | ratio | `process()` per frame, ns | ratio |")
print("|---|---:|---:|---:|---:|---:|")
for line in lines[2:]:
    f = line.split()
    if len(f) == 6:
        print(f"| {f[0]} | {int(f[1]):,} | {int(f[2]):,} | {f[3]} | {int(f[4]):,} | {f[5]} |")
EOF
            } >"$body"
            write_section python "$body"
            ;;
        detectors)
            bench_build batdeck_tests
            "$PY" scripts/results_tests.py --tests build/dev/tests/batdeck_tests
            ;;
        spatial)
            # 100 flights x 3 seeds x 4 configurations, the paths (the cross-talk phantoms are a
            # seeded test's: section detectors)
            bench_build batdeck-sim
            dirs=()
            for seed in 1 2 3; do
                dirs+=("$OUT/spatial-$seed")
                build/dev/tools/batdeck-sim explore --flights 100 --seed "$seed" --jobs "$JOBS" \
                    --sensors us-front us-x4 us-front+multiranger us-x2+tof --no-pictures \
                    --out "$OUT/spatial-$seed" >"$OUT/spatial-$seed.txt"
            done
            "$PY" scripts/results_spatial.py flights "${dirs[@]}" --stamp "$(machine); $(date -u +%Y-%m-%d)"
            # the paths as scripts/demo.sh flies them; the picture is the README's
            build/dev/tools/batdeck-sim explore --flights 4 --max-time 90 --seed 1 --out "$OUT/paths" \
                --sensors us-front us-front+multiranger us-x4 us-x2+tof >"$OUT/paths.txt"
            "$PY" scripts/results_spatial.py paths "$OUT/paths"
            cp "$OUT/paths/paths-sensors.png" docs/spatial-paths.png
            ;;
        explore)
            bench_build batdeck-sim
            body="$OUT/explore.md"
            {
                echo "Command: \`scripts/results.sh explore\`, i.e. for S = 1, 2, 3:"
                echo "\`batdeck-sim explore --flights 100 --sensor both --detector both --seed S --no-pictures\`."
                echo "Machine: $(machine); $(date -u +%Y-%m-%d). The figures do not depend on the machine (a seed"
                echo "repeats a run exactly)."
                for seed in 1 2 3; do
                    dir="$OUT/explore-$seed"
                    build/dev/tools/batdeck-sim explore --flights 100 --sensor both --detector both \
                        --seed "$seed" --jobs "$JOBS" --no-pictures --out "$dir" >"$dir.txt"
                    echo
                    echo "#### Seed $seed"
                    echo
                    # from the run's report.md: each sensor's time / distance until crash, and
                    # the comparison of the detectors on the same flights
                    "$PY" - "$dir/report.md" <<'EOF'
import re, sys
text = open(sys.argv[1], encoding="utf-8").read()
for m in re.finditer(r"^### Random exploration, (.*?)\n.*?^\*\*(Time / distance until crash.*?)\*\*$",
                     text, re.S | re.M):
    print(f"- {m.group(1)}: {m.group(2)}")
m = re.search(r"^### Fixed vs adaptive detector on the same flights\n.*?\n(\|.*?)\n\n", text,
              re.S | re.M)
if m:
    print()
    print(m.group(1).replace("|reported - true|", "\\|reported - true\\|"))
EOF
                done
            } >"$body"
            write_section explore "$body"
            # the README's in-flight line: every metric of the same runs, both detectors
            "$PY" scripts/results_flight.py
            ;;
        *)
            echo "results.sh: unknown section '$section' (m4, host, sim, python, explore, detectors, spatial)" >&2
            exit 2
            ;;
    esac
done

#!/usr/bin/env bash
# Measures batdeck's figures and writes them into docs/results.md, each between its markers
#   <!-- results: NAME begin ... -->  ...  <!-- results: NAME end -->
# with the command that produced it and the machine it ran on, so that the page cannot go stale
# and no other file needs to repeat a figure.
#
#   scripts/results.sh            host benchmarks and simulator speed (a few minutes)
#   scripts/results.sh m4         the Cortex-M4 cost report (scripts/m4-cost.sh, deterministic)
#   scripts/results.sh host sim   any of: m4, host, sim (simulator speed), explore (the paper's
#                                 Table I: 100 flights x 2 sensors x 2 detectors x 3 seeds; long)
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
    local cpu
    cpu=$(lscpu 2>/dev/null | sed -n 's/^Model name:[[:space:]]*//p' | head -n 1)
    printf '%s, %s cores, %s, load average %s' "${cpu:-unknown CPU}" "$(nproc)" \
        "$(${CXX:-g++} --version | head -n 1)" "$(cut -d' ' -f1-3 /proc/loadavg)"
}

# write_section NAME FILE: replaces the text between NAME's markers in the page with FILE
write_section() {
    "$PY" - "$PAGE" "$1" "$2" <<'EOF'
import sys
page, name, body_file = sys.argv[1:]
begin = f"<!-- results: {name} begin (written by scripts/results.sh, do not edit) -->"
end = f"<!-- results: {name} end -->"
text = open(page, encoding="utf-8").read()
if begin not in text or end not in text:
    sys.exit(f"results.sh: {page} has no '{name}' markers")
head, rest = text.split(begin, 1)
_, tail = rest.split(end, 1)
body = open(body_file, encoding="utf-8").read().strip("\n")
open(page, "w", encoding="utf-8").write(f"{head}{begin}\n{body}\n{end}{tail}")
EOF
    echo "results.sh: wrote section '$1' of $PAGE"
}

bench_build() {
    cmake --preset dev >/dev/null
    cmake --build --preset dev --target "$@" -j "$JOBS" >/dev/null
}

# bench_table JSON: a Markdown table of the benchmarks (smallest CPU time over the repetitions,
# which interference can only increase) with the ratio to the first row
bench_table() {
    "$PY" - "$1" <<'EOF'
import json, sys
data = json.load(open(sys.argv[1]))
best = {}
order = []
for b in data["benchmarks"]:
    if b.get("run_type") == "aggregate":
        continue
    name = b["run_name"] if "run_name" in b else b["name"]
    t = b["cpu_time"]
    unit = b.get("time_unit", "ns")
    if name not in best:
        order.append(name)
        best[name] = (t, unit, b)
    elif t < best[name][0]:
        best[name] = (t, unit, b)
first = best[order[0]][0]
print("| benchmark | CPU time | / first row |")
print("|---|---:|---:|")
for n in order:
    t, unit, _ = best[n]
    print(f"| `{n}` | {t:,.1f} {unit} | {t / first:.2f} |")
extra = [(n, k, v) for n in order for k, v in best[n][2].items()
         if k in ("plain_over_ref", "best_plain_over_ref")]
if extra:
    print()
    print("Counters: " + "; ".join(f"`{n}` {k} = {v:.2f}" for n, k, v in extra) + ".")
EOF
}

run_bench() {  # run_bench NAME EXECUTABLE FILTER DESCRIPTION
    local name=$1 exe=$2 filter=$3 what=$4
    local json="$OUT/$name.json" body="$OUT/$name.md"
    "$exe" --benchmark_filter="$filter" --benchmark_repetitions=3 \
        --benchmark_format=json --benchmark_out="$json" --benchmark_out_format=json >/dev/null
    {
        echo "$what"
        echo
        echo "Command: \`scripts/results.sh $name\` (\`$exe --benchmark_filter='$filter'"
        echo "--benchmark_repetitions=3\`; the smallest CPU time of the three). Machine: $(machine);"
        echo "$(date -u +%Y-%m-%d)."
        echo
        bench_table "$json"
    } >"$body"
    write_section "$name" "$body"
}

for section in "${sections[@]}"; do
    case "$section" in
        m4)
            body="$OUT/m4.md"
            {
                echo "Command: \`scripts/m4-cost.sh\` (GCC $(arm-none-eabi-gcc -dumpversion) \`-Os\` with the"
                echo "Crazyflie's flags, \`qemu-system-arm -M netduinoplus2\` $(qemu-system-arm --version | head -n 1 | sed 's/.*version //'),"
                echo "a TCG plugin that counts executed instructions: deterministic, the same on every machine;"
                echo "instructions, not cycles). $(date -u +%Y-%m-%d)."
                echo
                bash scripts/m4-cost.sh
            } >"$body"
            write_section m4 "$body"
            ;;
        host)
            bench_build batdeck_bench
            run_bench host build/dev/bench/batdeck_bench \
                'BM_ReferencePipeline/N:340$|BM_KernelAvx2/N:340$|BM_KernelSse2/N:340$|BM_ReferencePipelinePortable/N:340$|BM_PlainLoop/N:340$|BM_ReferencePipelineFrame|BM_AdaptivePipelineFrame|BM_OaControllerStep|BM_ReferenceVsPlain_340' \
                "One 340-sample frame per iteration (the synthetic set of \`bench/pipeline_bench.cpp\`, bench/README.md), reference pipeline first."
            ;;
        sim)
            bench_build batdeck_bench
            run_bench sim build/dev/bench/batdeck_bench 'SimFlightMinute|SimEchoFrame' \
                "One simulated flight minute at 33 Hz with the full echo model in the built-in office (\`SimFlightMinute/0\`: ultrasound, \`/1\`: laser ToF) and one ultrasound measurement (\`SimEchoFrame\`), on one core; the target is a flight minute in at most 1 s."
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
                        --seed "$seed" --no-pictures --out "$dir" >"$dir.txt"
                    echo
                    echo "#### Seed $seed"
                    echo
                    sed -n '/^|/p' "$dir.txt"
                done
            } >"$body"
            write_section explore "$body"
            ;;
        *)
            echo "results.sh: unknown section '$section' (m4, host, sim, explore)" >&2
            exit 2
            ;;
    esac
done

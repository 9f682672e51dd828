#!/usr/bin/env bash
# Cost report of batdeck on the emulated Cortex-M4F (a benchmark command, not a test):
# instructions executed per 340-sample frame for each component and for the reference pipeline +
# controller, a plain float loop for comparison, the adaptive pipeline + controller (first frame,
# start-up, steady state) over its own golden sequence, flash and RAM of both pipelines +
# controller, the worst stack depths, and a check that no division instruction sits in a
# per-sample loop.
#
#   scripts/m4-cost.sh            (builds preset m4, the QEMU plugin, runs, prints the table and
#                                  writes it into docs/results.md, the one page of figures)
#   scripts/m4-cost.sh --check    (the same, but docs/results.md must already hold these
#                                  figures: what scripts/test.sh runs)
#   BATDECK_M4_BUILD=build/mine scripts/m4-cost.sh   (preset m4 in another build directory)
#
# Exit status 1 when a budget of bench/m4/budgets.json is exceeded (or, with --check, when the
# results page's figures are stale).
#
# The counts come from a QEMU TCG plugin (bench/m4/insn_count_plugin.c, built here with the host
# C compiler) that counts every executed guest instruction between marker stores of the image
# bench/m4/cost_main.cpp. They are instructions, not cycles (VSQRT/VDIV take 14 cycles on the M4
# and flash has wait states).
set -euo pipefail

CHECK=()
if [ "${1:-}" = "--check" ]; then
    CHECK=(--check-readme)
elif [ -n "${1:-}" ]; then
    echo "usage: scripts/m4-cost.sh [--check]" >&2
    exit 2
fi

cd "$(dirname "${BASH_SOURCE[0]}")/.."
JOBS="${BATDECK_JOBS:-2}"
BUILD="${BATDECK_M4_BUILD:-build/m4}"
OUT="$BUILD/m4-cost"

bash scripts/setup-debian.sh >/dev/null
cmake --preset m4 -B "$BUILD" >/dev/null
cmake --build "$BUILD" -j "$JOBS" \
    --target batdeck_m4_cost batdeck_m4_footprint batdeck_m4_footprint_adaptive \
    batdeck_m4_footprint_base >/dev/null

mkdir -p "$OUT"
CC_HOST="${CC:-cc}"
"$CC_HOST" -shared -fPIC -O2 -std=c11 -Wall -Wextra -Werror \
    -o "$OUT/libbatdeck_insn_count.so" bench/m4/insn_count_plugin.c

IMAGE="$BUILD/bench/m4/batdeck_m4_cost.elf"
BASE=$(arm-none-eabi-nm "$IMAGE" | awk '$3 == "batdeck_cost_markers" { print $1 }')
if [ -z "$BASE" ]; then
    echo "m4-cost: batdeck_cost_markers not found in $IMAGE" >&2
    exit 1
fi

rm -f "$OUT/counts.txt"
timeout 300 qemu-system-arm -M netduinoplus2 -nographic -monitor none \
    -semihosting-config enable=on,target=native \
    -plugin "$OUT/libbatdeck_insn_count.so,base=0x$BASE,out=$OUT/counts.txt,runs=$OUT/runs.txt" \
    -kernel "$IMAGE" >"$OUT/image.txt" 2>&1 || {
    echo "m4-cost: the cost image failed:" >&2
    cat "$OUT/image.txt" >&2
    exit 1
}

python3 bench/m4/cost_report.py \
    --counts "$OUT/counts.txt" --runs "$OUT/runs.txt" --image-output "$OUT/image.txt" \
    --footprint "$BUILD/bench/m4/batdeck_m4_footprint.elf" \
    --footprint-base "$BUILD/bench/m4/batdeck_m4_footprint_base.elf" \
    --footprint-adaptive "$BUILD/bench/m4/batdeck_m4_footprint_adaptive.elf" \
    --objdump arm-none-eabi-objdump --size arm-none-eabi-size \
    --budgets bench/m4/budgets.json --readme docs/results.md "${CHECK[@]}"

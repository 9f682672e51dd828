#!/usr/bin/env bash
# Fuzzes every recording reader with libFuzzer (Clang, ASan + UBSan) for a bounded time.
#
#   scripts/fuzz.sh [reader...]        readers: amplitude_csv iq_csv batdeck_log truth_csv (default: all)
#   BATDECK_FUZZ_SECONDS=60            seconds per reader (-max_total_time)
#   BATDECK_JOBS=2                     parallel build jobs
#
# Configures a separate build tree, build/fuzz (CXX=clang++, only the fuzz targets), and runs
# each target on a working copy of its seed corpus (tests/fuzz/corpus/<reader>/ is only read;
# new inputs go to build/fuzz/corpus/<reader>/). Crash, leak, UB and timeout reproducers are
# written to build/fuzz/artifacts/<reader>/. Exits non-zero when any reader failed.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT="$(pwd)"
BUILD="$ROOT/build/fuzz"
SECS="${BATDECK_FUZZ_SECONDS:-60}"
JOBS="${BATDECK_JOBS:-2}"
ALL_READERS=(amplitude_csv iq_csv batdeck_log truth_csv)
if [ "$#" -gt 0 ]; then READERS=("$@"); else READERS=("${ALL_READERS[@]}"); fi

if ! command -v clang++ >/dev/null 2>&1; then
    echo "[fuzz] error: clang++ not found (Debian: apt-get install clang libclang-rt-14-dev)" >&2
    exit 1
fi

# A tree configured with another compiler cannot be switched in place: start it afresh.
if [ -f "$BUILD/CMakeCache.txt" ] && ! grep -q '^CMAKE_CXX_COMPILER:[A-Z]*=.*clang' "$BUILD/CMakeCache.txt"; then
    echo "[fuzz] $BUILD was configured with another compiler: removing it"
    rm -rf "$BUILD"
fi

echo "[fuzz] configure $BUILD"
CXX=clang++ cmake -S "$ROOT" -B "$BUILD" \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DBATDECK_BUILD_FUZZERS=ON \
    -DBATDECK_BUILD_TESTS=OFF \
    -DBATDECK_BUILD_BENCHMARKS=OFF \
    -DBATDECK_BUILD_EXAMPLES=OFF \
    -DBATDECK_INSTALL=OFF

targets=()
for r in "${READERS[@]}"; do targets+=("batdeck_fuzz_$r"); done
echo "[fuzz] build ${targets[*]}"
cmake --build "$BUILD" -j "$JOBS" --target "${targets[@]}"

failed=()
for r in "${READERS[@]}"; do
    exe="$(find "$BUILD" -type f -name "batdeck_fuzz_$r" -perm -u+x -print -quit)"
    if [ -z "$exe" ]; then
        echo "[fuzz] error: batdeck_fuzz_$r was not built" >&2
        failed+=("$r")
        continue
    fi
    seeds="$ROOT/tests/fuzz/corpus/$r"
    work="$BUILD/corpus/$r"
    artifacts="$BUILD/artifacts/$r"
    mkdir -p "$work" "$artifacts"
    [ -d "$seeds" ] && cp -R "$seeds/." "$work/"
    dict=()
    [ -f "$ROOT/tests/fuzz/$r.dict" ] && dict=("-dict=$ROOT/tests/fuzz/$r.dict")
    echo "[fuzz] run $r for ${SECS}s ($(find "$work" -type f | wc -l) inputs in $work)"
    set +e
    ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}" \
    UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}" \
        "$exe" "${dict[@]}" -max_total_time="$SECS" -timeout=10 -rss_limit_mb=2048 \
        -max_len=8192 -print_final_stats=1 -artifact_prefix="$artifacts/" "$work" \
        >"$BUILD/$r.log" 2>&1
    rc=$?
    set -e
    grep -E '^(#[0-9]+[[:space:]]+DONE|Done [0-9]+ runs|stat::number_of_executed_units|stat::peak_rss_mb)' \
        "$BUILD/$r.log" || true
    if [ "$rc" -ne 0 ]; then
        echo "[fuzz] FAILED: $r (exit $rc); log $BUILD/$r.log, reproducers in $artifacts:" >&2
        tail -n 40 "$BUILD/$r.log" >&2
        failed+=("$r")
    else
        echo "[fuzz] ok: $r"
    fi
done

if [ "${#failed[@]}" -ne 0 ]; then
    echo "[fuzz] failed readers: ${failed[*]}" >&2
    exit 1
fi
echo "[fuzz] all readers survived ${SECS}s each"

#!/usr/bin/env bash
# Full check: dependencies, Release build + ctest (preset dev), Cortex-M4 cross build + ctest under
# QEMU (preset m4), the M4 cost budgets (scripts/m4-cost.sh --check: bench/m4/budgets.json, and the
# figures of docs/results.md current), ASan/UBSan build + ctest (preset asan), clang-format
# check. Exits non-zero on the first failure.
#   BATDECK_CLANG_TIDY=1   also run clang-tidy over every header (slow; off by default)
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
JOBS="${BATDECK_JOBS:-2}"

banner() {
    printf '\n==============================================================================\n'
    printf '== %s\n' "$*"
    printf '==============================================================================\n'
}

fail() {
    banner "FAILED: $*"
    exit 1
}

banner "setup: Debian packages"
bash scripts/setup-debian.sh || fail "setup-debian.sh"

banner "dev (Release): configure"
cmake --preset dev || fail "configure dev"
banner "dev (Release): build"
cmake --build --preset dev -j "$JOBS" || fail "build dev"
banner "dev (Release): ctest"
ctest --preset dev || fail "ctest dev"

banner "m4 (Cortex-M4F bare-metal images, -Os): configure"
cmake --preset m4 || fail "configure m4"
banner "m4 (Cortex-M4F bare-metal images, -Os): build"
cmake --build --preset m4 -j "$JOBS" || fail "build m4"
banner "m4 (Cortex-M4F images under qemu-system-arm -M netduinoplus2): ctest"
ctest --preset m4 || fail "ctest m4"
banner "m4 cost report: emulated instruction counts and flash against bench/m4/budgets.json"
bash scripts/m4-cost.sh --check || fail "m4 cost budgets or stale figures (scripts/m4-cost.sh)"

banner "crazyflie app: firmware-independent C++ for the M4 with the Crazyflie's flags"
bash examples/crazyflie/ci/check.sh || fail "crazyflie app check"

banner "asan (Debug + ASan/UBSan): configure"
cmake --preset asan || fail "configure asan"
banner "asan (Debug + ASan/UBSan): build"
cmake --build --preset asan -j "$JOBS" || fail "build asan"
banner "asan (Debug + ASan/UBSan): ctest"
ctest --preset asan || fail "ctest asan"

banner "fuzz: libFuzzer over every recording reader (${BATDECK_FUZZ_SECONDS:-60} s each)"
bash scripts/fuzz.sh || fail "fuzz"

banner "clang-format --dry-run --Werror"
dirs=()
for d in include host sim tools tests bench examples; do
    [ -d "$d" ] && dirs+=("$d")
done
files=()
if [ "${#dirs[@]}" -ne 0 ]; then
    while IFS= read -r -d '' f; do
        files+=("$f")
    done < <(find "${dirs[@]}" -type f \( -name '*.hpp' -o -name '*.cpp' \) -print0 | sort -z)
fi
if [ "${#files[@]}" -eq 0 ]; then
    echo "no C++ sources to check"
else
    clang-format --dry-run --Werror "${files[@]}" || fail "clang-format (fix: clang-format -i <files>)"
    echo "clang-format: ${#files[@]} files formatted correctly"
fi

if [ "${BATDECK_CLANG_TIDY:-0}" = 1 ]; then
    banner "clang-tidy (headers, via build/dev compile_commands.json)"
    mapfile -t tidy_sources < <(find build/dev/tests/header_check -name '*.hpp.cpp' | sort)
    if [ "${#tidy_sources[@]}" -ne 0 ]; then
        clang-tidy -p build/dev --quiet --warnings-as-errors='*' "${tidy_sources[@]}" \
            || fail "clang-tidy"
    fi
fi

banner "all checks passed"

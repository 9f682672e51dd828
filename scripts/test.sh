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

# step TITLE COMMAND...: a banner, then COMMAND; its failure stops the check with TITLE
step() {
    local title=$1
    shift
    banner "$title"
    "$@" || fail "$title"
}

# presets PRESET TITLE: configure, build and ctest one CMake preset
preset() {
    step "$2: configure" cmake --preset "$1"
    step "$2: build" cmake --build --preset "$1" -j "$JOBS"
    step "$2: ctest" ctest --preset "$1"
}

step "setup: Debian packages" bash scripts/setup-debian.sh
preset dev "dev (Release)"
preset m4 "m4 (Cortex-M4F bare-metal images, -Os; ctest under qemu-system-arm -M netduinoplus2)"
step "m4 cost report: emulated instruction counts and flash against bench/m4/budgets.json" \
    bash scripts/m4-cost.sh --check
step "crazyflie app: firmware-independent C++ for the M4 with the Crazyflie's flags" \
    bash examples/crazyflie/ci/check.sh
preset asan "asan (Debug + ASan/UBSan)"
step "fuzz: libFuzzer over every recording reader (${BATDECK_FUZZ_SECONDS:-60} s each)" \
    bash scripts/fuzz.sh

banner "clang-format --dry-run --Werror"
dirs=()
for d in include host sim tools tests bench examples python; do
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

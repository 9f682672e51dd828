#!/usr/bin/env bash
# Installs batdeck's build and test dependencies on Debian 12 (bookworm). Idempotent: it runs
# apt-get (update + install) only when a package is missing. Needs root (or sudo) in that case.
set -euo pipefail

# One list, easy to extend.
PACKAGES=(
    cmake
    g++
    make
    python3
    libgtest-dev
    googletest
    libbenchmark-dev
    clang
    clang-format
    clang-tidy
    libclang-rt-14-dev
    libeigen3-dev
    libcli11-dev
    libfmt-dev
    nlohmann-json3-dev
    # batdeck-sim's pictures (cairo, PNG) and their font
    libcairo2-dev
    libfontconfig-dev
    pkg-config
    fonts-dejavu-core
    # the Python module (python/) and its tests, the plotting example (examples/python/)
    python3-dev
    python3-numpy
    pybind11-dev
    python3-pytest
    python3-matplotlib
    # Cortex-M4 (STM32F405) cross build and emulation: preset m4, scripts/m4-cost.sh
    gcc-arm-none-eabi
    libnewlib-arm-none-eabi
    libstdc++-arm-none-eabi-newlib
    qemu-system-arm
    # the API reference (docs/Doxyfile.in: target batdeck_docs, ctest docs.api_reference)
    doxygen
)

is_installed() {
    dpkg -s "$1" 2>/dev/null | grep -q '^Status: install ok installed$'
}

missing=()
for pkg in "${PACKAGES[@]}"; do
    is_installed "$pkg" || missing+=("$pkg")
done

if [ "${#missing[@]}" -eq 0 ]; then
    echo "[setup] all ${#PACKAGES[@]} packages are installed"
    exit 0
fi

echo "[setup] installing: ${missing[*]}"
if [ "$(id -u)" -eq 0 ]; then
    SUDO=()
elif command -v sudo >/dev/null 2>&1; then
    SUDO=(sudo)
else
    echo "[setup] error: missing packages and not root (run as root or install sudo)" >&2
    exit 1
fi

export DEBIAN_FRONTEND=noninteractive
"${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -q
"${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
    "${missing[@]}"

still=()
for pkg in "${missing[@]}"; do
    is_installed "$pkg" || still+=("$pkg")
done
if [ "${#still[@]}" -ne 0 ]; then
    echo "[setup] error: still missing after apt-get install: ${still[*]}" >&2
    exit 1
fi
echo "[setup] done"

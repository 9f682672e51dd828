#!/usr/bin/env bash
# Builds and runs the batdeck demo (Release, build/dev). Arguments go to batdeck-demo.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
JOBS="${BATDECK_JOBS:-2}"

bash scripts/setup-debian.sh
cmake --preset dev >/dev/null
cmake --build --preset dev --target batdeck-demo -j "$JOBS"
exec build/dev/examples/batdeck-demo "$@"

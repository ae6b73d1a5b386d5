#!/usr/bin/env bash
# Configures and builds flockmap (Release) into build/ (override with FLOCKMAP_BUILD_DIR).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${FLOCKMAP_BUILD_DIR:-$root/build}
"$root/scripts/deps.sh"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DFLOCKMAP_WERROR=ON >/dev/null
cmake --build "$build" -j "$(nproc)"

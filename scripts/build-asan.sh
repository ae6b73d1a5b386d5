#!/usr/bin/env bash
# Configures and builds with AddressSanitizer and UBSan (FLOCKMAP_SANITIZE=address) what the
# tests labelled asan need (target asan_tests) into build-asan/, beside build/ (override with
# FLOCKMAP_ASAN_BUILD_DIR). scripts/test.sh runs them: ctest --test-dir build-asan -L asan.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${FLOCKMAP_ASAN_BUILD_DIR:-${FLOCKMAP_BUILD_DIR:-$root/build}-asan}
"$root/scripts/deps.sh"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DFLOCKMAP_WERROR=ON \
  -DFLOCKMAP_SANITIZE=address >/dev/null
cmake --build "$build" -j "$(nproc)" --target asan_tests

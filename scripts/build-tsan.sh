#!/usr/bin/env bash
# Configures and builds with ThreadSanitizer (FLOCKMAP_SANITIZE=thread) what the DDS tests
# labelled tsan need (target tsan_tests) into build-tsan/, beside build/ (override with
# FLOCKMAP_TSAN_BUILD_DIR). scripts/test.sh runs them: ctest --test-dir build-tsan -L tsan.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${FLOCKMAP_TSAN_BUILD_DIR:-${FLOCKMAP_BUILD_DIR:-$root/build}-tsan}
"$root/scripts/deps.sh"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DFLOCKMAP_WERROR=ON \
  -DFLOCKMAP_SANITIZE=thread >/dev/null
cmake --build "$build" -j "$(nproc)" --target tsan_tests

#!/usr/bin/env bash
# Configures with clang++-14 and FLOCKMAP_FUZZ and builds the libFuzzer targets and their seed
# corpus (target fuzz_tests) into build-fuzz/, beside build/ (override with
# FLOCKMAP_FUZZ_BUILD_DIR). scripts/test.sh runs them: ctest --test-dir build-fuzz -L fuzz.
# Warnings are not errors here: the gcc build (scripts/build.sh) holds the code to -Werror, and
# another compiler's new warnings must not keep the fuzzers from running.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${FLOCKMAP_FUZZ_BUILD_DIR:-${FLOCKMAP_BUILD_DIR:-$root/build}-fuzz}
"$root/scripts/deps.sh" --tests
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DFLOCKMAP_WERROR=OFF \
  -DCMAKE_CXX_COMPILER=clang++-14 -DFLOCKMAP_FUZZ=ON >/dev/null
cmake --build "$build" -j "$(nproc)" --target fuzz_tests

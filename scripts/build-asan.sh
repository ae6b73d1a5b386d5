#!/usr/bin/env bash
# Configures with clang-14, AddressSanitizer and UBSan (FLOCKMAP_SANITIZE=address) and the
# libFuzzer targets (FLOCKMAP_FUZZ), and builds what the tests labelled asan and fuzz need
# (targets asan_tests and fuzz_tests) into build-asan/, beside build/ (override with
# FLOCKMAP_ASAN_BUILD_DIR). One tree for both: the libraries are compiled once, instrumented
# for ASan, UBSan and the fuzzer's coverage. scripts/test.sh runs them:
# ctest --test-dir build-asan -L 'asan|fuzz'.
# Warnings are not errors here: the gcc build (scripts/build.sh) holds the code to -Werror, and
# another compiler's new warnings must not keep the sanitizer tests from running.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${FLOCKMAP_ASAN_BUILD_DIR:-${FLOCKMAP_BUILD_DIR:-$root/build}-asan}
"$root/scripts/deps.sh" --tests
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DFLOCKMAP_WERROR=OFF \
  -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
  -DFLOCKMAP_SANITIZE=address -DFLOCKMAP_FUZZ=ON >/dev/null
cmake --build "$build" -j "$(nproc)" --target asan_tests fuzz_tests

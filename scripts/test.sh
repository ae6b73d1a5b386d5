#!/usr/bin/env bash
# The whole test suite: installs what is missing, builds, builds the container image if it is
# out of date (scripts/images.sh), and runs every test through ctest; then builds the DDS
# processes again with ThreadSanitizer and runs the tests labelled tsan on them, then with
# clang, AddressSanitizer and UBSan the processes for the tests of hostile input (label asan)
# and the libFuzzer targets (label fuzz) (README, "Testing").
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${FLOCKMAP_BUILD_DIR:-$root/build}
tsan_build=${FLOCKMAP_TSAN_BUILD_DIR:-$build-tsan}
asan_build=${FLOCKMAP_ASAN_BUILD_DIR:-$build-asan}
"$root/scripts/deps.sh" --tests
"$root/scripts/build.sh"
# The container image the container test runs (built again only if its sources changed).
"$root/scripts/images.sh"
# Tests labelled `unstable` are known to fail under load and are run on their own (README).
ctest --test-dir "$build" --output-on-failure --timeout 900 -j "$(nproc)" -LE unstable
FLOCKMAP_TSAN_BUILD_DIR=$tsan_build "$root/scripts/build-tsan.sh"
ctest --test-dir "$tsan_build" --output-on-failure -L tsan
FLOCKMAP_ASAN_BUILD_DIR=$asan_build "$root/scripts/build-asan.sh"
ctest --test-dir "$asan_build" --output-on-failure -j "$(nproc)" -L 'asan|fuzz'

#!/usr/bin/env bash
# The whole test suite: installs what is missing, builds, builds the container image if it is
# out of date (scripts/images.sh), and runs every test through ctest; then builds the DDS
# processes again with ThreadSanitizer and runs the tests labelled tsan on them, then the
# libFuzzer targets with clang (label fuzz), and with FLOCKMAP_TEST_ASAN=1 last the processes
# again with AddressSanitizer and UBSan for the tests of hostile input (label asan) (README,
# "Testing").
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${FLOCKMAP_BUILD_DIR:-$root/build}
tsan_build=${FLOCKMAP_TSAN_BUILD_DIR:-$build-tsan}
asan_build=${FLOCKMAP_ASAN_BUILD_DIR:-$build-asan}
fuzz_build=${FLOCKMAP_FUZZ_BUILD_DIR:-$build-fuzz}
"$root/scripts/deps.sh" --tests
"$root/scripts/build.sh"
# The container image the container test runs (built again only if its sources changed).
"$root/scripts/images.sh"
# Tests labelled `unstable` are known to fail under load and are run on their own (README).
ctest --test-dir "$build" --output-on-failure --timeout 900 -j "$(nproc)" -LE unstable
FLOCKMAP_TSAN_BUILD_DIR=$tsan_build "$root/scripts/build-tsan.sh"
ctest --test-dir "$tsan_build" --output-on-failure -L tsan
FLOCKMAP_FUZZ_BUILD_DIR=$fuzz_build "$root/scripts/build-fuzz.sh"
ctest --test-dir "$fuzz_build" --output-on-failure -j "$(nproc)" -L fuzz
# The AddressSanitizer build of the processes and its tests (label asan) would add about ten
# minutes on 2 cores, most of it the build (README, "Testing"): only with FLOCKMAP_TEST_ASAN=1.
if [[ ${FLOCKMAP_TEST_ASAN:-0} == 1 ]]; then
  FLOCKMAP_ASAN_BUILD_DIR=$asan_build "$root/scripts/build-asan.sh"
  ctest --test-dir "$asan_build" --output-on-failure -j "$(nproc)" -L asan
fi

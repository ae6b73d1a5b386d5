#!/usr/bin/env bash
# The whole test suite: installs what is missing, builds, and runs every test through ctest.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${FLOCKMAP_BUILD_DIR:-$root/build}
"$root/scripts/deps.sh" --tests
"$root/scripts/build.sh"
cd "$build"
# Tests labelled `unstable` are known to fail under load and are run on their own (README).
ctest --output-on-failure --timeout 900 -j "$(nproc)" -LE unstable

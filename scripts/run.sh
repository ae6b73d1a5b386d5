#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs the swarm on the default (paper)
# scenario, leaving a results folder under results/. Extra arguments go to `flockmap sim`,
# e.g. scripts/run.sh --agents 20 --out results/twenty
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${FLOCKMAP_BUILD_DIR:-$root/build}
"$root/scripts/build.sh"
cd "$root"
exec "$build/bin/flockmap" sim "$@"

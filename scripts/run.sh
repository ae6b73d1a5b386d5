#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs the swarm on the default (paper)
# scenario as separate processes over DDS (`flockmap run`), leaving a results folder under
# results/. Extra arguments go to `flockmap run`, e.g. scripts/run.sh --agents 20.
#
# `flockmap run` keeps DDS on 127.0.0.1 by itself (the localhost profile); this script also
# runs it inside a private network namespace with only loopback (scripts/netns-run), so
# nothing can leave this computer whatever the options say.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${FLOCKMAP_BUILD_DIR:-$root/build}
"$root/scripts/build.sh"
cd "$root"
exec "$root/scripts/netns-run" "$build/bin/flockmap" run "$@"

#!/usr/bin/env bash
# Redraws the pictures the README shows (docs/images/) from a fresh default run of the
# reference swarm. Run it after a change that alters them (scenario, algorithms, plots).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${FLOCKMAP_BUILD_DIR:-$root/build}
"$root/scripts/build.sh"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$build/bin/flockmap" sim --out "$work/run" --quiet
mkdir -p "$root/docs/images"
for p in maps trajectories error tracking; do cp "$work/run/$p.png" "$root/docs/images/$p.png"; done
echo "docs/images/ redrawn from the default run (rmse $(python3 -c "import json;print(round(json.load(open('$work/run/metrics.json'))['rmse'],4))"))"

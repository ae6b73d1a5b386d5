#!/usr/bin/env bash
# In-process throughput of the reference swarm (`flockmap sim`): steps per second for the
# paper scenario (7 agents) and for 50 and 200 agents, each run to the end of its sweep,
# median of REPEATS runs (default 3). Prints a table; measures, asserts nothing.
# usage: bench/sim_throughput.sh [REPEATS]   (after scripts/build.sh)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
flockmap=${FLOCKMAP_BIN:-$root/build/bin/flockmap}
repeats=${1:-3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

printf "%-8s %7s %9s %12s %12s %10s %8s\n" agents steps cells wall_s steps_per_s rmse coverage
for n in 7 50 200; do
  walls=()
  for ((i = 0; i < repeats; i++)); do
    "$flockmap" sim --agents "$n" --out "$work/$n-$i" --quiet
    walls+=("$(python3 -c "import json;print(json.load(open('$work/$n-$i/metrics.json'))['wall_seconds'])")")
  done
  python3 - "$work/$n-0/metrics.json" "${walls[@]}" <<'PY'
import json, statistics, sys
m = json.load(open(sys.argv[1]))
wall = statistics.median(float(w) for w in sys.argv[2:])
cells = m["bus_samples"]["iterate_cells"]
print(f"{m['agents']:<8} {m['steps']:>7} {cells:>9} {wall:>12.3f} {m['steps'] / wall:>12.0f} "
      f"{m['rmse']:>10.4f} {m['coverage']:>8.3f}")
PY
done
echo "(cells: consensus cell-states sent over the in-memory bus in the run)"

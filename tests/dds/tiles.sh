#!/usr/bin/env bash
# Neighbour-only poses over DDS (docs/LOCALITY.md): 20 agents, 300 steps. The agents' pose
# writers are in the partitions of their tiles and move as the agents do; every 10th pose goes
# to everyone. map.csv, trajectories.csv and series.csv are byte-identical to sim; each agent
# received fewer poses than everyone's, and exactly the iterates of its neighbours (L per
# neighbour per sensing step, the neighbours taken from trajectories.csv); the writers
# evaluated the recipients' filter; the agents crossed tiles.
# usage (inside scripts/netns-run): tiles.sh BIN_DIR SOURCE_DIR DOMAIN
source "$(dirname "$0")/lib.sh"
bin=$1 src=$2 domain=$3
n=20 steps=300
short_scenario "$src" $steps "$work/s.yaml" || exit 1
"$bin/flockmap" sim --scenario "$work/s.yaml" --agents $n --out "$work/sim" --no-plots --quiet
"$bin/flockmap" run --scenario "$work/s.yaml" --agents $n --out "$work/run" --domain "$domain" \
  --no-plots --quiet
rc=$?
check "flockmap run with $n agents exits 0" test $rc -eq 0
((rc == 0)) || show_logs "$work/run"
for f in map.csv trajectories.csv series.csv; do
  check "$f is byte-identical to sim's" cmp "$work/sim/$f" "$work/run/$f"
done
figures=$(python3 - "$work/run" $n $steps <<'PY'
import csv, collections, json, sys
run, n, steps = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
rounds, r = 20, 1.2  # the paper scenario's L and comm_range
q = collections.defaultdict(dict)
with open(f"{run}/trajectories.csv") as f:
    for row in csv.DictReader(f):
        q[int(row["step"])][int(row["agent"])] = (float(row["x"]), float(row["y"]))
expected = collections.Counter()
for t in range(0, steps, 10):
    for i, (xi, yi) in q[t].items():
        for j, (xj, yj) in q[t].items():
            dx, dy = xi - xj, yi - yj
            if i != j and dx * dx + dy * dy <= r * r:
                expected[i] += rounds
poses = iterates_off = evaluations = moves = beacons_off = 0
low = high = None
for i in range(n):
    m = json.load(open(f"{run}/logs/agent-{i}.stats.json"))
    got = m["topics"]["flockmap/pose"]["received"]
    poses += got
    low = got if low is None else min(low, got)
    high = got if high is None else max(high, got)
    iterates_off += m["topics"]["flockmap/consensus"]["received"] != expected[i]
    evaluations += m["filter_evaluations"] > 0
    moves += m["tile_moves"]["writer"] + m["tile_moves"]["reader"]
    beacons_off += m["topics"]["flockmap/pose (beacon)"]["sent"] != steps // 10
print(poses / n, low, high, (n - 1) * steps, iterates_off, evaluations, moves, beacons_off)
PY
)
read -r mean low high all iterates_off evaluations moves beacons_off <<<"$figures"
check "the agents received $mean poses on average ($low to $high), fewer than everyone's $all" \
  python3 -c "import sys; sys.exit(0 if $mean < 0.9 * $all and $high <= $all else 1)"
check "every agent received exactly the iterates of its neighbours ($iterates_off did not)" \
  test "$iterates_off" -eq 0
check "every agent's writer evaluated the recipients' filter ($evaluations of $n)" test "$evaluations" -eq $n
check "the agents' tiles moved ($moves times)" test "$moves" -gt 0
check "each agent sent $((steps / 10)) beacons ($beacons_off did not)" test "$beacons_off" -eq 0
finish

#!/usr/bin/env bash
# What an agent receives, and what a round costs, for two builds side by side in one script
# run (old and new alternate, so machine drift hits both): for each agent count, `flockmap run`
# of the paper scenario shortened to STEPS and to STEPS/10 steps; the marginal cost per
# lock-step round (difference of wall times over difference of rounds), the consensus samples
# the agents received per sensing round, and the writers' filter evaluations; the poses the
# agents received and their CPU time (every thread) per agent-step; the drops of each build's
# runs, and whether every run of a size left the same map.csv (a run with a false drop ran
# another swarm). Medians of REPEATS runs. Measures and prints; asserts nothing.
#
# Every process here creates DDS participants: run it inside a private network namespace
#   scripts/netns-run bench/ab_delivery.sh OLD_BIN_DIR NEW_BIN_DIR [-n "7 20"] [-s STEPS] [-k REPEATS]
# OLD_ARGS and NEW_ARGS (environment): more `flockmap run` arguments for each side, for
# instance NEW_ARGS="--profile peers --peers 127.0.0.1" to compare UDP with shared memory.
# (a bin dir of a Release build: cmake -S . -B build-bench -G Ninja -DCMAKE_BUILD_TYPE=Release
# -DFLOCKMAP_BUILD_TESTS=OFF && cmake --build build-bench; one per commit, in a git worktree).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
if ! command -v ip >/dev/null || [ "$(ip -o link | awk -F': ' '{print $2}' | grep -cvx lo)" -ne 0 ]; then
  echo "ab_delivery.sh: refusing to run outside a loopback-only network namespace:" >&2
  echo "  scripts/netns-run bench/ab_delivery.sh OLD_BIN_DIR NEW_BIN_DIR" >&2
  exit 2
fi
old=$1 new=$2
shift 2
counts="7 20" steps=300 repeats=3
while getopts "n:s:k:" opt; do
  case $opt in
    n) counts=$OPTARG ;;
    s) steps=$OPTARG ;;
    k) repeats=$OPTARG ;;
    *) exit 2 ;;
  esac
done
work=$(mktemp -d)
trap 'rm -rf "$work"; fastdds shm clean >/dev/null 2>&1 || true' EXIT
for s in "$steps" "$((steps / 10))"; do
  sed "s/^\(  steps:\) *until_path_end.*/\1 $s/" "$root/scenarios/paper.yaml" >"$work/steps-$s.yaml"
done
echo "# $(date -u +%FT%TZ), $(nproc) cores, load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
domain=40
results=$work/results.jsonl
for n in $counts; do
  for k in $(seq 1 "$repeats"); do
    for which in old new; do
      bin=$old extra=${OLD_ARGS:-}
      [ "$which" = new ] && bin=$new extra=${NEW_ARGS:-}
      for s in "$steps" "$((steps / 10))"; do
        out=$work/$which-$n-$k-$s
        timeout 900 "$bin/flockmap" run --agents "$n" --domain "$domain" --out "$out" \
          --scenario "$work/steps-$s.yaml" --quiet --no-plots --timeout 120 \
          --startup-timeout 120 $extra >"$out.log" 2>&1 || echo "# $which $n agents, $s steps: exit $?"
        domain=$((domain + 1))
        fastdds shm clean >/dev/null 2>&1 || true
        python3 - "$which" "$n" "$s" "$out" >>"$results" <<'PY'
import hashlib, json, os, sys
which, n, s, out = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
m = json.load(open(os.path.join(out, "metrics.json")))
digest = hashlib.sha256(open(os.path.join(out, "map.csv"), "rb").read()).hexdigest()
received = sent = evaluations = poses = cpu = 0
for f in os.listdir(os.path.join(out, "logs")):
    if f.startswith("agent-") and f.endswith(".stats.json"):
        j = json.load(open(os.path.join(out, "logs", f)))
        received += j["topics"]["flockmap/consensus"]["received"]
        sent += j["topics"]["flockmap/consensus"]["sent"]
        poses += j["topics"]["flockmap/pose"]["received"]
        evaluations += j.get("filter_evaluations", 0)
        cpu += j.get("cpu_seconds", 0.0)
print(json.dumps({"which": which, "n": n, "steps": s, "wall": m["wall_seconds"],
                  "received": received, "sent": sent, "evaluations": evaluations,
                  "poses": poses, "cpu": cpu, "mean_neighbours": m["mean_neighbours"],
                  "drops": m.get("drops", 0), "map": digest}))
PY
      done
      echo "# $n agents, repeat $k, $which: done ($(cut -d' ' -f1 /proc/loadavg) load)"
    done
  done
done
python3 - "$results" "$steps" <<'PY'
import json, statistics, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
steps = int(sys.argv[2])
# Lock-step rounds: one per step, plus the consensus iterations of each sensing step
# (paper.yaml: sense_every 10, 20 iterations).
def rounds(s): return s + (s + 9) // 10 * 20
print(f"{'agents':>6} {'build':>5} {'ms/round':>9} {'recv/sent':>9} {'of all-to-all':>13} "
      f"{'filter evals/sent':>17} {'mean nbrs':>9} {'poses/agent-step':>16} {'cpu ms/agent-step':>17} "
      f"{'drops':>5} {'maps':>5}")
# A run with drops, or a map that differs from the others of its size and length, did not
# run the same swarm: its figures are not comparable (the last columns say so).
maps = {}
for r in rows:
    maps.setdefault((r["n"], r["steps"]), set()).add(r["map"])
for n in sorted({r["n"] for r in rows}):
    for which in ("old", "new"):
        long = [r for r in rows if r["n"] == n and r["which"] == which and r["steps"] == steps]
        short = [r for r in rows if r["n"] == n and r["which"] == which and r["steps"] != steps]
        marg = [1000 * (a["wall"] - b["wall"]) / (rounds(steps) - rounds(steps // 10))
                for a, b in zip(long, short)]
        a = long[0]
        print(f"{n:>6} {which:>5} {statistics.median(marg):>9.2f} {a['received'] / a['sent']:>9.2f} "
              f"{a['received'] / (a['sent'] * (n - 1)):>13.2f} {a['evaluations'] / a['sent']:>17.2f} "
              f"{a['mean_neighbours']:>9.2f} {a['poses'] / (n * steps):>16.2f} "
              f"{statistics.median(1000 * r['cpu'] / (n * steps) for r in long):>17.3f}"
              f" {sum(r['drops'] for r in long + short):>5}"
              f" {'same' if len(maps[(n, steps)]) == 1 else 'DIFFER':>5}"
              f"   (ms/round of each run: "
              f"{', '.join(f'{x:.2f}' for x in marg)})")
PY

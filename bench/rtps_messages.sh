#!/usr/bin/env bash
# Where the messages go: RTPS submessages (DATA, HEARTBEAT, ACKNACK, GAP; user entities apart
# from builtin discovery and liveliness ones) sent by the real swarm (`flockmap run`) and by
# the all-to-all floor (bench/floor, the same number of rounds) at each size, counted on the
# wire by bench/rtps_capture.cpp in the same script run. Both send over UDP loopback for this
# (flockmap's `peers` profile, the floor's `-t udp`): shared memory, flockmap's default, carries
# the same RTPS messages but cannot be captured. Prints per round and per agent-step figures,
# medians over repeats, and progress while it runs. Measures; asserts nothing.
#
#   scripts/netns-run bench/rtps_messages.sh [-n "7 20"] [-s STEPS] [-k REPEATS] [-F]
# -n: agent counts (default "7 20"); -s: steps of the shortened paper scenario (default 300);
# -k: runs of each case (default 1); -F: skip the floor.
# Environment: FLOCKMAP_BIN_DIR (default build/bin); FLOOR_BIN (a built floor program; else
# one is built here, once); BENCH_KEEP=1 keeps the temporary folder.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${FLOCKMAP_BIN_DIR:-$root/build/bin}
counts="7 20"
steps=300
repeats=1
floor=1
while getopts "n:s:k:F" opt; do
  case $opt in
    n) counts=$OPTARG ;;
    s) steps=$OPTARG ;;
    k) repeats=$OPTARG ;;
    F) floor=0 ;;
    *) echo "usage: rtps_messages.sh [-n COUNTS] [-s STEPS] [-k REPEATS] [-F]" >&2; exit 2 ;;
  esac
done
if [ "$(ip -o link | awk -F': ' '{print $2}' | grep -cvx lo)" -ne 0 ]; then
  echo "rtps_messages.sh: refusing to run outside a loopback-only namespace (scripts/netns-run)" >&2
  exit 2
fi
py=/usr/bin/python3
work=$(mktemp -d)
cleanup() {
  pkill -f "rtps_capture $work" 2>/dev/null || true
  if [ -n "${BENCH_KEEP:-}" ]; then echo "kept $work"; else rm -rf "$work"; fi
}
trap cleanup EXIT
sed -E "s/^  steps: until_path_end.*/  steps: $steps/" "$root/scenarios/paper.yaml" >"$work/s.yaml"
g++ -O2 -std=c++17 -Wall -Wextra "$root/bench/rtps_capture.cpp" -o "$work/rtps_capture"
if ((floor)) && [ -z "${FLOOR_BIN:-}" ]; then
  bash "$root/bench/floor/build_floor.sh" "$work/floor"
  export FLOOR_BIN=$work/floor
fi

# captured OUT CMD...: runs CMD with the capture around it
captured() {
  local out=$1
  shift
  rm -f "$out.ready"
  "$work/rtps_capture" "$out" 900 &
  local cap=$!
  for _ in $(seq 1 100); do [ -e "$out.ready" ] && break; sleep 0.05; done
  "$@" || echo "  (exit $?)"
  kill -TERM "$cap"
  wait "$cap" || true
}

domain=60
for n in $counts; do
  for k in $(seq 1 "$repeats"); do
    domain=$((domain + 1))
    echo "[$(date +%T)] $n agents, run $k of $repeats: flockmap run (UDP)" >&2
    captured "$work/sys-$n-$k.json" "$bin/flockmap" run --scenario "$work/s.yaml" --agents "$n" \
      --out "$work/run-$n-$k" --profile peers --peers 127.0.0.1 --domain "$domain" --quiet \
      --no-plots >"$work/run-$n-$k.log" 2>&1
    if ((floor)); then
      rounds=$("$py" -c "
import json,yaml,sys
m=json.load(open('$work/run-$n-$k/metrics.json')); sc=yaml.safe_load(open('$work/s.yaml'))
e=int(sc['agents']['sense_every']); s=int(m['steps']); it=int(m['consensus_iterations'])
print(s + sum(1 for t in range(s) if t % e == 0) * it)")
      echo "[$(date +%T)] $n agents, run $k of $repeats: floor, $rounds rounds (UDP)" >&2
      domain=$((domain + 1))
      captured "$work/floor-$n-$k.json" bash "$root/bench/floor/run_floor.sh" -n "$n" -b 1200 \
        -r "$rounds" -w 0 -d "$domain" -t udp >"$work/floor-$n-$k.log" 2>&1
    fi
  done
done

"$py" - "$work" "$counts" "$repeats" <<'EOF'
import json, os, statistics, sys, yaml
work, counts, repeats = sys.argv[1], [int(x) for x in sys.argv[2].split()], int(sys.argv[3])

def load(path):
    return json.load(open(path)) if os.path.exists(path) else None

def rounds_of(run):
    m = json.load(open(os.path.join(run, "metrics.json")))
    sc = yaml.safe_load(open(os.path.join(run, "scenario.yaml")))
    e, s, it = int(sc["agents"]["sense_every"]), int(m["steps"]), int(m["consensus_iterations"])
    return s, s + sum(1 for t in range(s) if t % e == 0) * it

def figures(c, rounds, agent_steps):
    u, b = c["user"], c["builtin"]
    data = u.get("data", 0) + u.get("data_frag", 0)
    control = sum(u.get(k, 0) for k in ("heartbeat", "acknack", "gap", "nack_frag", "heartbeat_frag"))
    return {"data/rd": data / rounds, "hb/rd": u.get("heartbeat", 0) / rounds,
            "ack/rd": u.get("acknack", 0) / rounds, "gap/rd": u.get("gap", 0) / rounds,
            "ctl/data": control / data if data else float("nan"),
            "builtin/rd": sum(b.values()) / rounds,
            "data/ag-st": data / agent_steps, "ctl/ag-st": control / agent_steps,
            "pkts/rd": c["packets"] / rounds, "dropped": c["dropped"]}

cols = ["data/rd", "hb/rd", "ack/rd", "gap/rd", "ctl/data", "builtin/rd", "data/ag-st",
        "ctl/ag-st", "pkts/rd", "dropped"]
print("RTPS submessages sent over UDP loopback, medians of %d run(s); user entities unless "
      "'builtin'; control = heartbeat + acknack + gap (+ frag)" % repeats)
print(f"{'agents':>6} {'case':>6} {'rounds':>7} " + " ".join(f"{c:>10}" for c in cols))
for n in counts:
    for case in ("sys", "floor"):
        rows = []
        for k in range(1, repeats + 1):
            c = load(os.path.join(work, f"{case}-{n}-{k}.json"))
            run = os.path.join(work, f"run-{n}-{k}")
            if c is None or not os.path.exists(os.path.join(run, "metrics.json")):
                continue
            steps, rounds = rounds_of(run)
            rows.append((rounds, figures(c, rounds, n * steps)))
        if not rows:
            continue
        med = {c: statistics.median(r[1][c] for r in rows) for c in cols}
        print(f"{n:>6} {case:>6} {rows[0][0]:>7} " +
              " ".join(f"{med[c]:>10.2f}" if c != "dropped" else f"{med[c]:>10.0f}" for c in cols))
print("(per round: over the run's lock-step rounds, start-up and discovery included; the floor "
      "runs as many rounds, one 1200-byte sample per process per round, all to all)")
EOF

#!/usr/bin/env bash
# Throughput of the real multi-process swarm (`flockmap run`: monitor, leader and N agent
# processes over Fast DDS) against the DDS floor (bench/floor: a bare lock-step all-to-all
# exchange with the same transport and QoS, no algorithm, none of flockmap's code), for
# N = 7, 20 and 50 agents, and the wall time of the full paper scenario at 7 agents.
# Measures and prints; asserts nothing.
#
# Every process here creates DDS participants, so run the whole script inside one private
# network namespace with only loopback (it refuses to run anywhere else):
#   scripts/netns-run bench/run_throughput.sh [-n "7 20 50"] [-s STEPS] [-k REPEATS] [-l LEASE]
#                                             [-P] [-F]
# -n: agent counts (default "7 20 50")
# -s: steps of the shortened scenario (default 300; scenarios/paper.yaml with this instead of
#     `steps: until_path_end`)
# -k: runs of each system case (default 1); the table shows the fastest (least disturbed by
#     whatever else runs on the machine) and the spread
# -l: DDS participant lease in seconds for every `flockmap run` (default: flockmap's own, 4 s)
# -P: skip the full paper scenario; -F: skip the floor
# Environment: FLOCKMAP_BIN_DIR (default build-bench/bin; build it first with
#   cmake -S . -B build-bench -G Ninja -DCMAKE_BUILD_TYPE=Release -DFLOCKMAP_BUILD_TESTS=OFF
#   && cmake --build build-bench), BENCH_KEEP=1 keeps the temporary folder and says where.
#
# Lock-step rounds of a run = steps + (sensing steps) x consensus.iterations, sensing steps
# being those divisible by agents.sense_every. The monitor's wall_seconds includes start-up
# (discovery) and the first step; so each case is also run with STEPS/10 steps and the
# marginal cost (difference of the two runs over the difference of their rounds) is printed
# beside it: that is what compares with the floor, which times only its rounds.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${FLOCKMAP_BIN_DIR:-$root/build-bench/bin}

if ! command -v ip >/dev/null || [ "$(ip -o link | awk -F': ' '{print $2}' | grep -cvx lo)" -ne 0 ]; then
  echo "run_throughput.sh: refusing to run: this network namespace has interfaces other than lo," >&2
  echo "  and this script starts DDS participants. Run it as:" >&2
  echo "  scripts/netns-run bench/run_throughput.sh" >&2
  exit 2
fi

counts="7 20 50"
steps=300
repeats=1
paper=1
with_floor=1
lease=()
while getopts "n:s:k:l:PF" opt; do
  case $opt in
    n) counts=$OPTARG ;;
    s) steps=$OPTARG ;;
    k) repeats=$OPTARG ;;
    l) lease=(--lease "$OPTARG") ;;
    P) paper=0 ;;
    F) with_floor=0 ;;
    *) echo "usage: run_throughput.sh [-n COUNTS] [-s STEPS] [-k REPEATS] [-l LEASE] [-P] [-F]" >&2; exit 2 ;;
  esac
done
short_steps=$((steps / 10))
for b in flockmap flockmap-agent flockmap-leader flockmap-monitor; do
  if [ ! -x "$bin/$b" ]; then
    echo "run_throughput.sh: $bin/$b is missing: build build-bench first (see the header)" >&2
    exit 2
  fi
done

work=$(mktemp -d)
cleanup() {
  fastdds shm clean >/dev/null 2>&1 || true
  if [ "${BENCH_KEEP:-0}" = 1 ]; then echo "kept $work" >&2; else rm -rf "$work"; fi
}
trap cleanup EXIT
fastdds shm clean >/dev/null 2>&1 || true

echo "# $(date -u +%FT%TZ), $(nproc) cores, load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"

# The shortened scenarios: the paper's, with a fixed number of steps.
for s in "$steps" "$short_steps"; do
  sed "s/^\(  steps:\) *until_path_end.*/\1 $s/" "$root/scenarios/paper.yaml" >"$work/steps-$s.yaml"
  grep -q "^  steps: $s\$" "$work/steps-$s.yaml" || { echo "could not set steps in paper.yaml" >&2; exit 1; }
done

results=$work/results.jsonl
domain=10        # each `flockmap run` its own domain: 10, 11, ...
floor_domain=100 # the floor's runs: 100, 101, ... (one per case and repeat)
floor_repeats=3  # each floor case is run this often; the median counts (it varies by 10-20 %)

# run_system LABEL AGENTS OUT [flockmap run options...]: one `flockmap run`, its wall time and
# the CPU time of the whole process tree (the launcher reaps every child), as a JSON line.
run_system() {
  local label=$1 n=$2 out=$3
  shift 3
  local limit=$((600 + 60 * n))  # a hang ends here; a healthy 50-agent run takes minutes
  python3 - "$label" "$n" "$out" "$results" timeout --signal=TERM --kill-after=30 "$limit" \
    "$bin/flockmap" run --agents "$n" --domain "$domain" --out "$out" --timeout 120 \
    --startup-timeout 120 --quiet ${lease[@]+"${lease[@]}"} "$@" <<'PY'
import json, resource, subprocess, sys, time
label, n, out, results, cmd = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4], sys.argv[5:]
t = time.monotonic()
with open(out + ".log", "w") as log:
    rc = subprocess.call(cmd, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
wall = time.monotonic() - t
r = resource.getrusage(resource.RUSAGE_CHILDREN)
with open(results, "a") as f:
    f.write(json.dumps({"kind": "system", "label": label, "agents": n, "out": out, "rc": rc,
                        "outer_wall": wall, "cpu": r.ru_utime + r.ru_stime}) + "\n")
PY
  domain=$((domain + 1))
  fastdds shm clean >/dev/null 2>&1 || true
}

if [ "$with_floor" = 1 ]; then
  echo "# building the floor program (fastddsgen + g++) ..."
  mkdir -p "$work/floor-gen"
  fastddsgen -replace -d "$work/floor-gen" "$root/bench/floor/floor.idl" >/dev/null
  g++ -O2 -std=c++17 -I"$work/floor-gen" "$root/bench/floor/floor.cpp" \
    "$work/floor-gen/floor.cxx" "$work/floor-gen/floorPubSubTypes.cxx" -o "$work/floor" \
    -lfastrtps -lfastcdr -pthread
fi

# sample_sizes RUN_DIR: the mean serialized size (bytes, CDR with encapsulation, what the floor's
# --bytes means) of a pose and of a consensus iterate the agents of that run sent.
sample_sizes() {
  python3 - "$1/logs" <<'PY'
import json, os, sys
sent, size = {}, {}
for f in os.listdir(sys.argv[1]):
    if f.startswith("agent-") and f.endswith(".stats.json"):
        for t, v in json.load(open(os.path.join(sys.argv[1], f)))["topics"].items():
            sent[t] = sent.get(t, 0) + v["sent"]
            size[t] = size.get(t, 0) + v.get("bytes_sent", 0)
mean = lambda t: round(size.get(t, 0) / sent[t]) if sent.get(t) else 0
print(mean("flockmap/pose"), mean("flockmap/consensus"))
PY
}

# run_floor N SIZES...: the floor for N processes at each sample size (bytes).
run_floor() {
  local n=$1
  shift
  echo "# floor: $n processes, samples of $* bytes ..."
  FLOOR_BIN=$work/floor FLOOR_CSV=$work/floor.csv \
    "$root/bench/floor/run_floor.sh" -n "$n" -b "$*" -d "$floor_domain" -k "$floor_repeats" \
    >>"$work/floor-$n.txt" 2>&1 || cat "$work/floor-$n.txt" >&2
  floor_domain=$((floor_domain + $# * floor_repeats))
}

for n in $counts; do
  for ((k = 0; k < repeats; k++)); do
    echo "# flockmap run: $n agents, $steps steps (run $((k + 1))/$repeats) ..."
    run_system long "$n" "$work/run-$n-$steps-$k" --scenario "$work/steps-$steps.yaml"
    echo "# flockmap run: $n agents, $short_steps steps (start-up cost) ..."
    run_system short "$n" "$work/run-$n-$short_steps-$k" --scenario "$work/steps-$short_steps.yaml"
  done
  if [ "$with_floor" = 1 ]; then
    # SYSTEM.md's reference sizes, and the sizes this run's agents actually sent.
    read -r pose_b iter_b < <(sample_sizes "$work/run-$n-$steps-0")
    run_floor "$n" 68 1200 3072 "$pose_b" "$iter_b"
  fi
done

if [ "$paper" = 1 ]; then
  echo "# flockmap run: the full paper scenario (built-in, 7 agents) ..."
  run_system paper 7 "$work/run-paper"
  if [ "$with_floor" = 1 ]; then
    read -r pose_b iter_b < <(sample_sizes "$work/run-paper")
    run_floor 7 "$pose_b" "$iter_b"
  fi
fi

echo "# load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
echo
python3 - "$results" "$work/floor.csv" <<'PY'
import json, os, statistics, sys
import yaml

results = [json.loads(l) for l in open(sys.argv[1])]
floor = {}
if os.path.exists(sys.argv[2]):
    for line in open(sys.argv[2]):
        transport, n, b, wire, r, med, mean, p90, per, stalls = line.strip().split(",")
        floor[(int(n), int(b))] = {"median": float(med), "mean": float(mean), "cpu_per": float(per)}

def load(r):
    """Adds what the run left behind: metrics, rounds, deliveries, who finished."""
    m_path = os.path.join(r["out"], "metrics.json")
    sc_path = os.path.join(r["out"], "scenario.yaml")
    logs = os.path.join(r["out"], "logs")
    if not os.path.exists(sc_path) or not os.path.isdir(logs):
        return r
    sc = yaml.safe_load(open(sc_path))
    every = int(sc["agents"]["sense_every"])
    # Whether every agent ran to its last step, and whom the agents themselves dropped (the
    # monitor's drops also count agents that left after finishing; see "at_end" below).
    finished, agent_lost, agent_timeouts, delivered, poses, others = 0, set(), 0, 0, set(), []
    sent, size = {}, {}
    for f in os.listdir(logs):
        if f.endswith(".stats.json"):
            st = json.load(open(os.path.join(logs, f)))
            delivered += sum(t["received"] for t in st["topics"].values())
            if f.startswith("agent-"):
                for t, v in st["topics"].items():
                    sent[t] = sent.get(t, 0) + v["sent"]
                    size[t] = size.get(t, 0) + v.get("bytes_sent", 0)
                finished += st.get("result") == "finished"
                if st.get("result") != "finished":
                    others.append(f"{f.split('.')[0]}: {st.get('result')} after "
                                  f"{st['topics'].get('flockmap/pose', {}).get('sent', 0)} steps")
                poses.add(st["topics"].get("flockmap/pose", {}).get("sent", 0))  # one a step
                agent_lost.update(x["agent"] for x in st.get("lost_agents", []))
                agent_timeouts += int(st.get("timeouts", 0))
    mean = lambda t: round(size.get(t, 0) / sent[t]) if sent.get(t) else 0
    r.update(finished=finished, agent_lost=sorted(agent_lost), partial=False, others=others,
             pose_bytes=mean("flockmap/pose"), iter_bytes=mean("flockmap/consensus"))
    if os.path.exists(m_path):
        m = json.load(open(m_path))
        steps, iters = int(m["steps"]), int(m["consensus_iterations"])
        # The monitor's own deliveries are in its metrics, the others' in their stats files.
        delivered += sum(t["received"] for t in m["dds_topics"].values())
        r.update(wall=float(m["wall_seconds"]), drops=int(m["drops"]),
                 timeouts=int(m["dds_timeouts"]), lost=m["lost_agents"])
    elif finished == r["agents"] and len(poses) == 1:
        # Every agent finished but the monitor did not write metrics.json (it gave up at the
        # end): time the whole `flockmap run` instead, start-up and teardown included.
        steps, iters = poses.pop(), int(sc["consensus"]["iterations"])
        r.update(wall=r["outer_wall"], drops=len(agent_lost), timeouts=agent_timeouts, lost=[],
                 partial=True)
    else:
        return r
    sensing = sum(1 for t in range(steps) if t % every == 0)
    r.update(steps=steps, iters=iters, sensing=sensing, rounds=steps + sensing * iters,
             delivered=delivered)
    r["at_end"] = sum(1 for x in r["lost"] if x.get("step") is None or x["step"] >= steps - 1)
    # No lost round: nobody was dropped by anyone before the end, nothing timed out.
    r["clean"] = (r["rc"] == 0 and not agent_lost and r["timeouts"] == 0
                  and r["drops"] == r["at_end"])
    return r


results = [load(r) for r in results]

def last_line(r):
    mon = os.path.join(r["out"], "logs", "monitor.log")
    lines = [l.strip() for l in open(mon) if l.strip()] if os.path.exists(mon) else []
    return lines[-1] if lines else "nothing"


def steps_label(rs):
    return "full-length" if not rs else f"of the {len(rs)} full-length"


def best_run(rs):
    rs = sorted([r for r in rs if "wall" in r], key=lambda r: r["wall"])
    return rs[0] if rs else None

counts = sorted({r["agents"] for r in results if r["label"] == "long"})
print("system: flockmap run, shortened paper scenario (the fastest run of each case)")
print(f"{'agents':>6} {'steps':>6} {'rounds':>7} {'wall_s':>8} {'steps/s':>8} {'ms/round':>9} "
      f"{'marg_ms/rd':>10} {'drops':>5} {'at_end':>6} {'timeouts':>8} {'finished':>8} {'exit':>4} "
      f"{'cpu_s':>7} {'delivered':>10} {'cpu_us/dl':>9}")
rows = {}
for n in counts:
    longs = [r for r in results if r["label"] == "long" and r["agents"] == n]
    long_ = best_run(longs)
    short = best_run([r for r in results if r["label"] == "short" and r["agents"] == n])
    marg = float("nan")
    marg_cpu = float("nan")
    if long_ is not None and short is not None and long_["rounds"] > short["rounds"]:
        # The same clock for both: the monitor's, unless one of them has only the outer one.
        key = "outer_wall" if long_["partial"] or short["partial"] else "wall"
        marg = 1e3 * (long_[key] - short[key]) / (long_["rounds"] - short["rounds"])
        marg_cpu = 1e6 * (long_["cpu"] - short["cpu"]) / max(1, long_["delivered"] - short["delivered"])
    if long_ is None:
        print(f"{n:>6} {'':>6} no {steps_label(longs)} run completed")
    else:
        rows[n] = (long_, marg)
        ms = 1e3 * long_["wall"] / long_["rounds"]
        star = "*" if long_["partial"] else " "
        print(f"{n:>5}{star} {long_['steps']:>6} {long_['rounds']:>7} {long_['wall']:>8.2f} "
              f"{long_['steps'] / long_['wall']:>8.1f} {ms:>9.3f} {marg:>10.3f} {long_['drops']:>5} "
              f"{long_['at_end']:>6} {long_['timeouts']:>8} {long_['finished']:>8} {long_['rc']:>4} "
              f"{long_['cpu']:>7.1f} {long_['delivered']:>10} {marg_cpu:>9.1f}")
    for r in [r for r in results if r["label"] in ("long", "short") and r["agents"] == n]:
        if "wall" not in r:
            print(f"       a {r['label']} run did not complete (exit {r['rc']}, "
                  f"{r['outer_wall']:.0f} s): monitor said \"{last_line(r)}\"")
            continue
        verdict = "completed without a lost round" if r["clean"] else "NOT clean"
        if r["partial"]:
            verdict = (f"every agent finished every step, but flockmap run exited {r['rc']} "
                       f"without metrics.json (monitor: \"{last_line(r)}\"); wall = the whole "
                       f"flockmap run")
        print(f"       {r['steps']}-step run, {r['wall']:.2f} s: {verdict}; {r['finished']}/{n} agents finished, "
              f"agents dropped {r['agent_lost'] or 'nobody'}, monitor drops {r['drops']} "
              f"({r['at_end']} of agents that had finished and left at the end)"
              + (f"; not finished: {', '.join(r['others'])}" if r["others"] else ""))
if any(r.get("partial") for r in results):
    print("(*: the monitor wrote no metrics.json although every agent finished: wall_s is that of "
          "the whole\n `flockmap run`, spawning and teardown included)")
print("(ms/round: wall_seconds / rounds, start-up included; marg_ms/rd: the same from the "
      "difference of the\n full and the 1/10-length run, start-up excluded; cpu_us/dl: CPU of "
      "every process per delivered\n sample, from the same difference; drops: the monitor's "
      "metrics.json; at_end: those lost at the\n last step or after it, i.e. agents that had "
      "finished and left; finished: agents whose own stats\n say finished; exit: flockmap run's "
      "status)")

if floor:
    print()
    print("floor: bare lock-step all-to-all, same transport and QoS (bench/floor), ms per round")
    print(f"{'N':>4} {'68B med':>8} {'68B mean':>8} {'1.2K med':>8} {'1.2K mean':>9} {'3K med':>7} "
          f"{'3K mean':>7} {'SYSTEM.md 1.2K':>14} {'cpu_us/dl 3K':>12}")
    ref = {7: 1.5, 20: 10.0, 50: 85.0}
    for n in sorted({k[0] for k in floor}):
        f = lambda b, key: floor.get((n, b), {}).get(key, float("nan"))
        print(f"{n:>4} {f(68, 'median'):>8.3f} {f(68, 'mean'):>8.3f} {f(1200, 'median'):>8.3f} "
              f"{f(1200, 'mean'):>9.3f} {f(3072, 'median'):>7.3f} {f(3072, 'mean'):>7.3f} "
              f"{ref.get(n, float('nan')):>14.1f} {f(3072, 'cpu_per'):>12.1f}")
    print()
    print("system against floor: the floor's cost of the same rounds = (steps x pose round + "
          "consensus rounds x iterate round) / rounds,\n from floor means at the mean sizes the "
          "run's agents sent (pose_B, iter_B); beside it the same with\n SYSTEM.md's 68 B and 3 KB")
    print(f"{'agents':>6} {'pose_B':>6} {'iter_B':>6} {'system ms/rd':>12} {'marginal':>9} "
          f"{'floor ms/rd':>11} {'ratio (wall)':>12} {'ratio (marginal)':>16} {'(68 B/3 KB floor)':>17}")

    def floor_of(n, r, pose_b, iter_b):
        if (n, pose_b) not in floor or (n, iter_b) not in floor:
            return float("nan")
        return (r["steps"] * floor[(n, pose_b)]["mean"] +
                r["sensing"] * r["iters"] * floor[(n, iter_b)]["mean"]) / r["rounds"]

    for n, (r, marg) in rows.items():
        fl = floor_of(n, r, r["pose_bytes"], r["iter_bytes"])
        ref_fl = floor_of(n, r, 68, 3072)
        ms = 1e3 * r["wall"] / r["rounds"]
        print(f"{n:>6} {r['pose_bytes']:>6} {r['iter_bytes']:>6} {ms:>12.3f} {marg:>9.3f} "
              f"{fl:>11.3f} {ms / fl:>12.2f} {marg / fl:>16.2f} {marg / ref_fl:>17.2f}")

paper = [r for r in results if r["label"] == "paper"]
if paper:
    r = paper[0]
    print()
    if r.get("partial"):
        print(f"full paper scenario, 7 agents: every agent finished its {r['steps']} steps "
              f"({r['rounds']} rounds) but flockmap run exited {r['rc']} without metrics.json "
              f"(monitor: \"{last_line(r)}\", after {sum(1 for _ in open(os.path.join(r['out'], 'series.csv'))) - 1} "
              f"steps); whole run {r['outer_wall']:.1f} s, {1e3 * r['outer_wall'] / r['rounds']:.3f} "
              f"ms/round")
    elif "wall" in r:
        print(f"full paper scenario, 7 agents: {r['steps']} steps, {r['rounds']} rounds, "
              f"{r['wall']:.1f} s wall ({r['outer_wall']:.1f} s for the whole `flockmap run`), "
              f"{1e3 * r['wall'] / r['rounds']:.3f} ms/round, {r['steps'] / r['wall']:.0f} steps/s, "
              f"drops {r['drops']} ({r['at_end']} at the end), {r['finished']}/7 agents finished, "
              f"exit {r['rc']}")
        if floor:
            fl = floor_of(7, r, r["pose_bytes"], r["iter_bytes"])
            print(f"  mean samples: pose {r['pose_bytes']} B, iterate {r['iter_bytes']} B; the floor "
                  f"of the same rounds at those sizes {fl:.3f} ms/round: ratio "
                  f"{1e3 * r['wall'] / r['rounds'] / fl:.2f} (start-up included)")
    else:
        print(f"full paper scenario, 7 agents: did not complete (exit {r['rc']}); see its log")
PY

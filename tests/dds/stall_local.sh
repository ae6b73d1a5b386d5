#!/usr/bin/env bash
# A stall stays local, over DDS: 50 agent processes, 2 consensus rounds a sensing step, the
# agent at the edge of the flock stopped (SIGSTOP) for 15 s with a lease and a timeout longer
# than that, so nobody suspects it. Each agent is asked where it is (SIGUSR1) while it is
# stopped. Those next to it wait at its step; an agent h hops away (in the neighbour graph of
# sim's positions at that step) goes on to between h - 1 - L k and h - 1 steps ahead, k the
# sensing steps on the way (a stall spreads one hop a wait: one wait a step, L at a sensing
# step), and the far side gets at least 5 steps ahead (docs/LOCALITY.md, "How far a stall
# spreads"; the same in process: test_locality). Resumed, the run completes as if nothing
# happened: nobody dropped, the files byte-identical to sim's.
# usage (inside scripts/netns-run): stall_local.sh BIN_DIR SOURCE_DIR DOMAIN
source "$(dirname "$0")/lib.sh"
bin=$1 src=$2 domain=$3
n=50 L=2 steps=400
short_scenario "$src" $steps "$work/s.yaml" || exit 1
sed -i -E "s/^  iterations: 20 /  iterations: $L /" "$work/s.yaml"
check "the scenario has $L rounds a sensing step" grep -q "^  iterations: $L " "$work/s.yaml"
"$bin/flockmap" sim --scenario "$work/s.yaml" --agents $n --out "$work/sim" --quiet --no-plots
# The edge: the agent farthest from the flock's centre at step 200 of sim's run (the swarm is
# stopped about there).
edge=$(python3 - "$work/sim/trajectories.csv" <<'EOF'
import csv, sys
rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["step"] == "200"]
cx = sum(float(r["x"]) for r in rows) / len(rows)
cy = sum(float(r["y"]) for r in rows) / len(rows)
print(max(rows, key=lambda r: (float(r["x"]) - cx) ** 2 + (float(r["y"]) - cy) ** 2)["agent"])
EOF
)
# Over UDP on 127.0.0.1, not shared memory: with 52 processes on 2 cores beside the rest of
# the suite, shared memory lost an unpaused agent for good in 1 of 4 runs (its peers saw its
# 40 s lease run out at step 57: docs/LOCALITY.md, "Next"), which is not what this test is
# about; the stall spreads the same over either.
"$bin/flockmap" run --scenario "$work/s.yaml" --agents $n --out "$work/run" --domain "$domain" \
  --profile peers --peers 127.0.0.1 --lease 40 --timeout 60 --no-plots >"$work/run.out" 2>&1 &
run=$!
cleanup_pids+=($run)
wait_for_steps "$work/run" 150 240
# Every agent's pid, looked up once beforehand (pgrep reads all of /proc: at a load of 10,
# 49 lookups took 51 s, and the pause outlasted the lease).
declare -A pids
while read -r p a; do pids[$a]=$p; done < <(pgrep -af "flockmap-agent --id [0-9]+ --scenario $work/run/" |
  sed -E 's/^([0-9]+) .*--id ([0-9]+) .*/\1 \2/')
pid=${pids[$edge]:-}
check "agent $edge, at the edge, is running (pid $pid)" test -n "$pid"
check "all $n agents are running" test ${#pids[@]} = $n
kill -STOP "$pid"
sleep 12
for a in "${!pids[@]}"; do ((a == edge)) || kill -USR1 "${pids[$a]}"; done
sleep 3
kill -CONT "$pid"
await_run $run 240
rc=$?
grep -v "^step" "$work/run.out"
check "the run completes with exit 0" test $rc -eq 0
((rc == 0)) || show_logs "$work/run"
check "nobody was dropped" test "$(json "$work/run/metrics.json" "m['drops']")" = 0
for f in map.csv trajectories.csv series.csv; do
  check "$f is byte-identical to sim's" cmp "$work/run/$f" "$work/sim/$f"
done

# Where each agent was: its answer to SIGUSR1, "asked where it is: step S, ...". The paused
# agent's step is its neighbours' (they wait for it there); the hops are sim's neighbour graph
# at that step (the positions of the run, since the files are sim's).
# The communication range and the sensing period, from the scenario the run used.
key() { sed -n -E "s/^  $1: *([0-9.]+).*/\1/p" "$work/run/scenario.yaml" | head -n 1; }
python3 - "$work/run/logs" "$work/sim/trajectories.csv" "$edge" $n $L "$(key comm_range)" "$(key sense_every)" <<'EOF' >"$work/leads.txt"
import collections, csv, re, sys
logs, traj, edge, n, L = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
r, sense_every = float(sys.argv[6]), int(sys.argv[7])
step, waits = {}, {}
for a in range(n):
    if a == edge:
        continue
    for line in open(f"{logs}/agent-{a}.log"):
        m = re.search(r"asked where it is: step (\d+), .*waiting for \[([\d ]*)\]", line)
        if m:
            step[a] = int(m.group(1))
            waits[a] = [int(x) for x in m.group(2).split()]
print("answered", len(step))
waiting_on_edge = sorted(a for a in step if edge in waits[a])
stopped = step[waiting_on_edge[0]] if waiting_on_edge else -1
print("waiting_on_edge", " ".join(map(str, waiting_on_edge)))
print("their_steps", " ".join(str(step[a]) for a in waiting_on_edge))
print("stopped", stopped)
pos = {}
for row in csv.DictReader(open(traj)):
    if int(row["step"]) == stopped:
        pos[int(row["agent"])] = (float(row["x"]), float(row["y"]))
hops = {edge: 0}
queue = collections.deque([edge])
while queue:
    i = queue.popleft()
    for j in pos:
        if j not in hops and (pos[i][0] - pos[j][0]) ** 2 + (pos[i][1] - pos[j][1]) ** 2 <= r * r:
            hops[j] = hops[i] + 1
            queue.append(j)
print("connected", len(hops))
rows = sorted((hops.get(a, -1), step[a] - stopped, a) for a in step)
print("hops:lead", " ".join(f"{h}:{d}" for h, d, _ in rows))
# A stall spreads at least one hop a step (an agent needs the pose of each neighbour at each
# step): an agent h hops away is at most h - 1 steps ahead. And at most one hop a wait: a
# step has one (the poses), a sensing step L (its consensus rounds), so it is at least
# h - 1 - L k ahead, k the sensing steps it crossed.
def sensing(a, b):
    return sum(1 for t in range(a, b + 1) if t % sense_every == 0)
print("beyond_bound", " ".join(str(a) for h, d, a in rows if h < 1 or d > h - 1))
print("below_bound", " ".join(str(a) for h, d, a in rows if d < h - 1 - L * sensing(stopped, stopped + h - 1)))
print("farthest_lead", max(d for _, d, _ in rows))
print("farthest_hops", max(h for h, _, _ in rows))
EOF
cat "$work/leads.txt"
field() { sed -n "s/^$1 \{0,1\}//p" "$work/leads.txt"; }
check "all $((n - 1)) running agents said where they were" test "$(field answered)" = $((n - 1))
check "some wait for agent $edge" test -n "$(field waiting_on_edge)"
check "all of those at one step" test "$(field their_steps | tr ' ' '\n' | sort -u | wc -l)" = 1
check "the flock is one graph at that step" test "$(field connected)" = $n
check "no agent h hops away is more than h - 1 steps ahead" test -z "$(field beyond_bound)"
check "none is less than h - 1 - L k steps ahead (k sensing steps crossed)" test -z "$(field below_bound)"
check "the far side went at least 5 steps ahead ($(field farthest_lead) at $(field farthest_hops) hops)" \
  test "$(field farthest_lead)" -ge 5
finish

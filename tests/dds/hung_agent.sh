#!/usr/bin/env bash
# An agent that hangs (SIGSTOP) while its DDS participant still counts as alive is dropped
# by the peer timeout, only it (the others waiting on it are not), and the run completes.
# usage (inside scripts/netns-run): hung_agent.sh BIN_DIR SOURCE_DIR DOMAIN
source "$(dirname "$0")/lib.sh"
bin=$1 src=$2 domain=$3
short_scenario "$src" 1500 "$work/s.yaml" || exit 1

# A lease far longer than the timeout, so that only the timeout can notice the hang. The
# timeout is 15 s: with 5 s a whole-suite run on 2 cores (after container_compose) dropped
# healthy agents too, a cascade that took the leader, which is not what this test is about.
"$bin/flockmap" run --scenario "$work/s.yaml" --out "$work/run" --domain "$domain" \
  --lease 120 --timeout 15 >"$work/run.out" 2>&1 &
run=$!
cleanup_pids+=($run)
wait_for_steps "$work/run" 400
victim=$(first_uninformed "$work/run")
pid=$(agent_pid "$work/run" "$victim")
check "agent $victim is running (pid $pid)" test -n "$pid"
stopped_at=$(date +%H:%M:%S.%N)
kill -STOP "$pid"
await_run $run 120
rc=$?
kill -9 "$pid" 2>/dev/null
cat "$work/run.out"
check "the run completes with exit 0" test $rc -eq 0
((rc == 0)) || show_logs "$work/run"
m=$work/run/metrics.json
check "only the hung agent was dropped" test "$(json "$m" "[l['agent'] for l in m['lost_agents']]")" = "[$victim]"
# The agents' failure detectors noticed it (by the timeout: the lease is 120 s); the monitor
# then only learned the agreed leave.
timeouts=0
for f in "$work"/run/logs/agent-*.stats.json; do
  timeouts=$((timeouts + $(json "$f" "m['timeouts']")))
done
check "the agents dropped it by the peer timeout ($timeouts timeouts)" test "$timeouts" -ge 1
check "nothing else was lost" test "$(json "$m" "m['drops']")" = 1
# Dropped by its neighbours at their first timeout, as its process stopped (its consensus
# writer's liveliness ran out): within two timeouts of the stop, not after the four that the
# agents waited before they could tell a stopped process from one that waits on it.
first_drop=$(grep -h "timed out waiting for agent $victim\b" "$work"/run/logs/agent-*.log |
  cut -d' ' -f1 | sort | head -1)
took=$(python3 -c '
import sys
def s(t):
    h, m, x = t.split(":")
    return int(h) * 3600 + int(m) * 60 + float(x)
print(round((s(sys.argv[2]) - s(sys.argv[1])) % 86400, 1))' "$stopped_at" "${first_drop:-$stopped_at}")
check "its neighbours dropped it ${took} s after it stopped (at most 35 s)" \
  python3 -c "import sys; sys.exit(not ('$first_drop' and 0 < $took <= 35))"
finish

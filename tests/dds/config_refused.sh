#!/usr/bin/env bash
# A process whose scenario differs from the leader's is refused before step 0: exit 2 and a
# message naming the first key that differs. The swarm it tried to join is not disturbed.
# usage (inside scripts/netns-run): config_refused.sh BIN_DIR SOURCE_DIR DOMAIN
source "$(dirname "$0")/lib.sh"
bin=$1 src=$2 domain=$3
short_scenario "$src" 600 "$work/s.yaml" || exit 1
sed -i -E 's/^(  count: 7 .*)$/\1\n  capacity: 8/' "$work/s.yaml"
sed -E 's/^  comm_range: .*/  comm_range: 1.3/' "$work/s.yaml" >"$work/other.yaml"
check "the two scenarios differ in agents.comm_range only" \
  test "$(diff "$work/s.yaml" "$work/other.yaml" | grep -c '^[<>]')" = 2

"$bin/flockmap" run --scenario "$work/s.yaml" --out "$work/run" --domain "$domain" --no-plots \
  >"$work/run.out" 2>&1 &
run=$!
cleanup_pids+=($run)
informed_at_start "$work/run" >/dev/null  # the swarm has started
timeout 60 "$bin/flockmap-agent" --id 7 --join --scenario "$work/other.yaml" --domain "$domain" \
  >"$work/intruder.log" 2>&1
rc=$?
cat "$work/intruder.log"
check "the agent with another scenario exits 2 (got $rc)" test $rc -eq 2
check "naming the key" grep -q "bad input: .*agents.comm_range" "$work/intruder.log"
await_run $run 120
rrc=$?
check "the swarm completes undisturbed (exit $rrc)" test $rrc -eq 0
check "nobody joined" test "$(json "$work/run/metrics.json" "m['joined_agents']")" = "[]"
"$bin/flockmap" sim --scenario "$work/s.yaml" --out "$work/sim" --quiet --no-plots
check "map.csv is byte-identical to sim's" cmp "$work/run/map.csv" "$work/sim/map.csv"
finish

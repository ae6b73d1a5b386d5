#!/usr/bin/env bash
# An agent started with --join into a running swarm (an id beyond agents.count, within
# agents.capacity) is admitted at an agreed step, runs to the last step, and its estimates
# reach the map. The run exits 0.
# usage (inside scripts/netns-run): join_running.sh BIN_DIR SOURCE_DIR DOMAIN
source "$(dirname "$0")/lib.sh"
bin=$1 src=$2 domain=$3
steps=1500
short_scenario "$src" $steps "$work/s.yaml" || exit 1
sed -i -E 's/^(  count: 7 .*)$/\1\n  capacity: 8/' "$work/s.yaml"
check "the scenario has room for an eighth agent" grep -q "^  capacity: 8" "$work/s.yaml"

"$bin/flockmap" run --scenario "$work/s.yaml" --out "$work/run" --domain "$domain" \
  >"$work/run.out" 2>&1 &
run=$!
cleanup_pids+=($run)
wait_for_steps "$work/run" 300
# Put it down next to agent 1, where the flock is now.
pos=$(awk -F, '$2 == 1 { x = $3; y = $4 } END { printf "%.3f,%.3f", x + 0.3, y }' "$work/run/trajectories.csv")
"$bin/flockmap-agent" --id 7 --join --at "$pos" --scenario "$work/s.yaml" --domain "$domain" \
  >"$work/joiner.log" 2>&1 &
joiner=$!
cleanup_pids+=($joiner)
await_run $run 200
rc=$?
await_run $joiner 30
jrc=$?
cat "$work/run.out"
check "the run completes with exit 0" test $rc -eq 0
check "the joining agent exits 0" test $jrc -eq 0
((rc == 0 && jrc == 0)) || { show_logs "$work/run"; tail -20 "$work/joiner.log"; }
m=$work/run/metrics.json
check "it was admitted" test "$(json "$m" "[j['agent'] for j in m['joined_agents']]")" = "[7]"
check "nobody was lost" test "$(json "$m" "m['drops']")" = 0
last=$(awk -F, -v s=$((steps - 1)) 'NR > 1 && $1 == s && $2 == 7' "$work/run/trajectories.csv" | wc -l)
check "its trajectory reaches the last step" test "$last" -eq 1
cells=$(json "$m" "m['map_cells_by_agent'].get('7', 0)")
check "its estimates reach the map ($cells cells are its)" test "$cells" -gt 0
check "it says it joined" grep -q "joined the swarm" "$work/joiner.log"
finish

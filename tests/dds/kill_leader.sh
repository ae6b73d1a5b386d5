#!/usr/bin/env bash
# kill -9 of the leader mid-run: flockmap run restarts it (--resume), the new leader takes
# over from the swarm's state, and the run completes (exit 0) with the map of flockmap sim,
# bit for bit.
# usage (inside scripts/netns-run): kill_leader.sh BIN_DIR SOURCE_DIR DOMAIN
source "$(dirname "$0")/lib.sh"
bin=$1 src=$2 domain=$3
short_scenario "$src" 1500 "$work/s.yaml" || exit 1

"$bin/flockmap" run --scenario "$work/s.yaml" --out "$work/run" --domain "$domain" --lease 2 \
  --no-plots >"$work/run.out" 2>&1 &
run=$!
cleanup_pids+=($run)
wait_for_steps "$work/run" 600
check "the leader is running" pkill -9 -f "flockmap-leader --scenario $work/run/"
await_run $run 150
rc=$?
cat "$work/run.out" | grep -v "^step"
check "the run completes with exit 0 (got $rc)" test $rc -eq 0
((rc == 0)) || show_logs "$work/run"
check "it says it restarted the leader" grep -q "restarting it" "$work/run.out"
check "metrics.json counts the restart" test "$(json "$work/run/metrics.json" "m['leader_restarts']")" = 1
check "the new leader resumed" grep -q "resuming at step" "$work/run/logs/leader-restart-1.log"
check "nobody was lost" test "$(json "$work/run/metrics.json" "m['drops']")" = 0
"$bin/flockmap" sim --scenario "$work/s.yaml" --out "$work/sim" --quiet --no-plots
check "map.csv is byte-identical to flockmap sim's" cmp "$work/run/map.csv" "$work/sim/map.csv"
check "trajectories.csv too" cmp "$work/run/trajectories.csv" "$work/sim/trajectories.csv"
finish

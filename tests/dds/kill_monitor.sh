#!/usr/bin/env bash
# kill -9 of the monitor mid-run: flockmap run restarts it (--resume), the new monitor takes
# up the run from its checkpoint and reads what came after from the swarm's histories (the
# leader holds the swarm within reach of them meanwhile), and the run completes (exit 0) with
# the results of flockmap sim, bit for bit: map, trajectories, series and metrics. Then the
# same near the end of the run, when the others finish while the monitor is away.
# usage (inside scripts/netns-run): kill_monitor.sh BIN_DIR SOURCE_DIR DOMAIN
source "$(dirname "$0")/lib.sh"
bin=$1 src=$2 domain=$3
short_scenario "$src" 1500 "$work/s.yaml" || exit 1

"$bin/flockmap" run --scenario "$work/s.yaml" --out "$work/run" --domain "$domain" --lease 2 \
  --no-plots >"$work/run.out" 2>&1 &
run=$!
cleanup_pids+=($run)
wait_for_steps "$work/run" 600
check "the monitor is running" pkill -9 -f "flockmap-monitor --scenario $work/run/"
await_run $run 150
rc=$?
grep -v "^step" "$work/run.out"
check "the run completes with exit 0 (got $rc)" test $rc -eq 0
((rc == 0)) || show_logs "$work/run"
check "it says it restarted the monitor" grep -q "the monitor was lost.*restarting it" "$work/run.out"
check "metrics.json counts the restart" test "$(json "$work/run/metrics.json" "m['monitor_restarts']")" = 1
check "the new monitor resumed from its checkpoint" \
  grep -q "resuming at step" "$work/run/logs/monitor-restart-1.log"
check "metrics.json says where" \
  test "$(json "$work/run/metrics.json" "len(m['monitor_resumed_at'])")" = 1
check "nobody was lost" test "$(json "$work/run/metrics.json" "m['drops']")" = 0
check "the checkpoint is gone with the complete run" test ! -e "$work/run/checkpoint.json"
"$bin/flockmap" sim --scenario "$work/s.yaml" --out "$work/sim" --quiet --no-plots
for f in map.csv trajectories.csv series.csv; do
  check "$f is byte-identical to flockmap sim's" cmp "$work/run/$f" "$work/sim/$f"
done
for k in rmse max_abs_error coverage centralized_rmse tracking_error_mean tracking_error_max \
  connected_fraction mean_neighbours steps; do
  check "metrics.json's $k equals sim's" \
    test "$(json "$work/run/metrics.json" "repr(m['$k'])")" = "$(json "$work/sim/metrics.json" "repr(m['$k'])")"
done

# Near the end: the monitor is stopped at step 1440 or later (its last checkpoint), the swarm,
# held only monitor_lag (60) steps ahead of it, finishes meanwhile, and only then is the
# monitor killed: the agents and the leader stay until its final map is out, so the restarted
# one still reads their samples. (Before the restarted process was given a fresh shared-memory
# port, it received nothing here: 3 of 3 runs ended incomplete.)
"$bin/flockmap" run --scenario "$work/s.yaml" --out "$work/end" --domain "$domain" --lease 2 \
  --no-plots >"$work/end.out" 2>&1 &
run=$!
cleanup_pids+=($run)
wait_for_steps "$work/end" 1000
stop_monitor_until_finished "$work/end" 1440 "near the end: "
pkill -KILL -f "flockmap-monitor --scenario $work/end/"
await_run $run 150
rc=$?
grep -v "^step" "$work/end.out"
check "near the end: the run completes with exit 0 (got $rc)" test $rc -eq 0
((rc == 0)) || show_logs "$work/end"
check "near the end: it restarted the monitor" \
  test "$(json "$work/end/metrics.json" "m['monitor_restarts']")" = 1
for f in map.csv trajectories.csv series.csv; do
  check "near the end: $f is byte-identical to flockmap sim's" cmp "$work/end/$f" "$work/sim/$f"
done
finish

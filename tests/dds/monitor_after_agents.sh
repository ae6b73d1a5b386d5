#!/usr/bin/env bash
# A monitor restarted after the agents are gone must not call the run complete. The monitor
# is stopped near the end (its last checkpoint within the swarm's reach), the swarm finishes
# meanwhile, then every agent is killed, then the monitor: the restarted one finds the
# leader's states but no agent. It waits for the agents (the swarm never agreed that they
# left), gives up after --timeout, and ends the run incomplete, naming the agents and steps
# it went without. (Before, it skipped the agents it suspected and wrote a map without their
# last estimates, status "complete", exit 0.)
# usage (inside scripts/netns-run): monitor_after_agents.sh BIN_DIR SOURCE_DIR DOMAIN
source "$(dirname "$0")/lib.sh"
bin=$1 src=$2 domain=$3
steps=800
short_scenario "$src" $steps "$work/s.yaml" || exit 1

"$bin/flockmap" run --scenario "$work/s.yaml" --out "$work/run" --domain "$domain" --lease 2 \
  --timeout 15 --startup-timeout 10 --no-plots >"$work/run.out" 2>&1 &
run=$!
cleanup_pids+=($run)
wait_for_steps "$work/run" 500
stop_monitor_until_finished "$work/run" $((steps - 60)) ""
pkill -KILL -f "flockmap-agent --id [0-9]* --scenario $work/run/"
sleep 0.5
pkill -KILL -f "flockmap-monitor --scenario $work/run/"
await_run $run 120
rc=$?
grep -v "^step" "$work/run.out"
check "the run ends with exit 1 (got $rc)" test $rc -eq 1
check "it restarted the monitor" grep -q "the monitor was lost.*restarting it" "$work/run.out"
log=$work/run/logs/monitor-restart-1.log
check "the new monitor resumed from its checkpoint" grep -q "resuming at step" "$log"
check "it gave up on the agents, saying why" grep -q "giving up on the samples of agents" "$log"
m=$work/run/metrics.json
check "metrics.json says incomplete" test "$(json "$m" "m['status']")" = incomplete
check "the reason names the samples that never came" \
  grep -q "never came" <<<"$(json "$m" "m['incomplete_reason']")"
resumed=$(json "$m" "m['monitor_resumed_at'][0]")
check "every agent's gap runs from the resumed step ($resumed) to the last ($((steps - 1)))" \
  test "$(json "$m" "sorted((g['agent'], g['first_step'], g['last_step']) for g in m['monitor_gaps']) == [(a, $resumed, $((steps - 1))) for a in range(7)]")" = True
check "the results reach the last step all the same" \
  test "$(json "$m" "m['steps_completed']")" = $steps
check "map.csv is written" test -s "$work/run/map.csv"
finish

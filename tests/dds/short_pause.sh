#!/usr/bin/env bash
# An agent paused (SIGSTOP) for two thirds of its participant lease changes nothing: no one is
# dropped, it keeps its participant (the pause watch fires only past the lease: DdsBus::reopen),
# and map.csv, trajectories.csv and series.csv are flockmap sim's, bit for bit. (Past the lease,
# dds_pause_rejoin.)
# usage (inside scripts/netns-run): short_pause.sh BIN_DIR SOURCE_DIR DOMAIN [PAUSE_SECONDS]
source "$(dirname "$0")/lib.sh"
bin=$1 src=$2 domain=$3 pause=${4:-4}
lease=6
short_scenario "$src" 1500 "$work/s.yaml" || exit 1
"$bin/flockmap" run --scenario "$work/s.yaml" --out "$work/run" --domain "$domain" --lease $lease \
  --no-plots ${FLOCKMAP_TEST_DDS_ARGS:-} >"$work/run.out" 2>&1 &
run=$!
cleanup_pids+=($run)
pause_agent "$work/run" "$pause"
await_run $run 120
rc=$?
cat "$work/run.out"
check "the run completes with exit 0" test $rc -eq 0
((rc == 0)) || show_logs "$work/run"
"$bin/flockmap" sim --scenario "$work/s.yaml" --out "$work/sim" --quiet
check "no agent was lost (metrics.json)" test "$(json "$work/run/metrics.json" "m['drops']")" = 0
check "map.csv is byte-identical to flockmap sim's" cmp "$work/run/map.csv" "$work/sim/map.csv"
check "trajectories.csv is byte-identical too" cmp "$work/run/trajectories.csv" "$work/sim/trajectories.csv"
check "series.csv is byte-identical too" cmp "$work/run/series.csv" "$work/sim/series.csv"
check "the paused agent kept its participant" \
  bash -c "! grep -q 'making its participant anew' '$work/run/logs/agent-$victim.log'"
# Over shared memory, a port whose listener has not run for Fast DDS's health-check time is
# taken for a dead process's: its senders mark it broken, and the next to open it deletes it.
# flockmap sets that time to the lease (participant.cpp); with Fast DDS's 1 s, this pause
# had the paused agent's ports marked broken.
check "no process took the paused agent's shared-memory ports for broken" \
  bash -c "! grep -h 'marked as not ok\|NOT Healthy' '$work/run/logs/'*.log"
finish

#!/usr/bin/env bash
# An agent whose DDS participant is wedged (Fast DDS's event thread blocked for good, as in
# Fast DDS 2.9.1's deadlock, eProsima/Fast-DDS#6502) makes a new participant and leaves the
# old one as it is; its peers hand its name to the new one when the old one's lease runs out,
# nobody is dropped, and map.csv, trajectories.csv and series.csv are flockmap sim's.
# The wedge is the test hook FLOCKMAP_TEST_WEDGE=ID:STEP (DdsBus): the event thread of agent
# ID blocks at its first pulse after its pose of STEP.
# usage (inside scripts/netns-run): wedged_participant.sh BIN_DIR SOURCE_DIR DOMAIN
source "$(dirname "$0")/lib.sh"
bin=$1 src=$2 domain=$3
victim=2
short_scenario "$src" 1500 "$work/s.yaml" || exit 1
# Lease 20 s: the wedge is found after 10 s (half the lease), the peers drop the old
# participant 20 s after its last message; the timeout is longer than all that.
FLOCKMAP_TEST_WEDGE=$victim:300 "$bin/flockmap" run --scenario "$work/s.yaml" --out "$work/run" \
  --domain "$domain" --lease 20 --timeout 90 --no-plots >"$work/run.out" 2>&1 &
run=$!
cleanup_pids+=($run)
await_run $run 240
rc=$?
cat "$work/run.out"
check "the run completes with exit 0" test $rc -eq 0
((rc == 0)) || show_logs "$work/run"
log=$work/run/logs/agent-$victim.log
check "agent $victim's event thread was blocked" grep -q "FLOCKMAP_TEST_WEDGE: blocking" "$log"
check "agent $victim found its participant wedged and made it anew" \
  grep -q "its DDS participant is wedged" "$log"
check "its stats count one wedge" \
  test "$(json "$work/run/logs/agent-$victim.stats.json" "m['participant_wedged']")" = 1
check "the old participant stayed wedged to the end (no clean-up, _exit)" \
  grep -q "ending without Fast DDS's clean-up" "$log"
check "no other process found its participant wedged" \
  bash -c "! grep -l 'its DDS participant is wedged' '$work'/run/logs/*.log | grep -v 'agent-$victim.log'"
"$bin/flockmap" sim --scenario "$work/s.yaml" --out "$work/sim" --quiet
check "no agent was lost (metrics.json)" test "$(json "$work/run/metrics.json" "m['drops']")" = 0
check "map.csv is byte-identical to flockmap sim's" cmp "$work/run/map.csv" "$work/sim/map.csv"
check "trajectories.csv is byte-identical too" cmp "$work/run/trajectories.csv" "$work/sim/trajectories.csv"
check "series.csv is byte-identical too" cmp "$work/run/series.csv" "$work/sim/series.csv"
finish

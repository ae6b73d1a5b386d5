#!/usr/bin/env bash
# A flood of forged far-future samples (tests/dds/flood_publisher.cpp: iterates naming every
# agent from an id the swarm keeps for joiners, each of a new key, every eighth longer than
# any genuine sample) for 20 s leaves an agent's resident memory within +10% of what it was
# when the flood began (the far-future ones are refused before they are converted, the
# oversized ones find no payload in the reader's fixed pool, and once the run has caught up
# with the flood's steps, 1000 on, they are refused before they are converted as the
# iterates of an id that has sent nothing else: converted and queued for the agent's thread,
# they took agent 0 from +3.7 % to +7.7 .. +9.8 %); the run completes with the map of the
# run without it. Budget: about 60 s (the run, 10 to 30 s, and the flood).
# usage (inside scripts/netns-run): flood.sh BIN_DIR SOURCE_DIR DOMAIN FLOOD_PUBLISHER
source "$(dirname "$0")/lib.sh"
bin=$1 src=$2 domain=$3 flood=$4
# The paper run, with ids 7 to 9 kept for joiners. The flood goes on after the run if the run
# is done first.
cp "$src/scenarios/paper.yaml" "$work/s.yaml"
sed -i -E 's/^(  count: 7 .*)$/\1\n  capacity: 10/' "$work/s.yaml"

rss_kb() { awk '/^VmRSS:/ {print $2}' "/proc/$1/status" 2>/dev/null; }

"$bin/flockmap" run --scenario "$work/s.yaml" --out "$work/run" --domain "$domain" \
  --no-plots >"$work/run.out" 2>&1 &
run_pid=$!
cleanup_pids+=($run_pid)
check "the swarm gets going" wait_for_steps "$work/run" 200
victim=$(agent_pid "$work/run" 0)
check "agent 0 runs" test -n "$victim"
sleep 1
before=$(rss_kb "$victim")
# Iterates of the sensing steps (every 10) from 1000 on, with the paper's 483 cells and 10
# rounds, and its sensing range: what a genuine agent 9 could send, but far ahead.
"$flood" "$domain" 20 9 10 483 10 1000 4449 10 1.6 >"$work/flood.out" 2>&1 &
flood_pid=$!
cleanup_pids+=($flood_pid)
most=$before
while kill -0 "$flood_pid" 2>/dev/null; do
  now=$(rss_kb "$victim")
  [[ -n $now ]] && ((now > most)) && most=$now
  sleep 0.5
done
wait "$flood_pid"
flood_rc=$?
cat "$work/flood.out"
check "the flood ran its 20 s" test $flood_rc -eq 0
echo "     agent 0 resident: ${before} kB when the flood began, at most ${most} kB during it"
check "agent 0's resident memory stayed within +10% (${before} -> ${most} kB)" \
  test $((most * 10)) -le $((before * 11))
wait "$run_pid"
rc=$?
tail -n 5 "$work/run.out"
check "the run completes with exit 0" test $rc -eq 0
((rc == 0)) || show_logs "$work/run"
check "agent 0 refused the far-future iterates" \
  grep -q "rejected a sample on flockmap/consensus: an iterate of step [0-9]*, after this agent's" \
  "$work/run/logs/agent-0.log"
check "agent 0 refused the stranger's iterates once it had caught up with their steps" \
  grep -q "rejected a sample on flockmap/consensus: an iterate of agent 9, which is not a member" \
  "$work/run/logs/agent-0.log"
"$bin/flockmap" sim --scenario "$work/s.yaml" --out "$work/sim" --quiet --no-plots
check "map.csv is byte-identical to the run without the flood" \
  cmp "$work/run/map.csv" "$work/sim/map.csv"
finish

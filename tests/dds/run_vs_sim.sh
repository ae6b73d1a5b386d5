#!/usr/bin/env bash
# `flockmap run` with 7 agent processes reproduces `flockmap sim` bit for bit, loses no one,
# and the leader's samples reach the informed agents' DataReaders and no other agent's.
# usage (inside scripts/netns-run): run_vs_sim.sh BIN_DIR SOURCE_DIR DOMAIN
# FLOCKMAP_TEST_DDS_ARGS: more arguments to flockmap run (the ThreadSanitizer run's longer lease).
source "$(dirname "$0")/lib.sh"
bin=$1 src=$2 domain=$3
steps=600
short_scenario "$src" $steps "$work/s.yaml" || exit 1

"$bin/flockmap" run --scenario "$work/s.yaml" --out "$work/run" --domain "$domain" \
  ${FLOCKMAP_TEST_DDS_ARGS:-} >"$work/run.out" 2>&1
rc=$?
cat "$work/run.out"
check "flockmap run exits 0" test $rc -eq 0
((rc == 0)) || show_logs "$work/run"
"$bin/flockmap" sim --scenario "$work/s.yaml" --out "$work/sim" --quiet
check "map.csv is byte-identical to flockmap sim's" cmp "$work/run/map.csv" "$work/sim/map.csv"
check "trajectories.csv is byte-identical too" cmp "$work/run/trajectories.csv" "$work/sim/trajectories.csv"
check "series.csv is byte-identical too" cmp "$work/run/series.csv" "$work/sim/series.csv"
check "no agent was lost (metrics.json)" test "$(json "$work/run/metrics.json" "m['drops']")" = 0
check "the summary says no agent was lost" grep -q "no agent was lost" "$work/run.out"
check "no agent went on without a member it kept (metrics.json went_without)" \
  test "$(json "$work/run/metrics.json" "len(m['went_without'])")" = 0
check "no agent timed out on a peer (metrics.json agent_timeouts)" \
  test "$(json "$work/run/metrics.json" "m['agent_timeouts']")" = 0
# Local waiting: the agents went on without member poses that could not be their neighbours'
# (and the files above are the lock-step's all the same).
read -r not_waited member_poses < <(json "$work/run/metrics.json" "f\"{m['poses_not_waited_for']} {m['member_poses']}\"")
check "the agents went on without $not_waited of $member_poses member poses (local waiting)" \
  test "$not_waited" -gt 0 -a "$member_poses" -eq $((steps * 7 * 6))

informed=$(sed -n 's/.*step 0: informed agents \([0-9,]*\).*/\1/p' "$work/run/logs/leader.log" | head -n 1)
check "the leader chose 2 informed agents ($informed)" test "$(echo "$informed" | tr ',' '\n' | grep -c .)" = 2
for i in 0 1 2 3 4 5 6; do
  got=$(json "$work/run/logs/agent-$i.stats.json" "m['topics']['flockmap/leader']['received']")
  if [[ ",$informed," == *",$i,"* ]]; then
    check "informed agent $i's leader DataReader got all $steps commands (got $got)" test "$got" = $steps
  else
    check "uninformed agent $i's leader DataReader got no sample (got $got)" test "$got" = 0
  fi
done

# An iterate goes only to the agents it names (its sender's neighbours), filtered by the
# writer: the agents received far fewer than all-to-all (mean_neighbours is about 2.9 of 6),
# and every sender's writer evaluated the filter.
received=0 all=0
for i in 0 1 2 3 4 5 6; do
  received=$((received + $(json "$work/run/logs/agent-$i.stats.json" "m['topics']['flockmap/consensus']['received']")))
  all=$((all + 6 * $(json "$work/run/logs/agent-$i.stats.json" "m['topics']['flockmap/consensus']['sent']")))
  evaluations=$(json "$work/run/logs/agent-$i.stats.json" "m['filter_evaluations']")
  check "agent $i's consensus writer evaluated the recipients' filter ($evaluations times)" \
    test "$evaluations" -gt 0
done
check "the agents received only the iterates that name them: $received of $all all-to-all" \
  test $((received * 10)) -lt $((all * 7))

# Any estimate_every: the leader's pacing does not depend on it (25 used to stall the run).
# With a speed bound that binds (the flock peaks at 0.70 near step 28): the agents' clamps
# are counted in their processes and add up in metrics.json to sim's count.
sed -E -e 's/^  estimate_every: .*/  estimate_every: 25/' -e 's/^  max_speed: .*/  max_speed: 0.5/' \
  "$work/s.yaml" >"$work/e25.yaml"
sed -i -E "s/^  steps: $steps/  steps: 300/" "$work/e25.yaml"
timeout 120 "$bin/flockmap" run --scenario "$work/e25.yaml" --out "$work/run25" --domain "$domain" \
  --no-plots ${FLOCKMAP_TEST_DDS_ARGS:-} >"$work/run25.out" 2>&1
rc=$?
check "estimate_every 25: flockmap run exits 0" test $rc -eq 0
((rc == 0)) || show_logs "$work/run25"
"$bin/flockmap" sim --scenario "$work/e25.yaml" --out "$work/sim25" --quiet --no-plots
check "estimate_every 25: map.csv is byte-identical to sim's" cmp "$work/run25/map.csv" "$work/sim25/map.csv"
clamps=$(json "$work/run25/metrics.json" "m['speed_clamps']")
check "max_speed 0.5: the agents' speed was clamped ($clamps times), as often as in sim" \
  test "$clamps" -gt 0 -a "$clamps" = "$(json "$work/sim25/metrics.json" "m['speed_clamps']")"
finish

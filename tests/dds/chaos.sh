#!/usr/bin/env bash
# A process that publishes malformed samples on every topic during a run crashes nothing, and
# the run's map.csv is byte-identical to the same run without it.
# usage (inside scripts/netns-run): chaos.sh BIN_DIR SOURCE_DIR DOMAIN CHAOS_PUBLISHER
source "$(dirname "$0")/lib.sh"
bin=$1 src=$2 domain=$3 chaos=$4
short_scenario "$src" 600 "$work/s.yaml" || exit 1

# 8 s of hostile samples (FLOCKMAP_TEST_CHAOS_SECONDS: longer in the AddressSanitizer build,
# whose monitor may not be up within 8 s under load; tests/CMakeLists.txt).
"$chaos" "$domain" "${FLOCKMAP_TEST_CHAOS_SECONDS:-8}" 7 483 >"$work/chaos.out" 2>&1 &
chaos_pid=$!
cleanup_pids+=($chaos_pid)
sleep 0.5
"$bin/flockmap" run --scenario "$work/s.yaml" --out "$work/run" --domain "$domain" >"$work/run.out" 2>&1
rc=$?
wait $chaos_pid
chaos_rc=$?
cat "$work/chaos.out" "$work/run.out"
check "the hostile publisher ran" test $chaos_rc -eq 0
check "the run completes with exit 0" test $rc -eq 0
((rc == 0)) || show_logs "$work/run"
"$bin/flockmap" sim --scenario "$work/s.yaml" --out "$work/sim" --quiet
check "map.csv is byte-identical to the run without it" cmp "$work/run/map.csv" "$work/sim/map.csv"
rejected=$(json "$work/run/metrics.json" "m['dds_rejected']")
check "the monitor counted the hostile samples it rejected ($rejected)" test "$rejected" -gt 0
track_rejected=$(json "$work/run/metrics.json" "m['dds_topics']['flockmap/track']['rejected']")
check "the monitor rejected the hostile pose tracks ($track_rejected)" test "$track_rejected" -gt 0
agent_rejected=$(json "$work/run/logs/agent-0.stats.json" "sum(t['rejected'] for t in m['topics'].values())")
check "agent 0 counted the hostile samples it rejected ($agent_rejected)" test "$agent_rejected" -gt 0
pose_rejected=$(json "$work/run/logs/agent-0.stats.json" "m['topics']['flockmap/pose']['rejected']")
check "agent 0 rejected hostile poses, written where the agents read them ($pose_rejected)" \
  test "$pose_rejected" -gt 0
check "no agent was lost" test "$(json "$work/run/metrics.json" "m['drops']")" = 0
# Every far step the hostile publisher sends is a new number; the log says so a few times per
# kind of reason, not once per number (it grew without bound, as did the table behind it).
far=$(grep -c "rejected a sample on flockmap/pose: step [0-9]* outside" "$work/run/logs/agent-0.log")
all=$(grep -c "rejected a sample" "$work/run/logs/agent-0.log")
check "agent 0 logged the far-step poses $far times (at most 3), $all rejections in all (at most 200)" \
  test "$far" -le 3 -a "$all" -le 200
finish

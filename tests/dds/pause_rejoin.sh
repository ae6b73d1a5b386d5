#!/usr/bin/env bash
# An agent paused (SIGSTOP) for more than twice its participant lease is dropped by the others
# at an agreed step; resumed, it asks to join again, is admitted at an agreed step, and runs to
# the last step. The run exits 0 and reports the loss and the rejoin. The agent says it made its
# participant anew (DdsBus::reopen): as it was, it would not be heard again (DDS Security
# handshakes; shared-memory ports that its peers made anew while it was stopped).
# usage (inside scripts/netns-run): pause_rejoin.sh BIN_DIR SOURCE_DIR DOMAIN
source "$(dirname "$0")/lib.sh"
bin=$1 src=$2 domain=$3
lease=3
# The whole paper run (4449 steps), so that the swarm is still running when the agent resumes.
"$bin/flockmap" run --out "$work/run" --domain "$domain" --lease $lease ${FLOCKMAP_TEST_DDS_ARGS:-} >"$work/run.out" 2>&1 &
run=$!
cleanup_pids+=($run)
pause_agent "$work/run" $((2 * lease + 2))
await_run $run 200
rc=$?
cat "$work/run.out"
check "the run completes with exit 0" test $rc -eq 0
((rc == 0)) || show_logs "$work/run"
m=$work/run/metrics.json
check "the paused agent was dropped once" \
  test "$(json "$m" "[l['agent'] for l in m['lost_agents']]")" = "[$victim]"
check "and joined again later" \
  test "$(json "$m" "[j['agent'] for j in m['joined_agents'] if j['step'] > m['lost_agents'][0]['step']]")" = "[$victim]"
steps=$(json "$m" "m['steps']")
last=$(awk -F, -v a="$victim" -v s=$((steps - 1)) 'NR > 1 && $1 == s && $2 == a' "$work/run/trajectories.csv" | wc -l)
check "its trajectory reaches the last step" test "$last" -eq 1
check "no late membership change" test "$(json "$m" "m['membership_late_changes']")" = 0
check "the agent says it rejoined" grep -q "joined the swarm" "$work/run/logs/agent-$victim.log"
check "it made its participant anew" grep -q "making its participant anew" "$work/run/logs/agent-$victim.log"
finish

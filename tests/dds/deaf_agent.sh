#!/usr/bin/env bash
# An agent that goes deaf (every UDP packet to its ports dropped, while what it sends still
# goes out) sees every peer's lease run out at once, as after a pause, makes its participant
# anew (new ports, which it hears on), and writes again all it wrote in its last two steps: it
# goes on as a member (or, if its peers agreed that it left meanwhile, joins again) to the last
# step, the run exits 0, no other agent is lost, and the map is as good as the centralised
# fusion's. Over UDP on
# 127.0.0.1 (`--profile peers`), so that a firewall rule can make one process deaf; what
# shared memory does to a starved or paused process's port is the same to it (MEMBERSHIP.md,
# "A paused process").
# usage (inside scripts/netns-run): deaf_agent.sh BIN_DIR SOURCE_DIR DOMAIN
source "$(dirname "$0")/lib.sh"
bin=$1 src=$2 domain=$3
lease=3
short_scenario "$src" 2000 "$work/s.yaml" || exit 1
"$bin/flockmap" run --scenario "$work/s.yaml" --out "$work/run" --domain "$domain" \
  --profile peers --peers 127.0.0.1 --lease $lease --timeout 10 >"$work/run.out" 2>&1 &
run=$!
cleanup_pids+=($run)
wait_for_steps "$work/run" 300
victim=$(first_uninformed "$work/run")
pid=$(agent_pid "$work/run" "$victim")
check "agent $victim is running (pid $pid)" test -n "$pid"
# Its UDP ports: the participant's discovery and data ports, and any other it listens on.
ports=$(ss -H -u -a -n -p | awk -v p="pid=$pid," 'index($0, p) { n = split($4, a, ":"); print a[n] }' |
  sort -un | paste -sd, -)
check "it listens on UDP ports ($ports)" test -n "$ports"
nft -f - <<NFT
table inet flockmap_deaf {
  chain input {
    type filter hook input priority 0; policy accept;
    udp dport { $ports } counter drop
  }
}
NFT
check "its ports are cut off" nft list table inet flockmap_deaf
await_run $run 240
rc=$?
dropped=$(nft list table inet flockmap_deaf 2>/dev/null | grep -o 'packets [0-9]*' | head -1)
nft delete table inet flockmap_deaf 2>/dev/null
cat "$work/run.out"
echo "dropped on its old ports: $dropped"
check "the run completes with exit 0" test $rc -eq 0
((rc == 0)) || show_logs "$work/run"
m=$work/run/metrics.json
lost=$(json "$m" "[l['agent'] for l in m['lost_agents']]")
check "no agent but the deaf one was lost ($lost)" test "$lost" = "[]" -o "$lost" = "[$victim]"
steps=$(json "$m" "m['steps']")
last=$(awk -F, -v a="$victim" -v s=$((steps - 1)) 'NR > 1 && $1 == s && $2 == a' "$work/run/trajectories.csv" | wc -l)
check "its trajectory reaches the last step" test "$last" -eq 1
check "it made its participant anew" grep -q "making its participant anew" "$work/run/logs/agent-$victim.log"
if [ "$lost" != "[]" ]; then
  check "dropped: it joined again later" \
    test "$(json "$m" "[j['agent'] for j in m['joined_agents'] if j['step'] > m['lost_agents'][0]['step']]")" = "[$victim]"
fi
# Its neighbours may have gone on without it for a moment while it was made anew (its old
# participant went before the new one was heard), so the run need not be sim's bit for bit;
# its map must be as good as the centralised fusion of the same run's measurements.
check "the map is as good as the centralised fusion (rmse $(json "$m" "round(m['rmse'], 5)") against $(json "$m" "round(m['centralized_rmse'], 5)"))" \
  python3 -c "
import json, sys
m = json.load(open(sys.argv[1]))
sys.exit(not (m['rmse'] <= 1.05 * m['centralized_rmse']))" "$m"
finish

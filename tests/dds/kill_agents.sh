#!/usr/bin/env bash
# kill -9 of one uninformed and one informed agent mid-run: the run still completes (exit 0),
# a new agent is informed within 50 steps, coverage stays at least 0.85, and metrics.json and
# the summary report the losses.
# usage (inside scripts/netns-run): kill_agents.sh BIN_DIR SOURCE_DIR DOMAIN
source "$(dirname "$0")/lib.sh"
bin=$1 src=$2 domain=$3

"$bin/flockmap" run --out "$work/run" --domain "$domain" --lease 2 >"$work/run.out" 2>&1 &
run=$!
cleanup_pids+=($run)
for _ in $(seq 1 300); do
  grep -q "informed agents" "$work/run/logs/leader.log" 2>/dev/null && break
  sleep 0.1
done
informed=$(sed -n 's/.*step 0: informed agents \([0-9,]*\).*/\1/p' "$work/run/logs/leader.log" | head -n 1)
victim_informed=${informed%%,*}
victim_plain=""
for i in 0 1 2 3 4 5 6; do
  [[ ",$informed," == *",$i,"* ]] || { victim_plain=$i; break; }
done
echo "informed at start: $informed; killing agent $victim_plain (uninformed) and agent $victim_informed (informed)"
# Mid-run: once the flock is sweeping (the monitor is past step 1200).
for _ in $(seq 1 900); do
  [[ -f $work/run/series.csv && $(wc -l <"$work/run/series.csv") -gt 1200 ]] && break
  sleep 0.1
done
for v in $victim_plain $victim_informed; do
  pid=$(pgrep -f "flockmap-agent --id $v --scenario $work/run/" | head -n 1)
  check "agent $v is running (pid $pid)" test -n "$pid"
  [[ -n $pid ]] && kill -9 "$pid"
done
wait $run
rc=$?
cat "$work/run.out"
check "the run completes with exit 0" test $rc -eq 0
((rc == 0)) || show_logs "$work/run"
m=$work/run/metrics.json
check "metrics.json lists both lost agents" \
  test "$(json "$m" "sorted(l['agent'] for l in m['lost_agents'])")" = "$(python3 -c "print(sorted([$victim_plain, $victim_informed]))")"
check "the summary reports the losses" grep -q "lost agent $victim_informed" "$work/run.out"
delay=$(json "$m" "min((c['step'] - l['step']) for l in m['lost_agents'] if l['agent'] == $victim_informed for c in m['informed_changes'] if c['step'] >= l['step'] and $victim_informed not in c['informed'])")
check "a new agent is informed within 50 steps of the loss (took $delay)" test "$delay" -le 50
coverage=$(json "$m" "m['coverage']")
check "coverage stays at least 0.85 ($coverage)" python3 -c "import sys; sys.exit(0 if $coverage >= 0.85 else 1)"
finish

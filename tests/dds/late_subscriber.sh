#!/usr/bin/env bash
# A tool written only against the IDL and the documented QoS receives the map topic, both when
# it starts before the monitor and when it starts long after (transient-local).
# usage (inside scripts/netns-run): late_subscriber.sh BIN_DIR SOURCE_DIR DOMAIN SUBSCRIBER
source "$(dirname "$0")/lib.sh"
bin=$1 src=$2 domain=$3 subscriber=$4
short_scenario "$src" 1500 "$work/s.yaml" || exit 1

"$subscriber" "$domain" 60 0 >"$work/early.out" 2>&1 &
early=$!
cleanup_pids+=($early)
"$bin/flockmap" run --scenario "$work/s.yaml" --out "$work/run" --domain "$domain" --quiet &
run=$!
cleanup_pids+=($run)
# Wait until the monitor is well into the run (bounded).
for _ in $(seq 1 600); do
  [[ -f $work/run/series.csv && $(wc -l <"$work/run/series.csv") -gt 600 ]] && break
  sleep 0.1
done
check "the run got past step 600" test "$(wc -l <"$work/run/series.csv")" -gt 600
start=$(date +%s.%N)
"$subscriber" "$domain" 10 300 >"$work/late.out" 2>&1
late_rc=$?
took=$(python3 -c "import sys; print(round(float(sys.argv[2]) - float(sys.argv[1]), 2))" "$start" "$(date +%s.%N)")
cat "$work/late.out"
check "a subscriber started late gets the latest map at once (${took} s)" test $late_rc -eq 0
wait $run
rc=$?
check "the run completes" test $rc -eq 0
((rc == 0)) || show_logs "$work/run"
wait $early
early_rc=$?
cat "$work/early.out"
check "a subscriber started before the monitor got a map" test $early_rc -eq 0
check "the map has the paper grid (23 x 21)" grep -q "nx=23 ny=21" "$work/late.out"
finish

#!/usr/bin/env bash
# Another vendor's DDS reads the map: flockmap-cyclone-map-reader (Eclipse Cyclone DDS, built
# from idl/flockmap.idl by idlc alone, configured as the README says) beside a swarm. One
# reader starts before the monitor, one after it has published maps; both receive the final map
# (step = steps - 1) and write the same text for every number as the monitor's map.csv (MODE
# final). While the swarm is held (its leader stopped, so the monitor publishes nothing new),
# a reader started then gets the monitor's latest map at once: transient-local, not a sample
# that came later (MODE held: its own test, so that a swarm that does not recover from the stopped leader
# is told apart from a reader that fails). Only the leader is stopped: stopping all 8 processes
# of the swarm one after the other for 12 s left the run stuck for good.
# usage (inside scripts/netns-run): cyclone_reader.sh BIN_DIR SOURCE_DIR DOMAIN READER MODE
source "$(dirname "$0")/lib.sh"
bin=$1 src=$2 domain=$3 reader=$4 mode=$5
if [[ ! -x $reader ]]; then
  echo "FAIL flockmap-cyclone-map-reader was not built ($reader): install cyclonedds-dev and" \
       "cyclonedds-tools (scripts/deps.sh --tests) and configure again"
  exit 1
fi
# Bad arguments: exit 2, naming the option, before any DDS.
"$reader" --domain 300 >/dev/null 2>"$work/bad.err"
check "--domain 300 is refused (exit 2), naming --domain" \
  test $? -eq 2 -a -n "$(grep -- "--domain must be" "$work/bad.err")"
"$reader" --timeout >/dev/null 2>"$work/bad.err"
check "--timeout without a value is refused (exit 2)" \
  test $? -eq 2 -a -n "$(grep -- "missing value after '--timeout'" "$work/bad.err")"
steps=300
short_scenario "$src" $steps "$work/s.yaml" || exit 1
# The README's configuration (loopback only, unicast, ParticipantIndex none).
export CYCLONEDDS_URI=file://$src/tools/cyclone_map_reader/cyclonedds-loopback.xml

if [[ $mode == final ]]; then
  "$reader" --domain "$domain" --timeout 150 --out "$work/early.csv" 2>"$work/early.err" &
  early=$!
  cleanup_pids+=($early)
  sleep 0.5
fi
"$bin/flockmap" run --scenario "$work/s.yaml" --out "$work/run" --domain "$domain" --lease 30 --timeout 120 \
  --quiet >"$work/run.out" 2>&1 &
run=$!
cleanup_pids+=($run)
check "the monitor has published maps (past step 60)" wait_for_steps "$work/run" 60

if [[ $mode == held ]]; then
  # Freeze the leader (SIGSTOP): the informed agents wait for its commands and the others for
  # them, and the monitor for its states, so once the monitor has used what it has, it publishes
  # nothing new. When its checkpoint (written just before each map it publishes) has stayed the
  # same for 1.5 s, that step's map is its latest.
  leader=$(pgrep -f "flockmap-leader .*$work/run/")
  check "the leader is running (pid $leader)" test -n "$leader"
  kill -STOP $leader
  checkpoint_step() { json "$work/run/checkpoint.json" "m['step']" 2>/dev/null; }
  last=$(checkpoint_step) same=0
  for _ in $(seq 1 80); do
    sleep 0.25
    now=$(checkpoint_step)
    if [[ $now == "$last" ]]; then same=$((same + 1)); else same=0 last=$now; fi
    ((same >= 6)) && break
  done
  check "the monitor's latest map is of step $last, since 1.5 s" test "$same" -ge 6
  "$reader" --domain "$domain" --timeout 10 --any --out "$work/frozen.csv" 2>"$work/frozen.err"
  frozen_rc=$?
  kill -CONT $leader
  cat "$work/frozen.err"
  check "a reader started then gets that map (transient-local)" test $frozen_rc -eq 0
  check "of step $last" grep -q "map of step $last (steps $steps)" "$work/frozen.err"
  wait $run
  rc=$?
  check "the run completes after the leader resumed" test $rc -eq 0
  ((rc == 0)) || show_logs "$work/run"
  finish
  exit
fi

"$reader" --domain "$domain" --timeout 150 --out "$work/late.csv" 2>"$work/late.err" &
late=$!
cleanup_pids+=($late)
wait $run
rc=$?
cat "$work/run.out"
check "the run completes" test $rc -eq 0
((rc == 0)) || show_logs "$work/run"
wait $early
early_rc=$?
wait $late
late_rc=$?
cat "$work/early.err" "$work/late.err"
check "the reader started before the monitor got the final map" test $early_rc -eq 0
check "the reader started after the monitor published got the final map" test $late_rc -eq 0
final="map of step $((steps - 1)) (steps $steps), 23 x 21 cells"
check "both maps are of the last step, on the paper grid" \
  test "$(grep -c "$final" "$work/early.err" "$work/late.err" | grep -c ':1$')" -eq 2

# The same text as map.csv, number for number: its x, y, estimate and confidence columns.
cut -d, -f1,2,4,5 "$work/run/map.csv" >"$work/expected.csv"
check "map.csv has 23 x 21 cells" test "$(wc -l <"$work/expected.csv")" -eq $((23 * 21 + 1))
unknown=$(grep -c ',nan,nan$' "$work/expected.csv")
known=$((23 * 21 - unknown))
check "with known cells ($known) and unknown ones" test "$unknown" -gt 0 -a "$known" -gt 0
check "both readers counted $known known cells" \
  test "$(grep -c " $known known" "$work/early.err" "$work/late.err" | grep -c ':1$')" -eq 2
check "the early reader's CSV equals map.csv's columns byte for byte" \
  cmp "$work/expected.csv" "$work/early.csv"
check "the late reader's CSV equals map.csv's columns byte for byte" \
  cmp "$work/expected.csv" "$work/late.csv"
finish

#!/usr/bin/env bash
# Ctrl-C, or the loss of a monitor that cannot be restarted, stops the whole local swarm
# cleanly: a clear message, exit status 1, no process left behind, no stale shared-memory
# segment; after Ctrl-C, what the swarm had is written and marked incomplete. (A lost leader is
# restarted: dds_kill_leader; so is a lost monitor with its checkpoint: dds_kill_monitor.)
# usage (inside scripts/netns-run, which gives this test a private /dev/shm):
#   stop_cleanly.sh BIN_DIR SOURCE_DIR DOMAIN
source "$(dirname "$0")/lib.sh"
bin=$1 src=$2 domain=$3
short_scenario "$src" 3000 "$work/s.yaml" || exit 1

# run_and_stop NAME HOW: starts a run, waits until it is well under way, stops it HOW
# (int: SIGINT to the launcher; leader / monitor: kill -9 of that process), and checks.
run_and_stop() {
  local name=$1 how=$2 out=$work/$1
  "$bin/flockmap" run --scenario "$work/s.yaml" --out "$out" --domain "$domain" >"$work/$name.out" 2>&1 &
  local run=$!
  cleanup_pids+=($run)
  for _ in $(seq 1 300); do
    [[ -f $out/series.csv && $(wc -l <"$out/series.csv") -gt 300 ]] && break
    sleep 0.1
  done
  case $how in
    int) kill -INT $run ;;
    leader) pkill -9 -f "flockmap-leader --scenario $out/" ;;
    monitor)  # with nothing to take up: paused, its checkpoint removed, killed
      pkill -STOP -f "flockmap-monitor --scenario $out/"
      rm -f "$out/checkpoint.json"
      pkill -9 -f "flockmap-monitor --scenario $out/" ;;
  esac
  local rc=0
  timeout 30 tail --pid=$run -f /dev/null || rc=124
  wait $run
  rc=$?
  cat "$work/$name.out" | tail -n 3
  check "$name: flockmap run exits 1 (got $rc)" test $rc -eq 1
  check "$name: it says why" grep -q "stopped:" "$work/$name.out"
  sleep 0.5
  check "$name: no flockmap process is left" bash -c "! pgrep -f 'flockmap-(agent|leader|monitor) --scenario $out/' >/dev/null"
  check "$name: no stale shared-memory segment is left ($(ls /dev/shm | wc -l) files in /dev/shm)" \
    bash -c "[[ -z \$(ls /dev/shm) ]]"
  if [[ $how == monitor ]]; then
    check "$name: it says the monitor was lost" grep -q "the monitor was lost" "$work/$name.out"
    check "$name: and did not restart it" bash -c "! grep -q 'restarting it' '$work/$name.out'"
  else
    # What the swarm had is kept: the map and the metrics, marked incomplete, and the pictures.
    check "$name: map.csv of what it had" test -s "$out/map.csv"
    check "$name: metrics.json says incomplete" \
      test "$(json "$out/metrics.json" "m['status'], 0 < m['steps_completed'] < 3000")" = "incomplete True"
    check "$name: and why ($(json "$out/metrics.json" "m.get('incomplete_reason')"))" \
      test "$(json "$out/metrics.json" "'incomplete_reason' in m")" = True
    check "$name: the pictures of what it had" test -s "$out/maps.png"
    check "$name: the launcher says what it kept" grep -q "marked incomplete" "$work/$name.out"
  fi
}

run_and_stop interrupt int
run_and_stop monitor_lost monitor
finish

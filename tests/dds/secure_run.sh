#!/usr/bin/env bash
# A secure swarm (docs/SECURITY.md), 7 agents, 300 steps:
# - the plain run, with /dev/shm searched for the map's doubles while it runs: found (the
#   positive control of the search);
# - `flockmap run --secure auto` with impostors that have no certificate, named like the
#   leader, the monitor and agents (hostile samples under those names), started before and
#   during the run; while it runs: a tool with the tool certificate reads the map, one without
#   reads nothing; what each certificate may create (agent 2's cannot write for agent 3);
#   agent 2's certificate writing poses that claim to be agent 3 in its own partition; and
#   /dev/shm searched for the map's doubles: none found (the swarm does use shared memory,
#   with only protected messages in it, in files that it makes readable by its user alone);
# - the secure run exits 0 with map.csv, trajectories.csv and series.csv byte-identical to the
#   plain run's and flockmap sim's.
# usage (inside scripts/netns-run): secure_run.sh BIN_DIR SOURCE_DIR DOMAIN CHAOS_PUBLISHER
#   MAP_SUBSCRIBER SECURE_WRITER
source "$(dirname "$0")/lib.sh"
source "$(dirname "$0")/secure_patterns.sh"
bin=$1 src=$2 domain=$3 chaos=$4 mapsub=$5 swriter=$6
short_scenario "$src" 300 "$work/s.yaml" || exit 1
"$bin/flockmap" sim --scenario "$work/s.yaml" --out "$work/sim" --quiet --no-plots || exit 1

# The map's doubles (from sim's map.csv: the runs' are equal) and the poses' as byte patterns
# (secure_patterns.sh). The final map is in shared memory only briefly, every pose all along.
swarm_patterns "$work/sim" "$work/patterns" || exit 1
echo "searching /dev/shm for $map_n of the map's doubles and $pose_n of the poses'"

# scan_shm OUT: every 0.3 s until killed, what /dev/shm holds of the patterns, into OUT.map
# and OUT.pose, and the mode of every shared-memory file the swarm's processes have mapped
# (not the impostors': they make world-readable segments of their own) into OUT.modes
scan_shm() {
  : >"$1.map"
  : >"$1.pose"
  : >"$1.modes"
  while true; do
    cat /dev/shm/* 2>/dev/null >"$1.now"
    matches "$work/patterns.map" "$1.now" >>"$1.map"
    matches "$work/patterns.pose" "$1.now" >>"$1.pose"
    rm -f "$1.now"
    for pid in $(pgrep -f 'bin/flockmap-(agent|leader|monitor) '); do
      grep -o '/dev/shm/fastrtps_[^ ]*' "/proc/$pid/maps" 2>/dev/null | sort -u |
        xargs -r stat -c '%a %n' 2>/dev/null >>"$1.modes"
    done
    sleep 0.3
  done
}
# modes OUT: "A of B" for the shared-memory files mapped that other users could read, of all
modes() {
  printf '%s of %s' "$(LC_ALL=C sort -u "$1" | grep -vc '^600 ')" "$(LC_ALL=C sort -u "$1" | grep -c .)"
}

# 1. The plain run (the positive control of the search).
scan_shm "$work/plain.shm" &
scanner=$!
cleanup_pids+=($scanner)
timeout 120 "$bin/flockmap" run --scenario "$work/s.yaml" --out "$work/plain" --domain "$domain" \
  --no-plots >"$work/plain.out" 2>&1
rc=$?
kill "$scanner"
wait "$scanner" 2>/dev/null
check "plain run exits 0" test $rc -eq 0
((rc == 0)) || show_logs "$work/plain"
check "plain run: map.csv is byte-identical to flockmap sim's" cmp "$work/plain/map.csv" "$work/sim/map.csv"
pm=$(found "$work/plain.shm.map") pp=$(found "$work/plain.shm.pose")
check "plain run: /dev/shm held the swarm's doubles while it ran (the map's: $pm of $map_n, the poses': $pp of $pose_n)" \
  test $((pm + pp)) -gt 0
pmodes=$(modes "$work/plain.shm.modes")
check "plain run: the swarm's shared-memory files are readable by other users ($pmodes)" \
  grep -q '^644 ' "$work/plain.shm.modes"
check "plain run: flockmap run says anyone on the domain can speak for any process" \
  grep -q "without --secure anyone on DDS domain $domain can speak for any process" "$work/plain.out"
check "plain run: so does each process's log (agent 0's)" \
  grep -q "without --secure anyone on DDS domain $domain can speak for anyone" "$work/plain/logs/agent-0.log"

# 2. The secure run, impostors (no certificate) started before it.
impostor() {  # impostor NAME SECONDS: hostile samples under NAME
  "$chaos" "$domain" "$2" 7 483 "$1" chaos >"$work/impostor-$1-$RANDOM.out" 2>&1 &
  cleanup_pids+=($!)
}
for name in flockmap-leader flockmap-monitor flockmap-agent-0; do impostor "$name" 90; done
sleep 1
scan_shm "$work/secure.shm" &
scanner=$!
cleanup_pids+=($scanner)
timeout 240 "$bin/flockmap" run --scenario "$work/s.yaml" --out "$work/secure" --domain "$domain" \
  --no-plots --secure auto >"$work/secure.out" 2>&1 &
run=$!
cleanup_pids+=($run)
certs=$work/secure/secure
# While it runs: once the monitor has written 20 steps.
check "the secure run has started (its monitor wrote 20 steps)" wait_for_steps "$work/secure" 20 120
check "--secure auto: the certificates are in the run's folder, mode 0700" \
  test "$(stat -c %a "$certs" 2>/dev/null)" = 700
for name in flockmap-agent-3 flockmap-leader flockmap-monitor; do impostor "$name" 60; done
"$mapsub" "$domain" 60 0 "$certs" >"$work/tool.out" 2>"$work/tool.err" &
tool=$!
"$mapsub" "$domain" 8 0 >"$work/no-cert-tool.out" 2>"$work/no-cert-tool.err" &
no_cert_tool=$!
# Agent 2's certificate, in its own partition, writing poses that say they are agent 3's, where
# every agent reads them (the beacons: neighbour-only poses, docs/LOCALITY.md).
"$swriter" "$domain" "$certs" flockmap-agent-2 write flockmap/pose flockmap-agent-2,beacon 6 3 >"$work/forger.out" 2>&1 &
forger=$!
cleanup_pids+=($tool $no_cert_tool $forger)
# can NAME write|read TOPIC PARTITION: what the certificate of NAME may create, from
# secure_writer's exit code (its stdout also holds Fast DDS's log of the refusal)
can() {
  "$swriter" "$domain" "$certs" "$1" "$2" "flockmap/$3" "$4" >>"$work/can.out" 2>>"$work/can.err"
  local rc=$?
  case $rc in 0) echo created ;; 3) echo refused ;; *) echo "failed (exit $rc)" ;; esac
}
# may created|refused LABEL NAME write|read TOPIC PARTITION: checks what can() says (once)
may() {
  local want=$1 label=$2 got
  shift 2
  got=$(can "$@")
  check "$label ($got)" test "$got" = "$want"
}
may refused "agent 2's certificate cannot create a writer of poses in agent 3's partition" flockmap-agent-2 write pose flockmap-agent-3
may refused "nor in every partition" flockmap-agent-2 write pose '*'
may created "it can in its own (the control)" flockmap-agent-2 write pose flockmap-agent-2
may created "and beside it in a tile" flockmap-agent-2 write pose flockmap-agent-2,tile/3/-4
may refused "but not beside agent 3's" flockmap-agent-2 write pose flockmap-agent-3,beacon
may created "and its iterates in a tile" flockmap-agent-2 write consensus flockmap-agent-2,tile/0/0
may refused "but not its other topics" flockmap-agent-2 write track flockmap-agent-2,tile/0/0
may refused "it cannot write the leader's commands" flockmap-agent-2 write leader flockmap-leader
may refused "nor the map" flockmap-agent-2 write map flockmap-monitor
may refused "the leader's certificate cannot write the map" flockmap-leader write map flockmap-monitor
may refused "the monitor's cannot write poses" flockmap-monitor write pose flockmap-agent-0
may created "the tool's can read the map" flockmap-tool read map '*'
may refused "but not the poses" flockmap-tool read pose '*'
may refused "nor write the map" flockmap-tool write map flockmap-monitor

wait "$tool"
tool_rc=$?
wait "$no_cert_tool"
no_cert_rc=$?
wait "$forger"
forger_rc=$?
wait "$run"
rc=$?
kill "$scanner"
wait "$scanner" 2>/dev/null
cat "$work/secure.out"
check "secure run with impostors exits 0" test $rc -eq 0
((rc == 0)) || show_logs "$work/secure"
check "secure run: map.csv is byte-identical to the plain run's and sim's" \
  cmp "$work/secure/map.csv" "$work/plain/map.csv"
check "trajectories.csv too" cmp "$work/secure/trajectories.csv" "$work/sim/trajectories.csv"
check "series.csv too" cmp "$work/secure/series.csv" "$work/sim/series.csv"
check "no agent was lost (metrics.json)" test "$(json "$work/secure/metrics.json" "m['drops']")" = 0
check "the tool with the tool certificate read the map ($(cat "$work/tool.out" "$work/tool.err"))" \
  bash -c "test $tool_rc -eq 0 && grep -q 'sane=1' '$work/tool.out'"
# Without a certificate a tool hears only the impostors (their maps have nx=-4: not sane).
check "the tool without a certificate read none of the swarm's maps (rc $no_cert_rc: $(cat "$work/no-cert-tool.out" "$work/no-cert-tool.err"))" \
  bash -c "test $no_cert_rc -eq 1 && ! grep -q 'sane=1' '$work/no-cert-tool.out'"
check "agent 2's certificate wrote poses as agent 3 in its own partition (rc $forger_rc, $(grep matched "$work/forger.out"))" \
  bash -c "test $forger_rc -eq 0 && grep -q created '$work/forger.out'"
rejected=0
for i in 0 1 3 4 5 6; do
  rejected=$((rejected + $(json "$work/secure/logs/agent-$i.stats.json" "m['topics']['flockmap/pose']['rejected']")))
done
check "the agents refused them: $rejected poses of agent 2's writer that claimed to be agent 3" \
  test "$rejected" -gt 0
check "logged as from the wrong sender" grep -q "rejected a sample on flockmap/pose: wrong sender" "$work/secure/logs/agent-0.log"
check "no process saw two live participants with one name (the impostors were never heard)" \
  bash -c "! grep -l 'two live participants' '$work/secure/logs/'*.log"
sm=$(found "$work/secure.shm.map") sp=$(found "$work/secure.shm.pose")
check "secure run: /dev/shm held none of them (the map's: $sm of $map_n, the poses': $sp of $pose_n)" \
  test $((sm + sp)) -eq 0
smodes=$(modes "$work/secure.shm.modes")
check "secure run: the swarm used shared memory, none of its files readable by other users ($smodes)" \
  bash -c "grep -q . '$work/secure.shm.modes' && ! grep -vq '^600 ' '$work/secure.shm.modes'"
LC_ALL=C sort -u "$work/secure.shm.modes" | grep -v '^600 ' | sed 's/^/     readable by others: /'
check "the processes said they run with DDS Security (agent 0's log)" \
  grep -q "DDS Security on" "$work/secure/logs/agent-0.log"
finish

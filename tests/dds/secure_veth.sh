#!/usr/bin/env bash
# What a secure swarm puts on a network: two test hosts A (10.231.98.1) and B (10.231.98.2)
# joined by one veth (hosts_lib.sh), A running the monitor, the leader and agents 0-3, B
# agents 4-6 (--profile peers), 300 steps, every frame that crosses the veth captured whole
# at B's end (two_hosts_capture.py --pcap, and the UDP datagrams with their IP fragments
# joined, --datagrams), then both searched for the map's doubles (estimate and confidence of
# every cell) and the poses' (x, y of every agent at every step) as 8-byte little-endian
# doubles (secure_patterns.sh), as on the wire:
# - a plain run first: the capture holds many of them (the positive control of the search:
#   B's agents send their poses and iterates to A, A's poses, iterates and the monitor's map
#   come to B);
# - then the same swarm, each process with its certificate (`--secure DIR`, a set made by
#   scripts/make-certs.sh): the capture holds none of them, while it holds as much traffic
#   and, in clear, the participant names of SPDP (the part DDS Security leaves in clear:
#   the search does see what is there to see).
# Both runs must finish with flockmap sim's map.csv, byte for byte.
# What makes this hold is make-certs.sh's governance: rtps_protection_kind ENCRYPT (every RTPS
# message between two authenticated participants encrypted and authenticated, AES-GCM),
# discovery_protection_kind and liveliness_protection_kind ENCRYPT, and for every topic
# data_protection_kind ENCRYPT (each sample's payload encrypted again with its writer's key);
# allow_unauthenticated_participants false (docs/SECURITY.md, "Governance, and why"). Measured
# (docs/SECURITY.md, "On the wire"): with all four protection kinds NONE the processes still
# authenticate, and this test's searches fail (the capture holds every double); either the
# RTPS protection or the data protection alone hides them.
#
# usage (inside scripts/netns-run): secure_veth.sh BIN_DIR SOURCE_DIR DOMAIN
# Both hosts and the veth are made inside netns-run's private namespace (hosts_lib.sh);
# FLOCKMAP_KEEP_TEST_DIR=1 keeps the logs, the captures (capture.pcap) and the certificates.
source "$(dirname "$0")/lib.sh"
source "$(dirname "$0")/hosts_lib.sh"
source "$(dirname "$0")/secure_patterns.sh"
bin=$1 src=$2 domain=$3
here=$(cd "$(dirname "$0")" && pwd) || exit 1
steps=300
limit=120        # seconds a run may take before its processes are killed (ctest TIMEOUT 360)
min_packets=300  # UDP packets each way of the veth, per run
trap 'hosts_del_all; cleanup' EXIT
for tool in ip python3 cmp openssl; do
  command -v "$tool" >/dev/null || { echo "FAIL $tool not found (scripts/deps.sh)"; exit 1; }
done
check "private /run/netns" hosts_sandbox || exit 1
check "a network for the test hosts (10.231.98.0/24)" hosts_switch 98 || exit 1
short_scenario "$src" $steps "$work/s.yaml" || exit 1
"$bin/flockmap" sim --scenario "$work/s.yaml" --out "$work/sim" --quiet --no-plots >/dev/null
check "flockmap sim (the reference) writes map.csv" test -s "$work/sim/map.csv"
swarm_patterns "$work/sim" "$work/patterns" || exit 1
echo "searching the captures for $map_n of the map's doubles and $pose_n of the poses'"
check "a certificate set for 7 agents (scripts/make-certs.sh)" \
  "$src/scripts/make-certs.sh" "$work/certs" 7
spec="monitor:A leader:A agent0:A agent1:A agent2:A agent3:A agent4:B agent5:B agent6:B"

# run NAME DDS_ARGS...: fresh hosts A and B, the capture on B's end of the veth, the swarm,
# the checks every run must pass; leaves the capture's figures in $dir/capture.json and the
# search's in map_found, pose_found and name_found.
run() {
  local name=$1
  map_found=0 pose_found=0 name_found=0
  shift
  local dir=$work/$name
  mkdir -p "$dir"
  cp "$work/s.yaml" "$dir/s.yaml"
  hosts_pair A B || { check "[$name] hosts A and B joined by a veth" false; return; }
  local ipA ipB
  ipA=$(hosts_ip A) ipB=$(hosts_ip B)
  ip netns exec B python3 "$here/two_hosts_capture.py" --pcap "$dir/capture.pcap" \
    --datagrams "$dir/capture.udp" eth0 "$ipA" "$ipB" "$dir/capture.json" $((limit + 60)) \
    2>"$dir/capture.err" &
  local capture=$!
  cleanup_pids+=($capture)
  for _ in $(seq 50); do [[ -e $dir/capture.json.ready ]] && break; sleep 0.1; done
  check "[$name] the capture on B's end of the veth is ready" test -e "$dir/capture.json.ready"
  hosts_swarm "$dir" "$limit" "$spec" --profile peers --peers "$ipA,$ipB" --domain "$domain" \
    --startup-timeout 30 "$@"
  kill -TERM "$capture"
  wait "$capture"
  echo "---- $name: ${swarm_secs} s"
  check "[$name] all 9 processes finished within $limit s (${swarm_secs} s)" test -z "$swarm_stuck"
  check "[$name] every process exited 0" test -z "$swarm_bad"
  [[ -z $swarm_stuck$swarm_bad ]] || { echo "     killed:${swarm_stuck:- none}; exits:${swarm_bad:- all 0}"; hosts_show_logs "$dir"; }
  check "[$name] no agent was lost (metrics.json)" \
    test "$(json "$dir/out/metrics.json" "m['lost_agents'], m['drops']" 2>&1)" = "[] 0"
  check "[$name] map.csv is byte-identical to flockmap sim's" cmp -s "$dir/out/map.csv" "$work/sim/map.csv"
  local c=$dir/capture.json
  json "$c" "f\"     captured on the veth: {m['packets']} frames ({m['udp_ab']} UDP A->B, {m['udp_ba']} UDP B->A, {m['ipv4'] - m['udp']} other IPv4, {m['arp']} ARP, {m['other']} other; stray: {m['stray'] or 'none'}), {m['datagrams']} UDP datagrams; the capture fell behind by {m['dropped']} frames\"" 2>/dev/null ||
    cat "$dir/capture.err"
  echo "     $(stat -c %s "$dir/capture.pcap") bytes of frames, $(stat -c %s "$dir/capture.udp") of UDP payloads"
  check "[$name] the capture saw the swarm's traffic: at least $min_packets UDP packets each way between $ipA and $ipB" \
    test "$(json "$c" "min(m['udp_ab'], m['udp_ba'])" 2>/dev/null || echo 0)" -ge "$min_packets"
  check "[$name] and every frame that crossed (the kernel dropped none of the capture's)" \
    test "$(json "$c" "m['dropped']" 2>/dev/null)" = 0
  # The search: the frames as they are, and the datagrams (a double split between two IP
  # fragments is whole there).
  matches "$work/patterns.map" "$dir/capture.pcap" "$dir/capture.udp" >"$dir/found.map"
  matches "$work/patterns.pose" "$dir/capture.pcap" "$dir/capture.udp" >"$dir/found.pose"
  map_found=$(found "$dir/found.map") pose_found=$(found "$dir/found.pose")
  name_found=$(LC_ALL=C grep -a -o -F flockmap-agent-4 "$dir/capture.pcap" | wc -l)
  hosts_del_all
}

# 1. Plain: the positive control of the search.
run plain
check "[plain] the capture holds the map's doubles: $map_found of $map_n" test "$map_found" -ge $((map_n / 2))
check "[plain] and the poses': $pose_found of $pose_n" test "$pose_found" -ge $((pose_n / 2))

# 2. Secure: every process with its certificate.
run secure --secure "$work/certs"
check "[secure] map.csv is byte-identical to the plain run's" cmp -s "$work/secure/out/map.csv" "$work/plain/out/map.csv"
n=$(grep -l "DDS Security on" "$work"/secure/logs/*.log 2>/dev/null | wc -l)
check "[secure] all 9 processes said they run with DDS Security ($n)" test "$n" = 9
check "[secure] the capture holds the participant names, in clear in SPDP (agent 4's name $name_found times: the search sees what is in clear)" \
  test "$name_found" -gt 0
check "[secure] the capture holds none of the map's doubles ($map_found of $map_n)" test "$map_found" -eq 0
check "[secure] nor of the poses' ($pose_found of $pose_n)" test "$pose_found" -eq 0
finish

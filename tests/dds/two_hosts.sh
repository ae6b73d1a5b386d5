#!/usr/bin/env bash
# Two test hosts on one computer: network namespaces A (10.231.0.1) and B (10.231.0.2) joined
# by a veth pair, nothing else (loopback in each, no default route, no link to this
# computer's interfaces). Host A runs the monitor, the leader and agents 0-3, host B agents
# 4-6, first with `--profile peers`, then with `--profile server` and a Fast DDS discovery
# server in A, then (a control) with `--profile server` and no server. Each run must finish,
# lose no one, write the map of `flockmap sim` byte for byte, and really talk over the veth:
# veth packet counters, no process maps shared memory, and a capture on the veth
# (two_hosts_capture.py) sees nothing but unicast between the two addresses (no multicast,
# no IGMP joins). The control must find no one (discovery goes through the server only).
#
# usage: two_hosts.sh BIN_DIR SOURCE_DIR [DOMAIN]   (DOMAIN for peers, DOMAIN+1 for server)
# Needs root (ip netns); exits 77 (skipped) otherwise. FLOCKMAP_KEEP_TEST_DIR=1 keeps the logs.
#
# Safety: the script re-runs itself inside a private network namespace (only loopback) and a
# private mount namespace (private /dev/shm and /run/netns), creates the two hosts
# from there, starts every DDS process with `ip netns exec A|B`, and on exit kills what is
# left in A and B and deletes them. Should the script itself be SIGKILLed, what it started
# still ends by itself: DDS processes by their own timeouts, the discovery server and the
# capture by a time limit.
set -u
bin=${1:?usage: two_hosts.sh BIN_DIR SOURCE_DIR [DOMAIN]}
src=${2:?usage: two_hosts.sh BIN_DIR SOURCE_DIR [DOMAIN]}
domain=${3:-21}

if [[ $(id -u) -ne 0 ]]; then
  echo "SKIP two_hosts: needs root to create network namespaces (ip netns)"
  exit 77
fi
for tool in ip unshare mount fastdds python3 cmp ss; do
  command -v "$tool" >/dev/null || { echo "FAIL $tool not found"; exit 1; }
done
bin=$(cd "$bin" && pwd) || exit 1
here=$(cd "$(dirname "$0")" && pwd) || exit 1
src=$(cd "$src" && pwd) || exit 1

if [[ -z ${FLOCKMAP_TWO_HOSTS_SANDBOX:-} ]]; then
  export FLOCKMAP_TWO_HOSTS_SANDBOX=1
  exec unshare --net --mount --propagation private -- bash "$0" "$bin" "$src" "$domain"
fi
# Private /dev/shm, and a private /run/netns: the namespaces' names exist only in here and
# vanish with this mount namespace, even if this script is SIGKILLed.
mount -t tmpfs -o mode=1777,size=50% flockmap-shm /dev/shm || { echo "FAIL private /dev/shm"; exit 1; }
mkdir -p /run/netns && mount -t tmpfs -o mode=755,size=1m flockmap-netns /run/netns ||
  { echo "FAIL private /run/netns"; exit 1; }

nsA=flockmap-a-$$ nsB=flockmap-b-$$
vethA=fm-a vethB=fm-b  # the veth's two ends (names are per namespace)
ipA=10.231.0.1 ipB=10.231.0.2
port=11811
run_timeout=60      # seconds one swarm run may take before it is killed
startup_timeout=30  # --startup-timeout of every process
min_packets=1000    # each direction of the veth, per run
# The work folder in the private /dev/shm (gone with the sandbox), or kept in /tmp on request.
work=$(mktemp -d "$([[ -n ${FLOCKMAP_KEEP_TEST_DIR:-} ]] && echo /tmp || echo /dev/shm)/flockmap-two-hosts.XXXXXX")
passed=0 failed=0
t_begin=$(date +%s.%N)

kill_ns() {  # kill_ns NS: SIGKILL every process in our namespace NS (all started here)
  [[ -e /run/netns/$1 ]] || return 0
  local p
  for p in $(ip netns pids "$1" 2>/dev/null); do kill -9 "$p" 2>/dev/null; done
}
cleanup() {
  local ns
  for ns in "$nsA" "$nsB"; do
    kill_ns "$ns"
    [[ -e /run/netns/$ns ]] && ip netns del "$ns"
  done
  if [[ -n ${FLOCKMAP_KEEP_TEST_DIR:-} ]]; then echo "kept $work"; else rm -rf "$work"; fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM HUP

check() {  # check DESCRIPTION COMMAND...
  local what=$1
  shift
  if "$@"; then
    passed=$((passed + 1)); echo "ok   $what"
  else
    failed=$((failed + 1)); echo "FAIL $what"
  fi
}
finish() {
  echo "total $(elapsed "$t_begin" "$(now)") s"
  echo "$passed passed, $failed failed"
  ((failed == 0))
}
now() { date +%s.%N; }
elapsed() { python3 -c "import sys; print(f'{float(sys.argv[2]) - float(sys.argv[1]):.1f}')" "$1" "$2"; }
json() { python3 -c "import json,sys; m=json.load(open(sys.argv[1])); print($2)" "$1"; }
counter() { ip netns exec "$1" cat "/sys/class/net/$2/statistics/$3"; }  # counter NS DEV NAME
udp_stat() {  # udp_stat NS FIELD: a Udp counter of /proc/net/snmp in NS
  ip netns exec "$1" awk -v f="$2" '/^Udp:/ { if (!n) { for (i = 1; i <= NF; i++) h[i] = $i; n = 1 }
    else for (i = 1; i <= NF; i++) if (h[i] == f) print $i }' /proc/net/snmp
}
running() {  # running PID: alive and not a zombie
  local s
  s=$(sed 's/.*) //' "/proc/$1/stat" 2>/dev/null | cut -d' ' -f1) || return 1
  [[ -n $s && $s != Z ]]
}

# --- the two test hosts --------------------------------------------------------------------
setup_hosts() {
  ip netns add "$nsA" && ip netns add "$nsB" || return 1
  # Created inside A with its peer end moved straight into B: never in any other namespace.
  ip -n "$nsA" link add "$vethA" type veth peer name "$vethB" netns "$nsB" || return 1
  local ns
  for ns in "$nsA" "$nsB"; do
    # IPv4 only, so the veth counters count our traffic and nothing else.
    ip netns exec "$ns" sh -c 'for f in /proc/sys/net/ipv6/conf/*/disable_ipv6; do echo 1 > "$f"; done' 2>/dev/null
    ip -n "$ns" link set lo up || return 1
  done
  ip -n "$nsA" addr add "$ipA/24" dev "$vethA" && ip -n "$nsB" addr add "$ipB/24" dev "$vethB" &&
    ip -n "$nsA" link set "$vethA" up && ip -n "$nsB" link set "$vethB" up
}
only_lo_and_veth() {  # NS VETH: exactly lo and the veth, and no route beyond 10.231.0.0/24
  local links routes
  links=$(ip -n "$1" -o link show | awk -F': ' '{print $2}' | sed 's/@.*//' | sort | tr '\n' ' ')
  routes=$(ip -n "$1" -4 route show | awk '{print $1}' | sort -u | tr '\n' ' ')
  [[ $links == "$(printf '%s\n' lo "$2" | sort | tr '\n' ' ')" && $routes == "10.231.0.0/24 " ]] ||
    { echo "     $1: links [$links] routes [$routes]"; return 1; }
}
udp_reachable() {  # a datagram from A reaches a socket in B over the veth
  ip netns exec "$nsB" python3 -c '
import socket, sys
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM); s.bind((sys.argv[1], 17999)); s.settimeout(5)
print("ok" if s.recv(64) == b"flockmap" else "bad")' "$ipB" >"$work/udp.out" 2>&1 &
  local listener=$!
  sleep 0.3
  ip netns exec "$nsA" python3 -c '
import socket, sys
socket.socket(socket.AF_INET, socket.SOCK_DGRAM).sendto(b"flockmap", (sys.argv[1], 17999))' "$ipB"
  wait "$listener"
  grep -qx ok "$work/udp.out"
}

if ! setup_hosts; then
  check "test hosts $nsA ($ipA) and $nsB ($ipB) joined by a veth pair" false
  finish
  exit 1
fi
check "test hosts $nsA ($ipA) and $nsB ($ipB) joined by a veth pair" true
check "each host has only lo and the veth, no default route" \
  eval 'only_lo_and_veth "$nsA" "$vethA" && only_lo_and_veth "$nsB" "$vethB"'
check "UDP from host A reaches host B over the veth" udp_reachable
netA=$(ip netns exec "$nsA" readlink /proc/self/ns/net)
netB=$(ip netns exec "$nsB" readlink /proc/self/ns/net)

# --- the scenario and the reference ----------------------------------------------------------
scenario=$work/paper200.yaml
sed -E 's/^  steps: until_path_end.*/  steps: 200/' "$src/scenarios/paper.yaml" >"$scenario"
check "scenario: paper.yaml cut to 200 steps" grep -q '^  steps: 200' "$scenario"
"$bin/flockmap" sim --scenario "$scenario" --out "$work/sim" --quiet >"$work/sim.log" 2>&1
check "flockmap sim (the reference) writes map.csv" test -s "$work/sim/map.csv"

# capture_check AB BA: stops run_swarm's capture and checks that only A<->B unicast crossed.
capture_check() {
  kill -TERM "$capture_pid" 2>/dev/null
  wait "$capture_pid"
  local seen_ab
  seen_ab=$(json "$capture" "f\"{m['unicast_ab']} {m['stray']}\"" 2>/dev/null)
  json "$capture" "f\"     captured on the veth: {m['packets']} frames of $(($1 + $2)) ({m['ipv4']} IPv4, {m['udp']} UDP, {m['arp']} ARP, {m['other']} other), stray IPv4: {m['stray'] or 'none'}\"" 2>/dev/null ||
    cat "$dir/capture.err"
  check "[$name] every IPv4 packet on the veth was unicast between $ipA and $ipB (no multicast, nothing else)" \
    eval '[[ $seen_ab == *" {}" && ${seen_ab%% *} -gt 0 ]]'
}

# --- one swarm run -----------------------------------------------------------------------------
# run_swarm NAME DDS_OPTION...: monitor, leader, agents 0-3 in A; agents 4-6 in B; checks.
# With FLOCKMAP_EXPECT=nobody (a control run) it checks instead that no process found the
# others: every one gives up after --startup-timeout and no map is written.
run_swarm() {
  local name=$1 expect=${FLOCKMAP_EXPECT:-map}
  shift
  local dir=$work/$name
  mkdir -p "$dir/logs"
  local -a labels=()
  local -A pid ns_of seen wrongns shm rc
  start() {  # start LABEL NS CMD...
    local label=$1 ns=$2
    shift 2
    ip netns exec "$ns" "$@" >"$dir/logs/$label.log" 2>&1 &
    pid[$label]=$!
    ns_of[$label]=$ns
    labels+=("$label")
  }
  local txA0 rxA0 txB0 rxB0 errA0 errB0
  txA0=$(counter "$nsA" "$vethA" tx_packets) rxA0=$(counter "$nsA" "$vethA" rx_packets)
  txB0=$(counter "$nsB" "$vethB" tx_packets) rxB0=$(counter "$nsB" "$vethB" rx_packets)
  errA0=$(udp_stat "$nsA" RcvbufErrors) errB0=$(udp_stat "$nsB" RcvbufErrors)
  local bytesA0 bytesB0
  bytesA0=$(counter "$nsA" "$vethA" tx_bytes) bytesB0=$(counter "$nsB" "$vethB" tx_bytes)
  # Everything that crosses the veth, both ways, captured at B's end.
  local capture=$dir/capture.json capture_pid
  ip netns exec "$nsB" python3 "$here/two_hosts_capture.py" "$vethB" "$ipA" "$ipB" "$capture" \
    $((run_timeout + 60)) 2>"$dir/capture.err" &
  capture_pid=$!
  for _ in $(seq 50); do [[ -e $capture.ready ]] && break; sleep 0.1; done

  local -a common=(--scenario "$scenario" "$@" --startup-timeout "$startup_timeout")
  local t0 i label p failed_before=$failed
  t0=$(now)
  start monitor "$nsA" "$bin/flockmap-monitor" --out "$dir/out" "${common[@]}"
  start leader "$nsA" "$bin/flockmap-leader" "${common[@]}"
  for i in 0 1 2 3; do start "agent$i" "$nsA" "$bin/flockmap-agent" --id "$i" "${common[@]}"; done
  for i in 4 5 6; do start "agent$i" "$nsB" "$bin/flockmap-agent" --id "$i" "${common[@]}"; done

  # Wait (bounded), looking at every process while it runs: which network namespace it is in,
  # and whether it maps any shared memory (the peers and server profiles must not).
  local alive=1 want got deadline=$((SECONDS + run_timeout))
  while ((alive)); do
    alive=0
    for label in "${labels[@]}"; do
      p=${pid[$label]}
      running "$p" || continue
      alive=1
      [[ $(readlink "/proc/$p/exe" 2>/dev/null) == "$bin"/flockmap-* ]] || continue  # exec'd yet?
      seen[$label]=1
      [[ ${ns_of[$label]} == "$nsA" ]] && want=$netA || want=$netB
      got=$(readlink "/proc/$p/ns/net" 2>/dev/null) || continue  # it just exited
      [[ $got == "$want" ]] || wrongns[$label]="$got"
      # (any file in /dev/shm but our own work folder, which may live there)
      if { grep ' /dev/shm/' "/proc/$p/maps"; ls -l "/proc/$p/fd" | grep -o -- '-> /dev/shm/.*'; } 2>/dev/null |
        grep -v -F -- "$work/" | grep -q /dev/shm/; then
        shm[$label]=1
      fi
    done
    ((alive && SECONDS < deadline)) || break
    sleep 0.1
  done
  local secs stuck=""
  secs=$(elapsed "$t0" "$(now)")
  for label in "${labels[@]}"; do
    if running "${pid[$label]}"; then stuck+=" $label"; kill -9 "${pid[$label]}" 2>/dev/null; fi
  done
  for label in "${labels[@]}"; do
    wait "${pid[$label]}"
    rc[$label]=$?
  done
  echo "---- $name: ${#labels[@]} processes, ${secs} s"
  check "[$name] all ${#labels[@]} processes finished within ${run_timeout} s (${secs} s)" test -z "$stuck"
  [[ -z $stuck ]] || echo "     killed after ${run_timeout} s:$stuck"
  if [[ $expect == nobody ]]; then
    local found=""
    for label in "${labels[@]}"; do [[ ${rc[$label]} -eq 1 ]] || found+=" $label=${rc[$label]}"; done
    check "[$name] every process gave up (exit 1): nobody was discovered" test -z "$found"
    [[ -z $found ]] || echo "     other exits:$found"
    check "[$name] the monitor never saw the leader" grep -q 'leader was lost (or never came)' "$dir/logs/monitor.log"
    check "[$name] no map.csv was written" test ! -e "$dir/out/map.csv"
    local ab=$(($(counter "$nsA" "$vethA" tx_packets) - txA0)) ba=$(($(counter "$nsA" "$vethA" rx_packets) - rxA0))
    echo "     veth A->B: $ab packets, B->A: $ba"
    capture_check "$ab" "$ba"
    return
  fi
  check "[$name] monitor exited 0" test "${rc[monitor]}" -eq 0
  local bad=""
  for label in "${labels[@]}"; do [[ $label == monitor || ${rc[$label]} -eq 0 ]] || bad+=" $label=${rc[$label]}"; done
  check "[$name] leader and agents 0-6 exited 0" test -z "$bad"
  [[ -z $bad ]] || echo "     non-zero exits:$bad"
  local m=$dir/out/metrics.json got_metrics
  got_metrics=$(json "$m" "m['dds_profile'], m['lost_agents'], m['drops']" 2>&1)
  check "[$name] metrics.json: dds_profile $name, no lost agents, drops 0" test "$got_metrics" = "$name [] 0"
  [[ $got_metrics == "$name [] 0" ]] || echo "     metrics.json: $got_metrics"
  check "[$name] map.csv is byte-identical to flockmap sim's" cmp -s "$dir/out/map.csv" "$work/sim/map.csv"
  [[ -f $m ]] && json "$m" "'     monitor received: ' + ', '.join(f\"{k.split('/')[-1]} {v['received']}\" for k, v in sorted(m['dds_topics'].items()) if v['received'])" 2>/dev/null

  local nseen=0 wrong="" shmlist=""
  for label in "${labels[@]}"; do
    [[ -n ${seen[$label]:-} ]] && nseen=$((nseen + 1))
    [[ -n ${wrongns[$label]:-} ]] && wrong+=" $label=${wrongns[$label]}"
    [[ -n ${shm[$label]:-} ]] && shmlist+=" $label"
  done
  check "[$name] every process ran in its test host (A: monitor, leader, agents 0-3; B: agents 4-6; seen $nseen/${#labels[@]})" \
    test "$nseen" -eq "${#labels[@]}" -a -z "$wrong"
  [[ -z $wrong ]] || echo "     in the wrong namespace:$wrong (A is $netA, B is $netB)"
  check "[$name] no process mapped shared memory (UDP only)" test -z "$shmlist"
  [[ -z $shmlist ]] || echo "     mapped /dev/shm:$shmlist"

  local ab ba abB baB ab_bytes ba_bytes
  ab=$(($(counter "$nsA" "$vethA" tx_packets) - txA0)) ba=$(($(counter "$nsA" "$vethA" rx_packets) - rxA0))
  abB=$(($(counter "$nsB" "$vethB" rx_packets) - rxB0)) baB=$(($(counter "$nsB" "$vethB" tx_packets) - txB0))
  ab_bytes=$(($(counter "$nsA" "$vethA" tx_bytes) - bytesA0)) ba_bytes=$(($(counter "$nsB" "$vethB" tx_bytes) - bytesB0))
  echo "     veth A->B: $ab packets ($ab_bytes bytes; B received $abB), B->A: $ba packets ($ba_bytes bytes; B sent $baB)"
  echo "     UDP receive-buffer drops: A $(($(udp_stat "$nsA" RcvbufErrors) - errA0)), B $(($(udp_stat "$nsB" RcvbufErrors) - errB0))"
  check "[$name] the veth carried at least $min_packets packets each way" \
    test "$ab" -ge "$min_packets" -a "$ba" -ge "$min_packets"
  capture_check "$ab" "$ba"

  if ((failed > failed_before)); then
    for label in "${labels[@]}"; do
      echo "----- $name/$label.log (last lines)"
      tail -n 6 "$dir/logs/$label.log"
    done
  fi
}

# --- 1. peers: unicast discovery to both hosts ------------------------------------------------
run_swarm peers --profile peers --peers "$ipA,$ipB" --domain "$domain"

# --- 2. server: a Fast DDS discovery server in host A -----------------------------------------
# (timeout signals its whole process group: fastdds runs fast-discovery-server as a child)
ip netns exec "$nsA" timeout -k 5 240 fastdds discovery -i 0 -l "$ipA" -p "$port" \
  >"$work/discovery.log" 2>&1 &
server_pid=$!
disown "$server_pid"  # killed below: no "Killed" job notice
listening() { [[ -n $(ip netns exec "$nsA" ss -Hlun "sport = :$port") ]]; }
for _ in $(seq 100); do listening && break; sleep 0.1; done
check "discovery server (fastdds discovery -i 0) listening on $ipA:$port in host A" listening ||
  cat "$work/discovery.log"
run_swarm server --profile server --server "$ipA:$port" --domain "$((domain + 1))"
check "[server] the discovery server was still running at the end" running "$server_pid"
kill_ns "$nsA"  # the server (fastdds runs fast-discovery-server as a child); nothing else is left
for _ in $(seq 50); do running "$server_pid" || break; sleep 0.1; done

# --- 3. control: the server profile without the server finds no one --------------------------
# (so the server run's discovery really went through the server: no multicast, no fallback)
startup_timeout=3 run_timeout=30 FLOCKMAP_EXPECT=nobody \
  run_swarm server-absent --profile server --server "$ipA:$port" --domain "$((domain + 1))"

finish

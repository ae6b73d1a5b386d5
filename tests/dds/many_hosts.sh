#!/usr/bin/env bash
# Three test hosts on a bridge, started cold: fresh network namespaces h1, h2, h3 (empty
# neighbour caches; nothing is sent before the swarm starts, no probe, no ping), agents spread
# over all three (h1: monitor, agents 0 3; h2: leader, agents 1 4; h3: agents 2 5 6), the whole
# swarm started at once.
#
#   MODE server  --profile server, fast-discovery-server on a fourth host h4 (started with the
#                swarm, cold too); then again with h3's link coming up after h3's processes
#                started (a robot whose network is not up yet when its processes start: before
#                they waited for it, Fast DDS announced 127.0.0.1 only for them and the swarm
#                hung at step 0 although discovery had completed; bench/cold_starts.sh)
#   MODE lossy   --profile peers; h3's link loses 10% and delays 20 ms, both ways
#                (scripts/link-emu: nftables loss, NFQUEUE delay); then a control with h3's
#                link losing everything, which must not pass (so the emulation is on the path:
#                the others go on without h3's agents, or stop)
#
# Each run must finish, every process exit 0, lose no one, write `flockmap sim`'s map.csv byte
# for byte, and really cross every host's link (its eth0 counters). 200 steps.
# Wall-time budget (ctest TIMEOUT 300): server about 15 s and its late link 20 s, lossy about
# 60 s and its control 15 s on an idle 2-core machine; a run is killed after 150 s (under heavy
# load the lossy run took 90 s).
#
# usage (inside scripts/netns-run): many_hosts.sh BIN_DIR SOURCE_DIR DOMAIN MODE
# Every namespace, veth and the bridge are made inside netns-run's private namespace
# (tests/dds/hosts_lib.sh); FLOCKMAP_KEEP_TEST_DIR=1 keeps the logs.
source "$(dirname "$0")/lib.sh"
source "$(dirname "$0")/hosts_lib.sh"
bin=$1 src=$2 domain=$3 mode=$4
steps=200
limit=${MANY_HOSTS_LIMIT:-150}  # (a shorter one to show a hang quickly)
port=11811
min_packets=300  # each way of every host's link
trap 'hosts_del_all; cleanup' EXIT
for tool in ip nft iptables fast-discovery-server python3 cmp; do
  command -v "$tool" >/dev/null || { echo "FAIL $tool not found (scripts/deps.sh --tests)"; exit 1; }
done
check "private /run/netns" hosts_sandbox || exit 1
check "a bridge for the test hosts" hosts_switch 50 || exit 1
short_scenario "$src" $steps "$work/s.yaml" || exit 1
"$bin/flockmap" sim --scenario "$work/s.yaml" --out "$work/sim" --quiet --no-plots >/dev/null
check "flockmap sim (the reference) writes map.csv" test -s "$work/sim/map.csv"

spec="monitor:h1 leader:h2 agent0:h1 agent1:h2 agent2:h3 agent3:h1 agent4:h2 agent5:h3 agent6:h3"
counter() { ip netns exec "$1" cat "/sys/class/net/eth0/statistics/$2"; }

# run NAME EXPECT DDS_ARGS...: fresh hosts h1-h3 (and h4 with server), the swarm, the checks.
# EXPECT map: must complete with sim's map; EXPECT fail: must not (every process gives up).
# Hooks: before_swarm (after the hosts exist), after_swarm.
run() {
  local name=$1 expect=$2
  shift 2
  local dir=$work/$name h
  mkdir -p "$dir"
  cp "$work/s.yaml" "$dir/s.yaml"
  hosts_add h1 1 && hosts_add h2 2 && hosts_add h3 3 || { check "[$name] hosts h1-h3" false; return; }
  [[ $mode == server ]] && { hosts_add h4 4 || { check "[$name] host h4" false; return; }; }
  local neigh=""
  for h in "${hosts_names[@]}"; do neigh+=$(hosts_neigh "$h"); done
  check "[$name] hosts ${hosts_names[*]} (10.231.50.x) on a bridge, started cold: no neighbour entry" \
    test -z "$neigh"
  declare -F before_swarm >/dev/null && before_swarm "$dir"
  local -A tx0 rx0
  for h in h1 h2 h3; do tx0[$h]=$(counter "$h" tx_packets) rx0[$h]=$(counter "$h" rx_packets); done
  hosts_swarm "$dir" "$limit" "$spec" "$@"
  echo "---- $name: ${swarm_secs} s"
  declare -F after_swarm >/dev/null && after_swarm "$dir"
  if [[ $expect == fail ]]; then
    # What the swarm makes of it: the others give the cut-off agents up (or stop), so the
    # checks of a good run must not all pass.
    check "[$name] every process finished by itself" test -z "$swarm_stuck"
    local lost
    lost=$(json "$dir/out/metrics.json" "m['lost_agents']" 2>/dev/null || echo "no metrics.json")
    echo "     exits:${swarm_bad:- all 0}; lost agents: $lost"
    check "[$name] the run did not pass: a process failed, an agent was lost or the map is not sim's" \
      eval '[[ -n $swarm_bad || $lost != "[]" ]] || ! cmp -s "$dir/out/map.csv" "$work/sim/map.csv"'
    hosts_del_all
    return
  fi
  check "[$name] all 9 processes finished within $limit s (${swarm_secs} s)" test -z "$swarm_stuck"
  [[ -z $swarm_stuck ]] || echo "     killed:$swarm_stuck"
  check "[$name] every process exited 0" test -z "$swarm_bad"
  [[ -z $swarm_bad ]] || echo "     exits:$swarm_bad"
  local got
  got=$(json "$dir/out/metrics.json" "m['lost_agents'], m['drops']" 2>&1)
  check "[$name] metrics.json: no lost agents, drops 0" test "$got" = "[] 0"
  check "[$name] map.csv is byte-identical to flockmap sim's" cmp -s "$dir/out/map.csv" "$work/sim/map.csv"
  local tx rx links=""
  for h in h1 h2 h3; do
    tx=$(($(counter "$h" tx_packets) - tx0[$h])) rx=$(($(counter "$h" rx_packets) - rx0[$h]))
    links+=" $h: sent $tx, received $rx;"
    ((tx >= min_packets && rx >= min_packets)) || links+=" (too few)"
  done
  check "[$name] every host's link carried at least $min_packets packets each way:$links" \
    eval '[[ $links != *"too few"* ]]'
  [[ -z $swarm_stuck && -z $swarm_bad ]] || hosts_show_logs "$dir"
  hosts_del_all
}

case $mode in
  server)
    start_server() {
      ip netns exec h4 timeout -k 5 $((limit + 30)) fast-discovery-server -i 0 -l 10.231.50.4 -p $port \
        >"$1/server.log" 2>&1 &
      server_pid=$!
    }
    before_swarm() { start_server "$1"; }
    after_swarm() {
      check "[$name] the discovery server in h4 ran to the end" hosts_running "$server_pid"
      kill -TERM "$server_pid" 2>/dev/null
      wait "$server_pid" 2>/dev/null
    }
    run server map --profile server --server 10.231.50.4:$port --domain "$domain" --startup-timeout 30
    before_swarm() {
      start_server "$1"
      ip -n h3 link set eth0 down
      # Up 2 s after h3's three processes are running (10 s at most): before the fix they had
      # created their participants by then, with loopback only.
      (
        for _ in $(seq 100); do
          [[ $(ip netns pids h3 2>/dev/null | xargs -r -I{} readlink /proc/{}/exe | grep -c flockmap-agent) -ge 3 ]] && break
          sleep 0.1
        done
        sleep 2
        ip -n h3 link set eth0 up 2>/dev/null
      ) &
    }
    run server-late map --profile server --server 10.231.50.4:$port --domain $((domain + 1)) \
      --startup-timeout 30
    check "[server-late] h3's processes waited for their link" \
      eval '[[ $(cat "$work"/server-late/logs/agent{2,5,6}.log | grep -c "network interface up") -eq 3 ]]'
    # A link that never comes: a clear error once --startup-timeout has passed, not a hang.
    ip netns add h9
    timeout 60 ip netns exec h9 "$bin/flockmap-agent" --id 0 --scenario "$work/s.yaml" --profile peers \
      --peers 10.231.50.1 --domain "$domain" --startup-timeout 2 >"$work/no-link.log" 2>&1
    rc=$?
    ip netns del h9
    check "a host whose link never comes up: exit 1 (got $rc) saying so" \
      eval '[[ $rc -eq 1 ]] && grep -q "no network interface came up" "$work/no-link.log"'
    [[ $rc -eq 1 ]] || cat "$work/no-link.log"
    ;;
  lossy)
    emu=$src/scripts/link-emu
    export FLOCKMAP_LINK_DELAY=$bin/flockmap-link-delay
    check "the delayer is built ($FLOCKMAP_LINK_DELAY)" test -x "$FLOCKMAP_LINK_DELAY" || { finish; exit 1; }
    loss=10 delay=20
    before_swarm() {
      check "[$name] link-emu: h3's link loses $loss% and delays $delay ms, both ways" \
        "$emu" start h3 eth0 --loss $loss --delay $delay
    }
    after_swarm() {
      # What the emulation added, measured now (after the cold start) through h3's link; h2's
      # link, which is plain, for comparison.
      PROBES=50 BURST=5000 "$emu" measure h2 h1 10.231.50.1 | sed 's/^/     plain /'
      PROBES=50 BURST=5000 "$emu" measure h3 h1 10.231.50.1 | sed 's/^/     lossy /'
      local out dropped held
      out=$("$emu" stop h3 eth0)
      echo "     $out"
      dropped=$(sed -n 's/.*dropped \([0-9]*\) packets.*/\1/p' <<<"$out")
      held=$(sed -n 's/.*held \([0-9]*\) packets.*/\1/p' <<<"$out")
      check "[$name] h3's link dropped packets ($dropped) and the delayer held some ($held)" \
        test "${dropped:-0}" -gt 0 -a "${held:-0}" -gt 0
    }
    run lossy map --profile peers --peers 10.231.50.1,10.231.50.2,10.231.50.3 \
      --domain "$domain" --startup-timeout 30
    # Control: h3 cut off (100% loss); the others must give up and no map may appear.
    loss=100 delay=0
    after_swarm() { "$emu" stop h3 eth0 >/dev/null; }
    run cut-off fail --profile peers --peers 10.231.50.1,10.231.50.2,10.231.50.3 \
      --domain $((domain + 1)) --startup-timeout 5
    ;;
  *) echo "usage: many_hosts.sh BIN_DIR SOURCE_DIR DOMAIN server|lossy"; exit 2 ;;
esac
finish

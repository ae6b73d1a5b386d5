# Test hosts on one computer, for the multi-host tests and bench/cold_starts.sh. Source it
# after lib.sh, inside scripts/netns-run (lib.sh refuses to run anywhere else): every
# namespace, veth and bridge made here lives inside netns-run's private network namespace
# ("the switch"), and their names inside its private mount namespace (a tmpfs on /run/netns),
# so nothing here touches this computer's real network and nothing outlives the sandbox.
#
#   hosts_sandbox                  once: the private /run/netns
#   hosts_switch NET               a bridge fm-sw in the switch namespace; hosts get 10.231.NET.X
#   hosts_add NAME X [ipv6]        a fresh namespace NAME with lo and eth0 (10.231.NET.X/24),
#                                  eth0 joined to the bridge; IPv6 off unless "ipv6". Cold:
#                                  nothing is sent, the neighbour (ARP) caches are empty.
#   hosts_pair A B [ipv6]          no switch: two fresh namespaces joined by one veth
#                                  (10.231.NET.1 and .2; call hosts_switch first for NET)
#   hosts_ip NAME                  its address
#   hosts_kill_all / hosts_del_all SIGKILL what runs in the hosts / delete them
#   hosts_swarm DIR TIMEOUT SPEC ARGS...  start a swarm across the hosts (see below), wait for it
#   hosts_neigh NAME               its neighbour cache (for the logs)

hosts_names=()
declare -A hosts_addr=()
hosts_net=""

hosts_sandbox() {
  mkdir -p /run/netns && mount -t tmpfs -o mode=755,size=1m flockmap-netns /run/netns
}

hosts_switch() {
  hosts_net=$1
  ip link add fm-sw type bridge forward_delay 0 stp_state 0 && ip link set fm-sw up
}

hosts_add() {  # hosts_add NAME X [ipv6]
  local name=$1 x=$2 v6=${3:-}
  ip netns add "$name" || return 1
  # Made in the switch namespace with its host end moved straight into NAME.
  ip link add "fm-$name" type veth peer name eth0 netns "$name" || return 1
  if [[ $v6 != ipv6 ]]; then
    ip netns exec "$name" sh -c 'for f in /proc/sys/net/ipv6/conf/*/disable_ipv6; do echo 1 > "$f"; done' 2>/dev/null
  fi
  ip -n "$name" link set lo up &&
    ip -n "$name" addr add "10.231.$hosts_net.$x/24" dev eth0 &&
    ip -n "$name" link set eth0 up &&
    ip link set "fm-$name" master fm-sw &&
    ip link set "fm-$name" up || return 1
  hosts_names+=("$name")
  hosts_addr[$name]=10.231.$hosts_net.$x
}

hosts_pair() {  # hosts_pair A B [ipv6]
  local a=$1 b=$2 v6=${3:-} h
  ip netns add "$a" && ip netns add "$b" || return 1
  ip -n "$a" link add eth0 type veth peer name eth0 netns "$b" || return 1
  hosts_names+=("$a" "$b")
  hosts_addr[$a]=10.231.$hosts_net.1
  hosts_addr[$b]=10.231.$hosts_net.2
  for h in "$a" "$b"; do
    if [[ $v6 != ipv6 ]]; then
      ip netns exec "$h" sh -c 'for f in /proc/sys/net/ipv6/conf/*/disable_ipv6; do echo 1 > "$f"; done' 2>/dev/null
    fi
    ip -n "$h" link set lo up && ip -n "$h" addr add "${hosts_addr[$h]}/24" dev eth0 &&
      ip -n "$h" link set eth0 up || return 1
  done
}

hosts_ip() { echo "${hosts_addr[$1]}"; }

hosts_neigh() { ip -n "$1" neigh show 2>/dev/null | tr '\n' ';'; }

hosts_kill_all() {
  local h p
  for h in "${hosts_names[@]}"; do
    [[ -e /run/netns/$h ]] || continue
    for p in $(ip netns pids "$h" 2>/dev/null); do kill -9 "$p" 2>/dev/null; done
  done
}

hosts_del_all() {
  hosts_kill_all
  local h
  for h in "${hosts_names[@]}"; do
    [[ -e /run/netns/$h ]] && ip netns del "$h"
    ip link del "fm-$h" 2>/dev/null
  done
  hosts_names=()
  hosts_addr=()
}

hosts_running() {  # PID alive and not a zombie
  local s
  s=$(sed 's/.*) //' "/proc/$1/stat" 2>/dev/null | cut -d' ' -f1) || return 1
  [[ -n $s && $s != Z ]]
}

# hosts_swarm DIR TIMEOUT SPEC DDS_ARGS...: starts, all at once, the processes SPEC places,
# e.g. "monitor:h1 leader:h2 agent0:h1 agent1:h2 agent2:h3", each with
# `ip netns exec HOST BIN --scenario DIR/s.yaml DDS_ARGS...` (the monitor with --out DIR/out),
# logs in DIR/logs/LABEL.log; waits for all, SIGKILLs what runs after TIMEOUT seconds. Sets
# swarm_secs (wall time), swarm_stuck (labels killed), swarm_bad (LABEL=rc of non-zero exits).
hosts_swarm() {
  local dir=$1 limit=$2 spec=$3
  shift 3
  mkdir -p "$dir/logs"
  local -a dds=("$@") cmd
  local -A pid=()
  local item label host t0 p alive
  t0=$(date +%s.%N)
  for item in $spec; do
    label=${item%%:*} host=${item#*:}
    case $label in
      monitor) cmd=("$bin/flockmap-monitor" --out "$dir/out") ;;
      leader) cmd=("$bin/flockmap-leader") ;;
      agent*) cmd=("$bin/flockmap-agent" --id "${label#agent}") ;;
      *) echo "hosts_swarm: unknown process '$label' in '$spec'" >&2; return 1 ;;
    esac
    ip netns exec "$host" "${cmd[@]}" --scenario "$dir/s.yaml" "${dds[@]}" \
      >"$dir/logs/$label.log" 2>&1 &
    pid[$label]=$!
  done
  local deadline=$((SECONDS + limit))
  while :; do
    alive=0
    for label in "${!pid[@]}"; do hosts_running "${pid[$label]}" && alive=1; done
    ((alive && SECONDS < deadline)) || break
    sleep 0.1
  done
  swarm_secs=$(python3 -c "import sys,time; print(f'{time.time() - float(sys.argv[1]):.1f}')" "$t0")
  swarm_stuck="" swarm_bad=""
  for label in "${!pid[@]}"; do
    if hosts_running "${pid[$label]}"; then swarm_stuck+=" $label"; kill -9 "${pid[$label]}" 2>/dev/null; fi
  done
  for label in "${!pid[@]}"; do
    wait "${pid[$label]}"
    p=$?
    ((p == 0)) || swarm_bad+=" $label=$p"
  done
}

hosts_show_logs() {  # hosts_show_logs DIR: the last lines of every log
  local f
  for f in "$1"/logs/*.log; do
    echo "----- ${f##*/} (last lines)"
    tail -n 5 "$f"
  done
}

#!/usr/bin/env bash
# Cold starts across test hosts: every run in fresh network namespaces (empty neighbour/ARP
# caches, nothing sent before the swarm starts: no probe, no ping), the whole swarm started
# at once, as robots that have just booted would. Prints one line per run (result, wall time,
# last step the monitor wrote) and a summary per setup.
#
# Setups (each RUNS times):
#   pair-peers    two namespaces joined by one veth, IPv6 on (as on a fresh machine), monitor,
#                 leader and agents 0-3 on A, agents 4-6 on B, --profile peers (issue 11's setup)
#   late-link     the same, but B's link comes up LATE (default 5) s after the swarm started
#                 (a robot whose network is not up yet when its processes start at boot)
#   bridge-peers  three hosts on a bridge, agents spread over all three, leader and monitor on
#                 different hosts, --profile peers
#   bridge-server the same with --profile server and fast-discovery-server on a fourth host,
#                 started together with the swarm
#
# usage: bench/cold_starts.sh [BIN_DIR [RUNS [DOMAIN]]]   (default build/bin, 5, 50; DOMAIN
# and DOMAIN+1 are used). Root. Re-runs itself inside scripts/netns-run: every namespace is
# made inside that private one. STEPS=N (default 200) sets the scenario's length, SETUPS the
# setups to run (default all four), LIMIT the seconds after which a run is killed (150).
set -u
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-$root/build/bin}
runs=${2:-5}
domain=${3:-50}
steps=${STEPS:-200}
limit=${LIMIT:-150}  # seconds a run may take before it is killed
setups=${SETUPS:-pair-peers late-link bridge-peers bridge-server}
if [[ -z ${FLOCKMAP_COLD_SANDBOX:-} ]]; then
  export FLOCKMAP_COLD_SANDBOX=1
  exec "$root/scripts/netns-run" bash "$0" "$bin" "$runs" "$domain"
fi
bin=$(cd "$bin" && pwd) || exit 1
source "$root/tests/dds/lib.sh"
source "$root/tests/dds/hosts_lib.sh"
trap 'hosts_del_all; cleanup' EXIT
hosts_sandbox || { echo "FAIL private /run/netns"; exit 1; }
hosts_switch 7 || { echo "FAIL bridge"; exit 1; }

short_scenario "$root" "$steps" "$work/s.yaml" || exit 1
"$bin/flockmap" sim --scenario "$work/s.yaml" --out "$work/sim" --quiet --no-plots >/dev/null
port=11811

one_run() {  # one_run SETUP N
  local setup=$1 n=$2 dir=$work/$1-$2 spec dds cold
  mkdir -p "$dir"
  cp "$work/s.yaml" "$dir/s.yaml"
  local server_pid=""
  case $setup in
    pair-peers | late-link)
      hosts_pair ca cb ipv6 || return 1
      if [[ $setup == late-link ]]; then
        ip -n cb link set eth0 down
        (sleep "${LATE:-5}"; ip -n cb link set eth0 up) &
      fi
      spec="monitor:ca leader:ca agent0:ca agent1:ca agent2:ca agent3:ca agent4:cb agent5:cb agent6:cb"
      dds=(--profile peers --peers "$(hosts_ip ca),$(hosts_ip cb)" --domain "$domain") ;;
    bridge-peers | bridge-server)
      hosts_add h1 1 && hosts_add h2 2 && hosts_add h3 3 || return 1
      spec="monitor:h1 leader:h2 agent0:h1 agent1:h2 agent2:h3 agent3:h1 agent4:h2 agent5:h3 agent6:h3"
      dds=(--profile peers --peers "$(hosts_ip h1),$(hosts_ip h2),$(hosts_ip h3)" --domain "$domain")
      if [[ $setup == bridge-server ]]; then
        hosts_add h4 4 || return 1
        ip netns exec h4 timeout -k 5 $((limit + 30)) fast-discovery-server -i 0 -l "$(hosts_ip h4)" \
          -p $port >"$dir/server.log" 2>&1 &
        server_pid=$!
        dds=(--profile server --server "$(hosts_ip h4):$port" --domain $((domain + 1)))
      fi ;;
  esac
  # Cold: no host has a neighbour entry yet.
  cold=""
  local h
  for h in "${hosts_names[@]}"; do cold+=$(hosts_neigh "$h"); done
  hosts_swarm "$dir" "$limit" "$spec" "${dds[@]}" --startup-timeout 30
  local result=ok last
  last=$(($(wc -l <"$dir/out/series.csv" 2>/dev/null || echo 1) - 2))
  if [[ -n $swarm_stuck || -n $swarm_bad ]]; then
    result=FAIL
  elif ! cmp -s "$dir/out/map.csv" "$work/sim/map.csv"; then
    result=FAIL-map
  fi
  printf '%-14s run %d: %-8s %6s s  last step %s%s%s%s\n' "$setup" "$n" "$result" "$swarm_secs" \
    "$last" "${swarm_stuck:+  killed:$swarm_stuck}" "${swarm_bad:+  exits:$swarm_bad}" \
    "${cold:+  (not cold: $cold)}"
  [[ $result == ok ]] || hosts_show_logs "$dir" | sed 's/^/    /'
  [[ -n $server_pid ]] && kill -TERM "$server_pid" 2>/dev/null
  hosts_del_all
  [[ -n $server_pid ]] && wait "$server_pid" 2>/dev/null
  rm -rf "$dir"
  echo "$setup $result $swarm_secs" >>"$work/results"
}

echo "cold starts: $runs per setup, $steps steps, 7 agents, $(nproc) cores; every run in fresh namespaces"
for setup in $setups; do
  for n in $(seq 1 "$runs"); do one_run "$setup" "$n"; done
done
echo "summary:"
python3 - "$work/results" <<'EOF'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1])]
for setup in dict.fromkeys(r[0] for r in rows):
    mine = [r for r in rows if r[0] == setup]
    ok = [float(r[2]) for r in mine if r[1] == "ok"]
    t = f", wall time of the good runs median {statistics.median(ok):.1f} s (min {min(ok):.1f}, max {max(ok):.1f})" if ok else ""
    print(f"  {setup}: {len(ok)} of {len(mine)} completed with sim's map{t}")
bad = sum(r[1] != "ok" for r in rows)
print(f"  all: {len(rows) - bad} of {len(rows)} ok")
sys.exit(1 if bad else 0)
EOF

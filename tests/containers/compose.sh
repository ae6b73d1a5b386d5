#!/usr/bin/env bash
# The compose swarm (docker/compose.yaml): a monitor, a leader and 3 agents, one process per
# container, each container with its own network namespace, address and /dev/shm, talking over
# UDP on the compose network; first with `--profile peers` (the compose file's default), then
# with a discovery server service (`--profile server`). Each run must finish with every
# container exiting 0 and write map.csv, trajectories.csv and series.csv byte for byte as
# `flockmap sim` on the host does; while it runs, every process must be in a network and IPC
# namespace of its own and map no shared memory.
#
# usage: compose.sh BIN_DIR SOURCE_DIR [DOMAIN]   (DOMAIN for peers, DOMAIN+1 for server)
# It only runs the prebuilt image (scripts/images.sh builds it; scripts/test.sh calls that):
# it installs nothing and reaches no network. A missing or out-of-date image fails the test.
# Needs root (rootful podman); exits 77 (skipped) otherwise. FLOCKMAP_KEEP_TEST_DIR=1 keeps
# the run folders and logs.
#
# Safety: the script re-runs itself in a private network namespace with only loopback and a
# private mount namespace (private /dev/shm and /run/netns); podman's service, netavark's
# bridge and every container are created from in there, so the containers' network reaches
# nothing but each other. podman keeps its networks and containers in this test's folder
# (its own containers.conf and storage.conf; the images are read from podman's usual store).
set -u
bin=${1:?usage: compose.sh BIN_DIR SOURCE_DIR [DOMAIN]}
src=${2:?usage: compose.sh BIN_DIR SOURCE_DIR [DOMAIN]}
domain=${3:-40}
run_timeout=180  # seconds one compose run may take before it is stopped

if [[ $(id -u) -ne 0 ]]; then
  echo "SKIP compose: needs root (rootful podman)"
  exit 77
fi
bin=$(cd "$bin" && pwd) || exit 1
src=$(cd "$src" && pwd) || exit 1
for tool in podman docker-compose unshare mount cmp python3; do
  command -v "$tool" >/dev/null || { echo "FAIL $tool not found: run scripts/deps.sh --containers (scripts/test.sh does)"; exit 1; }
done
# The image must be there and built from these sources: this test builds nothing.
if ! "$src/scripts/images.sh" --check; then
  echo "FAIL the container image is missing or out of date (see above): run scripts/images.sh (scripts/test.sh does), then this test"
  exit 1
fi

if [[ -z ${FLOCKMAP_COMPOSE_SANDBOX:-} ]]; then
  export FLOCKMAP_COMPOSE_SANDBOX=1
  exec unshare --net --mount --propagation private -- bash "$0" "$bin" "$src" "$domain"
fi
ip link set lo up
mount -t tmpfs -o mode=1777,size=50% flockmap-shm /dev/shm || { echo "FAIL private /dev/shm"; exit 1; }
mkdir -p /run/netns && mount -t tmpfs -o mode=755,size=1m flockmap-netns /run/netns ||
  { echo "FAIL private /run/netns"; exit 1; }
source "$src/tests/dds/lib.sh"  # (refuses to run unless only loopback is here)
t_begin=$SECONDS

# podman, configured for this test only: its networks, containers and run state in $work; the
# images from podman's usual store, read only.
export CONTAINERS_CONF=$work/containers.conf CONTAINERS_STORAGE_CONF=$work/storage.conf
{ cat "$src/docker/containers.conf"; printf '\n[network]\nnetwork_config_dir = "%s"\n' "$work/networks"; } >"$CONTAINERS_CONF"
graphroot=$(CONTAINERS_STORAGE_CONF=/dev/null podman info --format '{{.Store.GraphRoot}}' 2>/dev/null)
graphroot=${graphroot:-/var/lib/containers/storage}
cat >"$CONTAINERS_STORAGE_CONF" <<CONF
[storage]
driver = "overlay"
graphroot = "$work/storage"
runroot = "$work/run"
[storage.options]
additionalimagestores = ["$graphroot"]
CONF
mkdir -p "$work/networks"
podman system service --time=0 "unix://$work/podman.sock" >"$work/podman-service.log" 2>&1 &
service_pid=$!
export DOCKER_HOST=unix://$work/podman.sock
for _ in $(seq 100); do [[ -S $work/podman.sock ]] && break; sleep 0.1; done
check "podman's API service is listening (inside the loopback-only namespace)" test -S "$work/podman.sock"
[[ -S $work/podman.sock ]] || { cat "$work/podman-service.log"; finish; exit 1; }
project=flockmap-test-$$
compose() { docker-compose --no-ansi -p "$project" -f "$src/docker/compose.yaml" "$@"; }
cleanup_compose() {
  compose --profile server down --timeout 2 >>"$work/down.log" 2>&1
  kill "$service_pid" 2>/dev/null
  wait "$service_pid" 2>/dev/null
  # podman's mounts in $work (its storage), so that the folder can go
  grep -o " $work/[^ ]*" /proc/mounts | sort -r | xargs -r umount -l 2>/dev/null
}
trap 'cleanup_compose; cleanup' EXIT

# The scenario: the paper's, 300 steps, 3 agents (--agents 3 for every process and for sim).
mkdir -p "$work/scenarios"
short_scenario "$src" 300 "$work/scenarios/s.yaml" || { echo "FAIL short scenario"; exit 1; }
"$bin/flockmap" sim --scenario "$work/scenarios/s.yaml" --agents 3 --out "$work/sim" --quiet --no-plots
check "flockmap sim (the reference, on the host) writes map.csv" test -s "$work/sim/map.csv"
echo "---- ready at $((SECONDS - t_begin)) s of the test"

# One compose run: run_compose NAME DOMAIN [COMPOSE_OPTION...] (FLOCKMAP_DDS from the caller)
run_compose() {
  local name=$1 dom=$2
  shift 2
  local out=$work/$name
  mkdir -p "$out"
  local -a services=(monitor leader agent-0 agent-1 agent-2)
  local t0=$SECONDS
  export FLOCKMAP_SCENARIOS=$work/scenarios FLOCKMAP_SCENARIO=s.yaml FLOCKMAP_OUT=$out/out \
    FLOCKMAP_ARGS="--agents 3 --domain $dom --startup-timeout 60"
  python3 "$src/tests/containers/watch.py" "$out/watch.json" "$dom" "$run_timeout" &
  local watch=$!
  # (a discovery server service runs until it is stopped: started, never waited for)
  local -a started=("${services[@]}")
  [[ $name == server ]] && started=(discovery "${services[@]}")
  compose "$@" up -d --no-color "${started[@]}" \
    >"$out/up.log" 2>&1
  local rc=$?
  check "[$name] compose up started the containers" test $rc -eq 0
  ((rc == 0)) || cat "$out/up.log"
  # Until the 5 have exited (bounded); meanwhile (watch.py, from before the start) the
  # processes' namespaces and mappings, read in /proc.
  local c n stuck=""
  while ((SECONDS - t0 < run_timeout)); do
    n=$(podman ps --filter "label=com.docker.compose.project=$project" --format '{{.Names}}' 2>/dev/null |
      grep -vc discovery)
    ((n == 0)) && break
    sleep 1
  done
  touch "$out/watch.json.stop"
  wait "$watch"
  local secs=$((SECONDS - t0))
  compose "$@" logs --no-color >"$out/compose.log" 2>&1
  echo "---- $name: the swarm ran $secs s (at $((SECONDS - t_begin)) s of the test)"
  ((n == 0)) || stuck=" ($n still running: stopped)"
  check "[$name] the swarm finished within $run_timeout s ($secs s)$stuck" test "$n" -eq 0
  local bad="" code
  local -A exit_of
  while read -r c code; do exit_of[$c]=$code; done < <(podman ps -a \
    --filter "label=com.docker.compose.project=$project" \
    --format '{{index .Labels "com.docker.compose.service"}} {{.ExitCode}}' 2>/dev/null)
  for c in "${services[@]}"; do
    code=${exit_of[$c]:-}
    [[ $code == 0 ]] || bad+=" $c=${code:-none}"
  done
  check "[$name] the 5 containers (monitor, leader, agents 0-2) exited 0" test -z "$bad"
  [[ -z $bad ]] || { echo "     exits:$bad"; tail -n 30 "$out/compose.log"; }
  local mine watched
  mine=$(readlink /proc/self/ns/net)
  watched=$(python3 -c '
import json, sys
m = json.load(open(sys.argv[1])).values()
print(len(m), len({p["net"] for p in m if p["net"] != sys.argv[2]}), len({p["ipc"] for p in m}),
      "".join(" " + p["argv"] for p in m if p["shm"]) or "-")' "$out/watch.json" "$mine" 2>&1)
  local seen nets ipcs shms
  read -r seen nets ipcs shms <<<"$watched"
  check "[$name] every process ran in a network namespace of its own (seen $seen processes, $nets namespaces)" \
    test "$seen" = 5 -a "$nets" = 5
  check "[$name] and an IPC namespace (/dev/shm) of its own ($ipcs)" test "$ipcs" = 5
  check "[$name] no process mapped shared memory (UDP only)" test "$shms" = -
  [[ $shms == - ]] || echo "     mapped /dev/shm or failed: $watched"
  check "[$name] map.csv is byte-identical to flockmap sim's" cmp "$out/out/map.csv" "$work/sim/map.csv"
  check "[$name] trajectories.csv too" cmp "$out/out/trajectories.csv" "$work/sim/trajectories.csv"
  check "[$name] series.csv too" cmp "$out/out/series.csv" "$work/sim/series.csv"
  local got_metrics
  got_metrics=$(json "$out/out/metrics.json" "m['dds_profile'], m['lost_agents'], m['drops']" 2>&1)
  check "[$name] metrics.json: dds_profile $name, no lost agents, drops 0" test "$got_metrics" = "$name [] 0"
  [[ $got_metrics == "$name [] 0" ]] || echo "     metrics.json: $got_metrics"
  compose "$@" down --timeout 2 >>"$work/down.log" 2>&1
  echo "---- $name: done at $((SECONDS - t_begin)) s of the test"
}

# 1. peers: every process lists every container's address (the compose file's default).
unset FLOCKMAP_DDS
run_compose peers "$domain"
# 2. server: a discovery server service; the processes know only its address.
export FLOCKMAP_DDS="--profile server --server 10.231.40.2:11811"
run_compose server "$((domain + 1))" --profile server

echo "total $((SECONDS - t_begin)) s"
finish

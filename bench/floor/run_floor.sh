#!/usr/bin/env bash
# The DDS floor: N processes of bench/floor/floor.cpp exchange one sample each per round,
# all to all, in lock-step, with flockmap's localhost transport and QoS but no algorithm and
# none of flockmap's code. Prints ms per round (median and mean over the timed rounds, after
# a warm-up) for every process count and sample size asked for. Measures, asserts nothing.
#
# Starts DDS participants, so run it inside a private network namespace with only loopback:
#   scripts/netns-run bench/floor/run_floor.sh [-n "7 20 50"] [-b "68 1200 3072"] [-r ROUNDS]
#                                              [-w WARMUP] [-d FIRST_DOMAIN] [-k REPEATS] [-t udp|shm]
# -r: timed rounds per run (default: 500 for N <= 10, 300 for N <= 25, 100 above)
# -k: runs of each case (default 1); the table shows the median over them
# -t: how user data travel. shm (default) is flockmap's localhost profile: no default
#     unicast locator of its own, so samples between local processes go over shared memory;
#     udp sets one on UDP 127.0.0.1, as flockmap's profile did before 2026-12-14, and then
#     every sample goes over UDP loopback and shared memory carries nothing.
# Environment: FLOOR_BIN=path reuses a built floor program (otherwise build_floor.sh builds
# one in a temporary folder); FLOOR_CSV=file appends one line per case,
# "transport,processes,bytes,wire_bytes,rounds,median_ms,mean_ms,p90_ms,cpu_us_per_delivery,stalls".
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)

if ! command -v ip >/dev/null || [ "$(ip -o link | awk -F': ' '{print $2}' | grep -cvx lo)" -ne 0 ]; then
  echo "run_floor.sh: refusing to run: this network namespace has interfaces other than lo." >&2
  echo "  run it as: scripts/netns-run bench/floor/run_floor.sh ..." >&2
  exit 2
fi

counts="7 20 50"
sizes="68 1200 3072"
rounds=""
warmup=20
domain=40
repeats=1
transport=shm
while getopts "n:b:r:w:d:k:t:" opt; do
  case $opt in
    n) counts=$OPTARG ;;
    b) sizes=$OPTARG ;;
    r) rounds=$OPTARG ;;
    w) warmup=$OPTARG ;;
    d) domain=$OPTARG ;;
    k) repeats=$OPTARG ;;
    t) transport=$OPTARG ;;
    *) echo "usage: run_floor.sh [-n COUNTS] [-b SIZES] [-r ROUNDS] [-w WARMUP] [-d DOMAIN] [-k REPEATS] [-t udp|shm]" >&2; exit 2 ;;
  esac
done
case $transport in
  udp) udp_data=1 ;;
  shm) udp_data=0 ;;
  *) echo "run_floor.sh: -t must be udp or shm" >&2; exit 2 ;;
esac

work=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  fastdds shm clean >/dev/null 2>&1 || true
  rm -rf "$work"
}
trap cleanup EXIT

floor=${FLOOR_BIN:-}
if [ -z "$floor" ]; then
  bash "$here/build_floor.sh" "$work/floor"
  floor=$work/floor
fi

fastdds shm clean >/dev/null 2>&1 || true
echo "floor: user data over $transport"
printf "%-9s %6s %6s %10s %10s %10s %14s %8s %6s\n" \
  processes bytes rounds median_ms mean_ms p90_ms cpu_us/deliv cpu_use stalls
for n in $counts; do
  r=$rounds
  if [ -z "$r" ]; then
    if [ "$n" -le 10 ]; then r=500; elif [ "$n" -le 25 ]; then r=300; else r=100; fi
  fi
  for b in $sizes; do
    for ((k = 0; k < repeats; k++)); do
      run=$work/$n-$b-$k
      mkdir -p "$run"
      pids=()
      for ((i = 0; i < n; i++)); do
        "$floor" --id "$i" --processes "$n" --rounds "$r" --warmup "$warmup" --bytes "$b" \
          --domain "$domain" --udp-data "$udp_data" >"$run/$i.out" 2>"$run/$i.err" &
        pids+=($!)
      done
      failed=0
      for p in "${pids[@]}"; do wait "$p" || failed=1; done
      pids=()
      domain=$((domain + 1))
      fastdds shm clean >/dev/null 2>&1 || true
      if [ "$failed" -ne 0 ]; then
        if [ "$(cat "$run"/*.out | grep -c '^floor ')" -eq "$n" ]; then
          echo "run_floor.sh: note: in the $n-process run with $b-byte samples a process failed" \
            "while leaving, after every process had its figures (kept):" >&2
        else
          echo "run_floor.sh: the $n-process run with $b-byte samples failed:" >&2
        fi
        sort -u "$run"/*.err >&2
      fi
    done
    python3 - "$n" "$b" "$r" "${FLOOR_CSV:-}" "$work" "$repeats" "$transport" <<'PY'
import glob, os, statistics, sys
n, b, r, csv, work, repeats = int(sys.argv[1]), sys.argv[2], int(sys.argv[3]), sys.argv[4], sys.argv[5], int(sys.argv[6])
transport = sys.argv[7]
runs = []
for k in range(repeats):
    rows = []
    for f in glob.glob(os.path.join(work, f"{n}-{b}-{k}", "*.out")):
        for line in open(f):
            if line.startswith("floor "):
                rows.append(dict(kv.split("=") for kv in line.split()[1:]))
    if len(rows) != n:
        continue
    med = statistics.median(float(x["median_ms"]) for x in rows)
    mean = statistics.mean(float(x["mean_ms"]) for x in rows)
    p90 = statistics.median(float(x["p90_ms"]) for x in rows)
    cpu = sum(float(x["cpu_s"]) for x in rows)
    wall = statistics.median(float(x["wall_s"]) for x in rows)
    deliveries = r * n * (n - 1)
    per = 1e6 * cpu / deliveries if deliveries else float("nan")
    stalls = max(int(x["stalls"]) for x in rows)
    runs.append((med, mean, p90, per, cpu / wall, stalls, rows[0]["bytes"]))
if not runs:
    print(f"{n:<9} {b:>6} {r:>6} {'failed':>10}")
    sys.exit(0)
runs.sort()
med, mean, p90, per, use, stalls, wire = runs[len(runs) // 2]
print(f"{n:<9} {wire:>6} {r:>6} {med:>10.3f} {mean:>10.3f} {p90:>10.3f} {per:>14.1f} {use:>7.0%} {stalls:>6}")
if csv:
    with open(csv, "a") as f:
        f.write(f"{transport},{n},{b},{wire},{r},{med},{mean},{p90},{per},{stalls}\n")
PY
  done
done
echo "(bytes: serialized sample incl. encapsulation; cpu_us/deliv: CPU of all processes over"
echo " the timed rounds / (rounds x N x (N-1)) delivered samples; cpu_use: CPU time / wall time,"
echo " $(nproc) cores = $(($(nproc) * 100))%; stalls: rounds longer than 5 s, max over processes)"

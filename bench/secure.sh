#!/usr/bin/env bash
# What DDS Security costs (docs/SECURITY.md): `flockmap run` with and without --secure, at
# N = 7 and 20 agents (-n "7 20 50" for more), in one script run. Per case:
#   start-up: the wall time of a short run (STEPS/10 steps) less its rounds at the marginal
#     cost per round (discovery, authentication handshakes, matching, the first step);
#   CPU per round: (CPU of the long run - CPU of the short run) / (their difference in
#     rounds), the CPU of every process of the run (the launcher reaps them all);
#   wall per round: the same for wall time.
# Each case is run -k times (default 3); medians printed, with min-max. The certificates are
# made once per N beforehand (scripts/make-certs.sh, its time printed apart). Four cases:
# plain and secure with the localhost profile (shared memory between the processes, UDP on
# 127.0.0.1 for discovery), and plain-udp and secure-udp with `--profile peers --peers
# 127.0.0.1` (everything over UDP loopback), so that what the cryptography costs is told
# apart from what the transport does. -m picks cases (default "plain secure plain-udp
# secure-udp").
# Measures and prints; asserts nothing. Run it inside a namespace with only loopback:
#   scripts/netns-run bench/secure.sh [-n COUNTS] [-s STEPS] [-k REPEATS]
# Environment: FLOCKMAP_BIN_DIR (default build/bin), BENCH_KEEP=1 keeps the temporary folder.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${FLOCKMAP_BIN_DIR:-$root/build/bin}
if [ "$(ip -o link | awk -F': ' '{print $2}' | grep -cvx lo)" -ne 0 ]; then
  echo "secure.sh: refusing to run outside a namespace with only loopback: scripts/netns-run bench/secure.sh" >&2
  exit 2
fi
counts="7 20"
steps=300
repeats=3
modes="plain secure plain-udp secure-udp"
while getopts "n:s:k:m:" opt; do
  case $opt in
    n) counts=$OPTARG ;;
    s) steps=$OPTARG ;;
    k) repeats=$OPTARG ;;
    m) modes=$OPTARG ;;
    *) echo "usage: secure.sh [-n COUNTS] [-s STEPS] [-k REPEATS] [-m CASES]" >&2; exit 2 ;;
  esac
done
short_steps=$((steps / 10))
[ -x "$bin/flockmap" ] || { echo "secure.sh: $bin/flockmap is missing: build first" >&2; exit 2; }
work=$(mktemp -d)
cleanup() {
  fastdds shm clean >/dev/null 2>&1 || true
  if [ "${BENCH_KEEP:-0}" = 1 ]; then echo "kept $work" >&2; else rm -rf "$work"; fi
}
trap cleanup EXIT
echo "# $(date -u +%FT%TZ), $(nproc) cores, load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
for s in "$steps" "$short_steps"; do
  sed "s/^\(  steps:\) *until_path_end.*/\1 $s/" "$root/scenarios/paper.yaml" >"$work/steps-$s.yaml"
done
results=$work/results.jsonl
domain=72

# run LABEL N STEPS OUT [options...]: one flockmap run; wall time and CPU of its process tree
run() {
  local label=$1 n=$2 s=$3 out=$4
  shift 4
  python3 - "$label" "$n" "$s" "$out" "$results" timeout --kill-after=30 $((300 + 30 * n)) \
    "$bin/flockmap" run --agents "$n" --scenario "$work/steps-$s.yaml" --domain "$domain" \
    --out "$out" --quiet --no-plots --timeout 120 --startup-timeout 180 "$@" <<'PY'
import json, resource, subprocess, sys, time
label, n, s, out, results, cmd = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4], sys.argv[5], sys.argv[6:]
t = time.monotonic()
with open(out + ".log", "w") as log:
    rc = subprocess.call(cmd, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
wall = time.monotonic() - t
r = resource.getrusage(resource.RUSAGE_CHILDREN)
with open(results, "a") as f:
    f.write(json.dumps({"label": label, "agents": n, "steps": s, "rc": rc, "wall": wall,
                        "cpu": r.ru_utime + r.ru_stime}) + "\n")
PY
  domain=$((domain + 1))
  [ "$domain" -le 79 ] || domain=72
  fastdds shm clean >/dev/null 2>&1 || true
}

for n in $counts; do
  t0=$(date +%s.%N)
  bash "$root/scripts/make-certs.sh" "$work/certs-$n" "$n" >"$work/certs-$n.log" 2>&1
  t1=$(date +%s.%N)
  echo "# make-certs.sh for $n agents: $(python3 -c "print(round($t1 - $t0, 1))") s"
  echo "{\"label\": \"certs\", \"agents\": $n, \"wall\": $(python3 -c "print($t1 - $t0)")}" >>"$results"
  for ((k = 0; k < repeats; k++)); do
    for mode in $modes; do
      opts=()
      case $mode in
        plain) ;;
        secure) opts=(--secure "$work/certs-$n") ;;
        plain-udp) opts=(--profile peers --peers 127.0.0.1) ;;
        secure-udp) opts=(--profile peers --peers 127.0.0.1 --secure "$work/certs-$n") ;;
        *) echo "secure.sh: unknown case '$mode' (plain, secure, plain-udp, secure-udp)" >&2; exit 2 ;;
      esac
      for s in "$steps" "$short_steps"; do
        echo "# $mode, $n agents, $s steps (run $((k + 1))/$repeats) ..."
        run "$mode" "$n" "$s" "$work/run-$mode-$n-$s-$k" ${opts[@]+"${opts[@]}"}
      done
    done
  done
done
echo "# load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
python3 - "$results" "$root/scenarios/paper.yaml" "$steps" "$short_steps" <<'PY'
import json, statistics, sys
import yaml
rows = [json.loads(l) for l in open(sys.argv[1])]
sc = yaml.safe_load(open(sys.argv[2]))
every, iters = int(sc["agents"]["sense_every"]), int(sc["consensus"]["iterations"])
long_s, short_s = int(sys.argv[3]), int(sys.argv[4])
rounds = lambda s: s + len([t for t in range(s) if t % every == 0]) * iters
failed = [r for r in rows if r.get("rc", 0) != 0]
for r in failed:
    print(f"# a run failed: {r}")
def fmt(xs, unit, scale=1.0):
    xs = [x * scale for x in xs]
    return f"{statistics.median(xs):8.2f} {unit} ({min(xs):.2f}-{max(xs):.2f})"
print()
print(f"{'case':<20} {'start-up':>26} {'CPU per round':>30} {'wall per round':>30}")
summary = {}
for n in sorted({r["agents"] for r in rows}):
    certs = [r["wall"] for r in rows if r["label"] == "certs" and r["agents"] == n]
    for mode in ("plain", "secure", "plain-udp", "secure-udp"):
        mine = [r for r in rows if r["label"] == mode and r["agents"] == n and r["rc"] == 0]
        longs = [r for r in mine if r["steps"] == long_s]
        shorts = [r for r in mine if r["steps"] == short_s]
        pairs = list(zip(longs, shorts))
        if not pairs:
            continue
        d = rounds(long_s) - rounds(short_s)
        cpu = [(l["cpu"] - s["cpu"]) / d for l, s in pairs]
        wall = [(l["wall"] - s["wall"]) / d for l, s in pairs]
        start = [s["wall"] - rounds(short_s) * w for (l, s), w in zip(pairs, wall)]
        summary[(n, mode)] = (statistics.median(start), statistics.median(cpu), statistics.median(wall))
        print(f"{mode + ' N=' + str(n):<20} {fmt(start, 's'):>26} {fmt(cpu, 'ms', 1e3):>30} {fmt(wall, 'ms', 1e3):>30}")
    if certs:
        print(f"{'  certificates':<20} {certs[0]:8.2f} s (make-certs.sh, once per set)")
print()
for n in sorted({k[0] for k in summary}):
    for a, b in (("secure", "plain"), ("secure-udp", "plain-udp"), ("secure-udp", "plain"),
                 ("plain-udp", "plain")):
        if (n, a) in summary and (n, b) in summary:
            p, s = summary[(n, b)], summary[(n, a)]
            print(f"N={n}: {a} / {b}: start-up {s[0] / p[0]:.2f}x, CPU per round {s[1] / p[1]:.2f}x, "
                  f"wall per round {s[2] / p[2]:.2f}x")
print(f"(rounds: {rounds(long_s)} long, {rounds(short_s)} short; medians of the runs that exited 0)")
PY

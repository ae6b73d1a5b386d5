#!/usr/bin/env bash
# Where a secure agent's CPU goes: a 7-agent `flockmap run --secure auto` (the paper scenario,
# 3000 steps) profiled with perf for 5 s from 15 s on (agent 3, call stacks by DWARF), then
# the share of its samples whose stack passes through Fast DDS's security code, libcrypto,
# and the plugin's functions one by one. -m plain profiles the same run without --secure.
# Needs perf (linux-perf); measures, asserts nothing. Inside a loopback-only namespace:
#   scripts/netns-run bench/secure_profile.sh [-m secure|plain]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${FLOCKMAP_BIN_DIR:-$root/build/bin}
mode=secure
while getopts "m:" opt; do
  case $opt in
    m) mode=$OPTARG ;;
    *) echo "usage: secure_profile.sh [-m secure|plain]" >&2; exit 2 ;;
  esac
done
if [ "$(ip -o link | awk -F': ' '{print $2}' | grep -cvx lo)" -ne 0 ]; then
  echo "secure_profile.sh: refusing to run outside a loopback-only namespace (scripts/netns-run)" >&2
  exit 2
fi
command -v perf >/dev/null || { echo "secure_profile.sh: needs perf (apt-get install linux-perf)" >&2; exit 2; }
work=$(mktemp -d)
trap 'kill -INT "${run:-0}" 2>/dev/null || true; rm -rf "$work"' EXIT
sed "s/^\(  steps:\) *until_path_end.*/\1 3000/" "$root/scenarios/paper.yaml" >"$work/s.yaml"
extra=()
[ "$mode" = secure ] && extra=(--secure auto)
echo "# $(date -u +%FT%TZ), $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg), $mode"
"$bin/flockmap" run --scenario "$work/s.yaml" --out "$work/run" --no-plots --quiet \
  --domain 79 "${extra[@]}" >"$work/run.log" 2>&1 &
run=$!
sleep 15
pid=$(pgrep -f "flockmap-agent --id 3 " | head -1)
[ -n "$pid" ] || { echo "secure_profile.sh: agent 3 is not running" >&2; cat "$work/run.log" >&2; exit 1; }
echo "profiling agent 3 (pid $pid) for 5 s"
perf record -F 1000 --call-graph dwarf,16384 -p "$pid" -o "$work/perf.data" -- sleep 5 >/dev/null 2>&1
kill -INT "$run"
wait "$run" || true
perf script -i "$work/perf.data" -F ip,sym,dso 2>/dev/null >"$work/stacks.txt"
python3 - "$work/stacks.txt" <<'PY'
import sys
stacks = [s for s in open(sys.argv[1]).read().split("\n\n") if s.strip()]
n = len(stacks)
def share(*keys):
    return 100.0 * sum(1 for s in stacks if any(k in s for k in keys)) / max(n, 1)
print(f"{n} samples of agent 3's threads")
print(f"  Fast DDS security code on the stack   {share('SecurityManager', 'AESGCMGMAC', 'Permissions', 'PKIDH'):5.1f} %")
print(f"  libcrypto on the stack                {share('libcrypto'):5.1f} %")
print(f"  flockmap's own code on the stack      {share('flockmap-agent'):5.1f} %")
for k in ("compute_sessionkey", "decode_rtps_message", "encode_rtps_message",
          "decode_datawriter_submessage", "encode_writer_submessage",
          "decode_serialized_payload", "encode_serialized_payload", "RAND_bytes"):
    print(f"    {k:34s} {share(k):5.1f} %")
PY

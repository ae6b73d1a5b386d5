#!/usr/bin/env bash
# run.sh FUZZER RUNS SEED_DIR...: one fuzz target's test. Runs RUNS executions of FUZZER
# (libFuzzer) from the seeds, each input within 10 s and 2 GB; passes only if libFuzzer
# finished them all without a crash, a leak, a sanitizer report, an out-of-memory or a
# timeout. New inputs go to a scratch corpus (deleted); an input that failed is kept in the
# build tree (fuzz-artifacts/, the path is printed) to reproduce it: FUZZER FILE.
set -u
fuzzer=$1 runs=$2
shift 2
name=$(basename "$fuzzer")
artifacts=$(dirname "$fuzzer")/../fuzz-artifacts/$name
scratch=$(mktemp -d)
trap 'rm -rf "$scratch" "$scratch.log" "$scratch.times"' EXIT
mkdir -p "$artifacts"
seeds=()
for d in "$@"; do
  if [[ ! -d $d ]] || [[ -z $(ls -A "$d") ]]; then
    echo "FAIL no seeds in $d"
    exit 1
  fi
  seeds+=("$d")
done
# A smaller quarantine and shorter allocation stacks than ASan's defaults: a third of the time
# per execution here (page faults and stack unwinding), all the same checks.
export ASAN_OPTIONS="quarantine_size_mb=16 malloc_context_size=8 ${ASAN_OPTIONS:-}"
start=$(date +%s.%N)
"$fuzzer" -runs="$runs" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
  -artifact_prefix="$artifacts/" "$scratch" "${seeds[@]}" >"$scratch.log" 2>&1
rc=$?
# The processor time it took (user + system, children of this shell: the fuzzer), which says
# more than the wall time on a loaded machine.
times >"$scratch.times"  # in this shell: a subshell's children are not the fuzzer
cpu=$(tail -n 1 "$scratch.times" | python3 -c "
import re, sys
t = [int(m) * 60 + float(s) for m, s in re.findall(r'(\d+)m([\d.]+)s', sys.stdin.read())]
print(f'{sum(t):.1f}')")
took=$(python3 -c "import sys; print(f'{float(sys.argv[2]) - float(sys.argv[1]):.1f}')" "$start" "$(date +%s.%N)")
grep -E "^(INFO: Seed|INFO: seed corpus|#[0-9]+[[:space:]]*(INITED|DONE))|^stat::(number_of_executed_units|peak_rss_mb|new_units_added)" "$scratch.log"
if [[ $rc -ne 0 ]]; then
  tail -n 60 "$scratch.log"
  echo "FAIL $name: libFuzzer exit $rc after $took s; the input: $(ls -t "$artifacts" | head -n 1)" \
       "in $artifacts"
  rm -f "$scratch.log"
  exit 1
fi
done=$(sed -n 's/^stat::number_of_executed_units: *//p' "$scratch.log")
rm -f "$scratch.log"
if [[ ${done:-0} -lt $runs ]]; then
  echo "FAIL $name: ${done:-no} executions of $runs"
  exit 1
fi
echo "ok   $name: $done executions in $took s ($cpu s of processor time), no crash, leak or" \
     "sanitizer report"

#!/usr/bin/env bash
# Each process rejects a bad scenario or bad arguments with a clear message and exit status 2,
# before it starts DDS.
# usage (inside scripts/netns-run): process_bad_input.sh BIN_DIR SOURCE_DIR
source "$(dirname "$0")/lib.sh"
bin=$1 src=$2
sed -E 's/^  informed: 2 /  informed: 9 /' "$src/scenarios/paper.yaml" >"$work/bad.yaml"

expect2() {  # expect2 NAME TEXT CMD...: exit status 2 and TEXT on stderr
  local name=$1 text=$2
  shift 2
  timeout 20 "$@" >"$work/out" 2>"$work/err"
  local rc=$?
  check "$name: exit 2 (got $rc), says '$text'" bash -c "[[ $rc -eq 2 ]] && grep -qF -- '$text' '$work/err'"
  head -n 1 "$work/err" | sed 's/^/       /'
}

for p in flockmap-agent flockmap-leader flockmap-monitor; do
  extra=()
  [[ $p == flockmap-agent ]] && extra=(--id 0)
  expect2 "$p bad scenario" "agents.informed" "$bin/$p" "${extra[@]}" --scenario "$work/bad.yaml"
  expect2 "$p missing scenario" "no such scenario file" "$bin/$p" "${extra[@]}" --scenario "$work/none.yaml"
  expect2 "$p bad domain" "--domain" "$bin/$p" "${extra[@]}" --domain 999
  expect2 "$p bad profile" "--profile" "$bin/$p" "${extra[@]}" --profile nowhere.xml
  expect2 "$p peers without --peers" "--peers" "$bin/$p" "${extra[@]}" --profile peers
  expect2 "$p bad --peers" "--peers" "$bin/$p" "${extra[@]}" --profile peers --peers 1.2.3
  expect2 "$p server without --server" "--server" "$bin/$p" "${extra[@]}" --profile server
  expect2 "$p unknown option" "--bogus" "$bin/$p" "${extra[@]}" --bogus
  expect2 "$p bad --heartbeat" "--heartbeat" "$bin/$p" "${extra[@]}" --heartbeat 0
done
expect2 "flockmap-agent without --id" "--id" "$bin/flockmap-agent"
expect2 "flockmap-agent --id out of range" "--id" "$bin/flockmap-agent" --id 7
expect2 "flockmap-agent --id negative" "--id" "$bin/flockmap-agent" --id -1
expect2 "flockmap run bad scenario" "agents.informed" "$bin/flockmap" run --scenario "$work/bad.yaml" --out "$work/r"
expect2 "flockmap run bad profile" "--profile" "$bin/flockmap" run --profile peers --out "$work/r2"
finish

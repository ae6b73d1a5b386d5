#!/usr/bin/env bash
# Without --secure a name proves nothing; a participant that takes a role's name is at least
# noticed. A squatter named flockmap-agent-0 started before the swarm (it sends nothing): the
# run stops with exit 1 and says that two participants use that name, naming both, within a
# few leases, and the process that stopped says so in its log. Then one named flockmap-leader.
# usage (inside scripts/netns-run): squatter.sh BIN_DIR SOURCE_DIR DOMAIN CHAOS_PUBLISHER
source "$(dirname "$0")/lib.sh"
bin=$1 src=$2 domain=$3 chaos=$4
short_scenario "$src" 600 "$work/s.yaml" || exit 1

for name in flockmap-agent-0 flockmap-leader; do
  "$chaos" "$domain" 60 7 483 "$name" >"$work/$name.out" 2>&1 &
  squatter=$!
  cleanup_pids+=($squatter)
  sleep 1
  start=$(date +%s.%N)
  timeout 60 "$bin/flockmap" run --scenario "$work/s.yaml" --out "$work/run-$name" --domain "$domain" \
    --lease 2 >"$work/run-$name.out" 2>&1
  rc=$?
  took=$(python3 -c "import sys; print(round(float(sys.argv[2]) - float(sys.argv[1]), 1))" "$start" "$(date +%s.%N)")
  kill "$squatter" 2>/dev/null
  wait "$squatter" 2>/dev/null
  tail -n 3 "$work/run-$name.out"
  check "[$name] the run stops with exit 1 (got $rc, after $took s)" test $rc -eq 1
  check "[$name] and says that two live participants use the name $name, naming both" \
    grep -q "two live participants use the name $name (participants [0-9a-f.]*.* and [0-9a-f.]*)" "$work/run-$name.out"
  # The first process to see it stops, and flockmap run then stops the others, so how many
  # logs say so depends on timing (1 to 6 of 9 seen): at least the one that stopped.
  n=$(grep -l "two live participants use the name $name" "$work/run-$name"/logs/*.log 2>/dev/null | wc -l)
  check "[$name] the process that stopped says so in its log ($n of 9 do)" test "$n" -ge 1
done
finish

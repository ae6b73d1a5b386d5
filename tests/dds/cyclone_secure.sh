#!/usr/bin/env bash
# A Cyclone DDS tool reads a secure swarm's map with the tool certificate, and only with it:
# `flockmap run --secure DIR` (Fast DDS, builtin PKI-DH, Access-Permissions, AES-GCM-GMAC)
# with a set made by scripts/make-certs.sh; flockmap-cyclone-map-reader with CYCLONEDDS_URI =
# the loopback configuration plus the <Security> that cyclonedds-security.sh writes for
# flockmap-tool (README, "Reading the map with Cyclone DDS").
# - The certified reader, started before the swarm, gets the final map, equal to map.csv's
#   columns byte for byte; another, started mid-run, gets a map within 20 s (the control of
#   the two below).
#   (A reader joins again with a new participant after 15 s without a map: a handshake
#   with the monitor stalled, now and then, when the swarm was starting; README.)
# - Started at the same time, with the same timeout: a reader with no security configuration,
#   and one with the tool certificate of another set (its own CAs, governance and
#   permissions), receive 0 maps.
# - The run's map.csv is flockmap sim's, byte for byte, beside all of them.
# - cyclonedds-security.sh refuses a name without a certificate, a folder without the
#   plugins and a name that sorts above the monitor's, and a set whose tool certificate is not of its identity CA makes the reader stop
#   at once with exit 1 (Cyclone checks its own identity before it joins).
# usage (inside scripts/netns-run): cyclone_secure.sh BIN_DIR SOURCE_DIR DOMAIN READER
source "$(dirname "$0")/lib.sh"
bin=$1 src=$2 domain=$3 reader=$4
if [[ ! -x $reader ]]; then
  echo "FAIL flockmap-cyclone-map-reader was not built ($reader): install cyclonedds-dev and" \
       "cyclonedds-tools (scripts/deps.sh --tests) and configure again"
  exit 1
fi
# Long enough that the swarm outlives the three 20 s readers started after its step 10 with
# room to spare (at about 3 rounds a step, 4 to 30 ms a round here: 30 s to 4 min).
steps=2500
short_scenario "$src" $steps "$work/s.yaml" || exit 1
make_certs() { bash "$src/scripts/make-certs.sh" "$@" >"$work/make-certs.out" 2>&1 || { cat "$work/make-certs.out"; exit 1; }; }
make_certs "$work/certs" 7
make_certs "$work/other" 1   # another swarm's set: other CAs
config=$src/tools/cyclone_map_reader/cyclonedds-security.sh
loopback=file://$src/tools/cyclone_map_reader/cyclonedds-loopback.xml

# The configuration script: a good set (the control), then what it must refuse.
bash "$config" "$work/certs" >"$work/tool.xml" 2>"$work/config.err"
check "cyclonedds-security.sh writes the tool's configuration (rc $?)" \
  grep -q "<Permissions>file:$work/certs/flockmap-tool.permissions.p7s</Permissions>" "$work/tool.xml"
bash "$config" "$work/other" >"$work/other.xml" 2>>"$work/config.err" || exit 1
bash "$config" "$work/certs" flockmap-stranger >/dev/null 2>"$work/noname.err"
check "it refuses a name without a certificate (rc $?), naming the file: $(cat "$work/noname.err")" \
  grep -q "$work/certs/flockmap-stranger.cert.pem: no such file" "$work/noname.err"
FLOCKMAP_CYCLONE_PLUGINS=$work bash "$config" "$work/certs" >/dev/null 2>"$work/noplugins.err"
check "and a folder without the security plugins (rc $?): $(cat "$work/noplugins.err")" \
  grep -q "libdds_security_auth.so not found in $work" "$work/noplugins.err"
# A name whose subject hashes above the monitor's (f1d372b8... > dd944c8c...): the monitor
# would begin the handshake, with DH, which Cyclone 0.10 cannot read (docs/SECURITY.md).
bash "$src/scripts/make-certs.sh" --add "$work/certs" flockmap-viewer >/dev/null 2>&1 || exit 1
bash "$config" "$work/certs" flockmap-viewer >/dev/null 2>"$work/viewer.err"
check "and a tool name that sorts above the monitor's, saying why (rc $?)" \
  grep -q "sorts above flockmap-monitor's" "$work/viewer.err"

# A tool certificate of another CA in the swarm's set: the reader stops at once, exit 1.
cp -r "$work/certs" "$work/mixed"
cp "$work/other/flockmap-tool.cert.pem" "$work/other/flockmap-tool.key.pem" "$work/mixed/"
bash "$config" "$work/mixed" >"$work/mixed.xml" || exit 1
CYCLONEDDS_URI=$loopback,file://$work/mixed.xml timeout 20 "$reader" --domain "$domain" \
  --timeout 10 --any >/dev/null 2>"$work/mixed.err"
rc=$?
check "a tool certificate not of the set's identity CA: the reader exits 1 at once (rc $rc): $(tail -n 1 "$work/mixed.err")" \
  bash -c "test $rc -eq 1 && grep -q 'cannot create a Cyclone DDS participant' '$work/mixed.err'"

# reader NAME SECURITY_XML ARGS...: a reader in the background, its CSV and messages in $work/NAME.*
reader() {
  local name=$1 xml=$2
  shift 2
  CYCLONEDDS_URI=$loopback${xml:+,file://$xml} "$reader" --domain "$domain" --out "$work/$name.csv" \
    "$@" 2>"$work/$name.err" &
  pids[$name]=$!
  cleanup_pids+=($!)
}
declare -A pids
reader early "$work/tool.xml" --timeout 200
sleep 0.5
"$bin/flockmap" run --scenario "$work/s.yaml" --out "$work/run" --domain "$domain" --lease 30 \
  --timeout 200 --secure "$work/certs" --quiet >"$work/run.out" 2>&1 &
run=$!
cleanup_pids+=($run)
# While it runs (the monitor has published maps), three readers for 20 s each, alike but for
# their security (each joins again after 8 s without a map).
check "the secure run has started (its monitor wrote 10 steps)" wait_for_steps "$work/run" 10 120
reader late "$work/tool.xml" --any --timeout 20 --rejoin 8
reader plain "" --any --timeout 20 --rejoin 8
reader stranger "$work/other.xml" --any --timeout 20 --rejoin 8
wait "${pids[plain]}"
plain_rc=$?
wait "${pids[stranger]}"
stranger_rc=$?
wait "${pids[late]}"
late_rc=$?
written=$(($(wc -l <"$work/run/series.csv") - 1))
check "while the run went on (the monitor had written $written of $steps steps)" test "$written" -lt $steps
wait "$run"
rc=$?
wait "${pids[early]}"
early_rc=$?
cat "$work/run.out"
check "the secure run completes" test $rc -eq 0
((rc == 0)) || show_logs "$work/run"
check "with DDS Security (the monitor's log)" grep -q "DDS Security on" "$work/run/logs/monitor.log"
"$bin/flockmap" sim --scenario "$work/s.yaml" --out "$work/sim" --quiet --no-plots >/dev/null 2>&1
check "its map.csv is byte-identical to flockmap sim's (the Cyclone readers changed nothing)" \
  cmp "$work/run/map.csv" "$work/sim/map.csv"
cat "$work/early.err" "$work/late.err" "$work/plain.err" "$work/stranger.err"
check "the reader with the tool certificate, started mid-run, got a map within 20 s (rc $late_rc)" \
  bash -c "test $late_rc -eq 0 && grep -q 'map of step' '$work/late.err'"
check "the reader without security configuration received 0 maps in those 20 s (rc $plain_rc)" \
  bash -c "test $plain_rc -eq 1 && grep -q '(0 maps received, 0 refused)' '$work/plain.err'"
check "nor did the one with another CA's tool certificate (rc $stranger_rc)" \
  bash -c "test $stranger_rc -eq 1 && grep -q '(0 maps received, 0 refused)' '$work/stranger.err'"
check "the reader with the tool certificate, started before the swarm, got the final map (rc $early_rc; joined again $(grep -c 'joining again' "$work/early.err") times)" \
  grep -q "map of step $((steps - 1)) (steps $steps), 23 x 21 cells" "$work/early.err"
# The same text as map.csv, number for number: its x, y, estimate and confidence columns.
cut -d, -f1,2,4,5 "$work/run/map.csv" >"$work/expected.csv"
unknown=$(grep -c ',nan,nan$' "$work/expected.csv")
known=$((23 * 21 - unknown))
check "map.csv has 23 x 21 cells, $known known" \
  test "$(wc -l <"$work/expected.csv")" -eq $((23 * 21 + 1)) -a "$unknown" -gt 0 -a "$known" -gt 0
check "the reader counted $known known cells" grep -q " $known known" "$work/early.err"
check "its CSV equals map.csv's columns byte for byte" cmp "$work/expected.csv" "$work/early.csv"
finish

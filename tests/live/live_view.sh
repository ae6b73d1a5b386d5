#!/usr/bin/env bash
# The monitor's live view: `flockmap run --http` serves a page that headless Chromium shows
# filling in (its step counter and known-cell count advance), /snapshot gives JSON with an
# increasing step, bad requests get 4xx answers and the monitor survives them, a second
# server on the same port is bad input (exit 2), and the server goes away with the monitor.
# The live view runs with a token (--http-token-file): the page is opened with it in its URL,
# and http_checks.py shows requests without it, with a wrong one or with a Host header of
# another name refused. A monitor bound to 0.0.0.0 warns that it is not on loopback.
# Screenshots of the page at two moments are kept (the path is printed).
# usage (inside scripts/netns-run): live_view.sh BIN_DIR SOURCE_DIR DOMAIN SPARE_DOMAIN
source "$(dirname "$0")/../dds/lib.sh"
here=$(cd "$(dirname "$0")" && pwd)
bin=$1 src=$2 domain=$3 spare_domain=$4
port=8089
driver_port=9515
base=http://127.0.0.1:$port
shots=${FLOCKMAP_LIVE_SHOTS:-$PWD}
t0=$(date +%s.%N)
elapsed() { python3 -c "import sys; print(f'{float(sys.argv[2]) - float(sys.argv[1]):.1f} s')" "$t0" "$(date +%s.%N)"; }

for tool in chromium chromedriver; do
  if ! command -v "$tool" >/dev/null; then
    echo "FAIL $tool is missing (the live_view_browser test installs chromium and chromium-driver)"
    exit 1
  fi
done
# Long enough to watch: about 25 s on 2 cores.
short_scenario "$src" 4000 "$work/s.yaml" || exit 1
token=$(python3 -c 'import secrets; print(secrets.token_urlsafe(24))')
printf '%s\n' "$token" >"$work/token"
chmod 600 "$work/token"

snapshot() {  # snapshot PYTHON_EXPRESSION_ON_m: prints it, or nothing if there is no answer
  python3 - "$base/snapshot?token=$token" "$1" <<'EOF' 2>/dev/null
import json, sys, urllib.request
m = json.load(urllib.request.urlopen(sys.argv[1], timeout=5))
print(eval(sys.argv[2]))
EOF
}

# The browser first, and niced: starting Chromium is the heaviest moment, and on 2 cores it
# would otherwise take the processor from the swarm (and its monitor) it is there to watch.
# browser.py waits for the live view, opens it once the swarm runs, and reads the page at two
# moments 4 s apart once it is past the start hold (step 400).
mkdir -p "$work/browser"
HOME=$work/browser setsid nice -n 10 timeout 150 chromedriver --port=$driver_port \
  --log-path="$work/browser/chromedriver.log" >/dev/null 2>&1 &
driver=$!
cleanup_pids+=(-$driver)
HOME=$work/browser nice -n 10 timeout 140 python3 "$here/browser.py" "http://127.0.0.1:$driver_port" \
  "$base/?token=$token" "$work/browser" 400 4 >"$work/browser/result.json" 2>"$work/browser/err" &
browser=$!
cleanup_pids+=(-$browser)  # timeout leads a process group of its own
for _ in $(seq 1 300); do
  [[ -f $work/browser/ready ]] && break
  kill -0 $browser 2>/dev/null || break
  sleep 0.2
done
check "headless Chromium is up ($(elapsed))" test -f "$work/browser/ready"

timeout 150 "$bin/flockmap" run --scenario "$work/s.yaml" --out "$work/run" --domain "$domain" \
  --http "127.0.0.1:$port" --http-token-file "$work/token" --no-plots >"$work/run.out" \
  2>"$work/run.err" &
run=$!
cleanup_pids+=(-$run)

# The swarm forms, then the steps start (bounded).
for _ in $(seq 1 300); do
  step=$(snapshot 'm["step"]')
  [[ -n $step && $step -gt 0 ]] && break
  kill -0 $run 2>/dev/null || break
  sleep 0.2
done
check "the live view answers /snapshot once the swarm runs (step ${step:-none}, $(elapsed))" \
  test "${step:-0}" -gt 0
launcher=$(pgrep -P $run -x flockmap)  # $run is the timeout around it
monitor=$(pgrep -P "${launcher:-0}" -f "/flockmap-monitor ")
check "flockmap run prints where the live view is" grep -q "live view at http://127.0.0.1:$port/" "$work/run.err"
check "the monitor log names the live view" grep -q "live view at http://127.0.0.1:$port/" "$work/run/logs/monitor.log"

# Another server on the same port is bad input, found before it starts DDS (another domain,
# all the same, so that nothing could meet the swarm).
start=$(date +%s.%N)
timeout 20 "$bin/flockmap-monitor" --scenario "$work/s.yaml" --out "$work/second" \
  --domain $((domain + 1)) --http "127.0.0.1:$port" >"$work/second.out" 2>"$work/second.err"
rc=$?
took=$(python3 -c "import sys; print(round(float(sys.argv[2]) - float(sys.argv[1]), 2))" "$start" "$(date +%s.%N)")
check "a second monitor on the same port: exit 2 (got $rc) in ${took} s, says the port is in use" \
  bash -c "[[ $rc -eq 2 ]] && grep -q -- '--http: cannot listen on 127.0.0.1:$port: the port is in use' '$work/second.err'"
sed 's/^/       /' "$work/second.err"
timeout 20 "$bin/flockmap-monitor" --scenario "$work/s.yaml" --out "$work/third" \
  --domain $((domain + 1)) --http "127.0.0.1:99999" >/dev/null 2>"$work/third.err"
rc=$?
check "--http 127.0.0.1:99999: exit 2 (got $rc), names the option" \
  bash -c "[[ $rc -eq 2 ]] && grep -q -- '--http' '$work/third.err'"
sed 's/^/       /' "$work/third.err"

# A token file that is not there is bad input, named (exit 2), before anything listens.
timeout 20 "$bin/flockmap-monitor" --scenario "$work/s.yaml" --out "$work/fourth" \
  --domain "$spare_domain" --http "127.0.0.1:$((port + 1))" --http-token-file "$work/no-such" \
  >/dev/null 2>"$work/fourth.err"
rc=$?
check "--http-token-file of a missing file: exit 2 (got $rc), names the option and the file" \
  bash -c "[[ $rc -eq 2 ]] && grep -q -- '--http-token-file: cannot read the token file $work/no-such' '$work/fourth.err'"
sed 's/^/       /' "$work/fourth.err"
# Bound to every address (0.0.0.0: inside this test's namespace, loopback all the same), a
# monitor warns; it answers an address literal as Host, not another name.
timeout 60 "$bin/flockmap-monitor" --scenario "$work/s.yaml" --out "$work/fifth" \
  --domain "$spare_domain" --http "0.0.0.0:$((port + 1))" >/dev/null 2>"$work/fifth.err" &
fifth=$!
cleanup_pids+=($fifth)
for _ in $(seq 1 100); do
  grep -q "live view at" "$work/fifth.err" && break
  sleep 0.1
done
check "bound to 0.0.0.0, the monitor warns that it is not on loopback only" \
  grep -q "warning.*the live view listens on 0.0.0.0:$((port + 1)), not on loopback only" "$work/fifth.err"
grep "not on loopback" "$work/fifth.err" | sed 's/^/       /'
host_status() {  # host_status PORT HOST: the status of GET /snapshot with that Host header
  python3 - "$1" "$2" <<'EOF'
import http.client, sys
c = http.client.HTTPConnection("127.0.0.1", int(sys.argv[1]), timeout=5)
c.request("GET", "/snapshot", headers={"Host": sys.argv[2]})
print(c.getresponse().status)
EOF
}
check "and answers Host 127.0.0.1:$((port + 1))" test "$(host_status $((port + 1)) 127.0.0.1:$((port + 1)))" = 200
check "and refuses Host rebound.example:$((port + 1)) (403)" \
  test "$(host_status $((port + 1)) rebound.example:$((port + 1)))" = 403
kill -TERM $fifth 2>/dev/null
wait $fifth 2>/dev/null

# HTTP, good and bad requests, while the swarm runs.
echo "HTTP checks ($(elapsed)):"
nice -n 10 timeout 60 python3 "$here/http_checks.py" 127.0.0.1 $port "$token" >"$work/http.out" 2>&1
rc=$?
sed 's/^/     /' "$work/http.out"
check "every HTTP check passed ($rc failed)" test $rc -eq 0
# Checked now, while the swarm surely runs (step 2000 or so of 4000): by the time the browser
# is done the run may be finishing, and a finishing monitor rightly stops serving.
check "the monitor is still alive after all that (pid ${monitor:-not found})" \
  bash -c "[[ -n '$monitor' ]] && kill -0 '$monitor'"
# Up to three tries of 5 s: a stream the checks closed holds its server thread until its next
# write fails, and under CI load one answer once took longer than 5 s (the attempts are shown).
for attempt in 1 2 3; do
  step=$(snapshot 'm["step"]')
  [[ -n $step ]] && break
done
check "and still serving snapshots (step ${step:-none}, attempt $attempt of 3)" test -n "$step"

# The page, as headless Chromium shows it.
echo "browser ($(elapsed)):"
wait $browser
rc=$?
kill -TERM -- -$driver 2>/dev/null
check "the page opens in headless Chromium (browser.py exit $rc)" test $rc -eq 0
cat "$work/browser/err"
if [[ $rc -eq 0 ]]; then
  read -r s1 k1 s2 k2 total status1 status2 < <(json "$work/browser/result.json" \
    '" ".join(str(x) for x in [m["first"]["step"], m["first"]["known"], m["second"]["step"], m["second"]["known"], m["second"]["total"], m["first"]["status"].replace(" ", "_"), m["second"]["status"].replace(" ", "_")])')
  echo "     page: step $s1 -> $s2 of $total, known cells $k1 -> $k2, status $status1 -> $status2"
  check "the page's step counter advances ($s1 -> $s2)" test "$s2" -gt "$s1"
  check "the page's map fills in (known cells $k1 -> $k2)" test "$k2" -gt "$k1"
  check "the page was past the start hold at the first moment (step $s1 >= 400)" test "$s1" -ge 400
  check "the page says it is live" test "$status1" = live
  check "the page lists every agent, alive" \
    test "$(json "$work/browser/result.json" '",".join(m["first"]["agents"])')" = "alive,alive,alive,alive,alive,alive,alive"
  check "the page loaded nothing from elsewhere" \
    test "$(json "$work/browser/result.json" 'sum(1 for r in m["resources"] if r and not (r.startswith("http://127.0.0.1:'$port'/") or r.startswith("data:") or r.split("?")[0] in ("events", "snapshot")))')" -eq 0
  check "no errors in the page's console" test "$(json "$work/browser/result.json" 'len(m["errors"])')" -eq 0
  json "$work/browser/result.json" '"\n".join("       console: " + e for e in m["errors"])' | grep . || true
  for i in 1 2; do
    check "screenshot $i is a PNG" bash -c "[[ \$(head -c 8 '$work/browser/live-$i.png' | od -An -tx1 | tr -d ' ') == 89504e470d0a1a0a ]] && [[ \$(stat -c %s '$work/browser/live-$i.png') -gt 20000 ]]"
    cp "$work/browser/live-$i.png" "$shots/live_view-$i.png" 2>/dev/null && echo "     screenshot: $shots/live_view-$i.png"
  done
fi


wait $run
rc=$?
check "the run completes (exit $rc, $(elapsed))" test $rc -eq 0
[[ $rc -eq 0 ]] || { tail -n 5 "$work/run.err"; show_logs "$work/run"; }
check "the results are written" test -s "$work/run/metrics.json"
check "the server went away with the monitor" bash -c "! python3 -c 'import urllib.request; urllib.request.urlopen(\"$base/snapshot\", timeout=2)' 2>/dev/null"
check "the live view logged no failure" bash -c "! grep 'live view: ' '$work/run/logs/monitor.log'"
echo "total $(elapsed)"
finish

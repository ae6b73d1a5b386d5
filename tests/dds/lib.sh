# Shared by the DDS system tests. Source it; then use check/finish.
# Every DDS test runs inside scripts/netns-run (a namespace with only loopback): refuse
# to run anywhere else.
set -u
if [[ $(ip -o link show | awk -F': ' '{print $2}' | grep -cv '^lo$') -ne 0 ]]; then
  echo "refusing to run: this test starts DDS participants and must run inside scripts/netns-run" >&2
  exit 1
fi
passed=0
failed=0
work=$(mktemp -d)
cleanup_pids=()
cleanup() {
  for p in "${cleanup_pids[@]}"; do kill -9 "$p" 2>/dev/null; done
  if [[ -n ${FLOCKMAP_KEEP_TEST_DIR:-} ]]; then echo "kept $work"; else rm -rf "$work"; fi
}
trap cleanup EXIT

check() {  # check DESCRIPTION COMMAND...: passes if COMMAND succeeds
  local what=$1
  shift
  if "$@"; then
    passed=$((passed + 1))
    echo "ok   $what"
  else
    failed=$((failed + 1))
    echo "FAIL $what"
  fi
}

finish() {
  echo "$passed passed, $failed failed"
  ((failed == 0))
}

# short_scenario SRC STEPS OUT: the paper scenario cut to STEPS steps
short_scenario() {
  sed -E "s/^  steps: until_path_end.*/  steps: $2/" "$1/scenarios/paper.yaml" >"$3"
  grep -q "^  steps: $2" "$3"
}

json() {  # json FILE PYTHON_EXPRESSION_ON_m
  python3 -c "import json,sys; m=json.load(open(sys.argv[1])); print($2)" "$1"
}

wait_for_steps() {  # wait_for_steps RUN_DIR N [SECONDS]: until the monitor has written N steps (SECONDS at most, 30 by default)
  for _ in $(seq 1 $((${3:-30} * 10))); do
    [[ -f $1/series.csv && $(wc -l <"$1/series.csv") -gt $2 ]] && return 0
    sleep 0.1
  done
  return 1
}

informed_at_start() {  # informed_at_start RUN_DIR: the leader's informed agents of step 0 (a,b)
  for _ in $(seq 1 300); do
    grep -q "step 0: informed agents" "$1/logs/leader.log" 2>/dev/null && break
    sleep 0.1
  done
  sed -n 's/.*step 0: informed agents \([0-9,]*\).*/\1/p' "$1/logs/leader.log" | head -n 1
}

first_uninformed() {  # first_uninformed RUN_DIR: the lowest id the leader did not inform
  local informed
  informed=$(informed_at_start "$1")
  for i in 0 1 2 3 4 5 6; do
    [[ ",$informed," == *",$i,"* ]] || { echo "$i"; return 0; }
  done
}

agent_pid() {  # agent_pid RUN_DIR ID: the pid of that run's agent process
  pgrep -f "flockmap-agent --id $2 --scenario $1/" | head -n 1
}

# pause_agent RUN_DIR SECONDS: once the monitor has written 300 steps, stops (SIGSTOP) the run's
# lowest uninformed agent for SECONDS and resumes it; checks that it was running, and leaves
# its id in `victim`.
pause_agent() {
  local pid
  wait_for_steps "$1" 300
  victim=$(first_uninformed "$1")
  pid=$(agent_pid "$1" "$victim")
  check "agent $victim is running (pid $pid)" test -n "$pid"
  kill -STOP "$pid"
  sleep "$2"
  kill -CONT "$pid"
}

# stop_monitor_until_finished RUN_DIR STEP LABEL: stops (SIGSTOP) the run's monitor once it
# has written more than STEP steps, then waits (30 s at most) until the leader and the 7
# agents have all finished without it; checks both, LABEL before each description.
stop_monitor_until_finished() {
  local dir=$1 step=$2 label=$3 n=0
  for _ in $(seq 1 3000); do [[ $(wc -l <"$dir/series.csv") -gt $step ]] && break; sleep 0.01; done
  check "${label}the monitor is running" pkill -STOP -f "flockmap-monitor --scenario $dir/"
  for _ in $(seq 1 300); do
    n=$(grep -l "finished; keeping" "$dir"/logs/{agent-*,leader}.log 2>/dev/null | wc -l)
    ((n == 8)) && break
    sleep 0.1
  done
  check "${label}the swarm finished while the monitor was stopped ($n of 8)" test "$n" = 8
}

# await_run PID SECONDS: waits for the run PID and returns its exit code. A run still going after
# SECONDS has hung: it is stopped (SIGTERM, then SIGKILL, with every process of the test's
# folder), where each process was is shown, and the result is 124, so that the test fails and
# says why instead of waiting for ctest's timeout.
await_run() {
  local pid=$1
  if timeout "$2" tail --pid="$pid" -f /dev/null; then
    wait "$pid"
    return
  fi
  echo "the run did not finish within $2 s (hung): stopping it"
  for d in "$work"/*/logs; do [[ -d $d ]] && show_logs "${d%/logs}"; done
  kill -TERM "$pid" 2>/dev/null
  timeout 20 tail --pid="$pid" -f /dev/null || kill -KILL "$pid" 2>/dev/null
  pkill -KILL -f -- "$work/" 2>/dev/null
  wait "$pid" 2>/dev/null
  return 124
}

show_logs() {  # show_logs RUN_DIR: the end of every process log, when something went wrong
  for f in "$1"/logs/*.log; do
    [[ -f $f ]] || continue
    echo "----- $(basename "$f") (last lines)"
    tail -n 8 "$f"
  done
}

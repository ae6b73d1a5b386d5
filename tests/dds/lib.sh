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

show_logs() {  # show_logs RUN_DIR: the end of every process log, when something went wrong
  for f in "$1"/logs/*.log; do
    [[ -f $f ]] || continue
    echo "----- $(basename "$f") (last lines)"
    tail -n 8 "$f"
  done
}

#!/usr/bin/env bash
# Every bad scenario file and bad command-line value is rejected before anything runs, with
# exit status 2 and a message naming the file, the key and the reason.
# usage: bad_input.sh FLOCKMAP_BINARY PAPER_YAML
set -u
flockmap=$1
paper=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
passed=0

# expect NAME EXPECTED_TEXT... -- ARGS: runs `flockmap sim ARGS`, wants exit 2, no results
# folder, and every EXPECTED_TEXT on stderr.
expect() {
  local name=$1
  shift
  local wanted=()
  while [[ $1 != -- ]]; do wanted+=("$1"); shift; done
  shift
  local out="$work/out-$name"
  local out_args=(--out "$out")
  [[ " $* " == *" --out "* ]] && out_args=()
  "$flockmap" sim "${out_args[@]}" "$@" >"$work/stdout" 2>"$work/stderr"
  local rc=$?
  local ok=1
  [[ $rc -eq 2 ]] || { echo "FAIL $name: exit status $rc, expected 2"; ok=0; }
  [[ -e $out ]] && { echo "FAIL $name: a results folder was written"; ok=0; }
  for w in "${wanted[@]}"; do
    grep -qF -- "$w" "$work/stderr" || { echo "FAIL $name: stderr lacks '$w'"; ok=0; }
  done
  if ((ok)); then
    passed=$((passed + 1))
    echo "ok   $name: $(head -n 1 "$work/stderr")"
  else
    failures=$((failures + 1))
    sed 's/^/       stderr: /' "$work/stderr"
  fi
}

# variant NAME SED_EXPRESSION: a copy of the paper scenario with one edit.
variant() {
  sed -E "$2" "$paper" >"$work/$1.yaml"
  cmp -s "$paper" "$work/$1.yaml" && { echo "test bug: $1 edit changed nothing"; exit 1; }
  echo "$work/$1.yaml"
}

f=$(variant missing 's/^  comm_range:.*$//')
expect missing_key "$f" "agents.comm_range" "missing key" -- --scenario "$f"
f=$(variant unknown 's/^  comm_range:/  comm_rang:/')
expect unknown_key "$f" "comm_rang" "unknown key" "comm_range" -- --scenario "$f"
f=$(variant type 's/^  count: 7 /  count: seven /')
expect wrong_type "$f" "agents.count" "seven" -- --scenario "$f"
f=$(variant fw1 's/^  f_w1: 0.9 /  f_w1: 1.5 /')
expect weight_fraction_above "$f" "consensus.f_w1" -- --scenario "$f"
f=$(variant fw2 's/^  f_w2: 0.9 /  f_w2: 0 /')
expect weight_fraction_zero "$f" "consensus.f_w2" -- --scenario "$f"
f=$(variant range 's/^  sensing_range: 1.6 /  sensing_range: -1.6 /')
expect negative_range "$f" "agents.sensing_range" -- --scenario "$f"
f=$(variant comm 's/^  comm_range: 1.2 /  comm_range: -1 /')
expect negative_comm_range "$f" "agents.comm_range" -- --scenario "$f"
f=$(variant zero 's/^  count: 7 /  count: 0 /')
expect zero_agents "$f" "agents.count" -- --scenario "$f"
f=$(variant informed 's/^  informed: 2 /  informed: 9 /')
expect more_informed_than_agents "$f" "agents.informed" "9" -- --scenario "$f"
f=$(variant syntax 's/^grid:/grid: [/')
expect yaml_syntax "$f" -- --scenario "$f"
expect no_such_file "$work/none.yaml" -- --scenario "$work/none.yaml"
expect agents_zero "--agents" -- --agents 0
expect agents_text "--agents" -- --agents abc
expect agents_below_informed "--agents" "informed" -- --agents 1
expect seed_negative "--seed" -- --seed -1
expect seed_overflow "--seed" -- --seed 99999999999999999999999
expect weights_bad "--weights" -- --weights wd3
expect temporal_bad "--temporal" -- --temporal median
expect unknown_option "--bogus" -- --bogus
expect out_not_a_folder "--out" "Not a directory" -- --out "$paper/sub"

echo "$passed passed, $failures failed"
((failures == 0))

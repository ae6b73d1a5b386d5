#!/usr/bin/env bash
# `flockmap sim` draws the pictures of its results folder (not with --no-plots), `flockmap plot
# DIR` draws them again, and a missing or malformed folder is bad input: exit 2, with the
# file and line on stderr.
# usage: plot.sh FLOCKMAP_BINARY
set -u
flockmap=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL $*"; failures=$((failures + 1)); }
pictures=(maps trajectories error tracking)

"$flockmap" sim --out "$work/run" --quiet || fail "sim: exit status $?"
for p in "${pictures[@]}"; do
  [[ -s $work/run/$p.png && -s $work/run/$p.svg ]] || fail "sim drew no $p"
done

"$flockmap" sim --out "$work/bare" --quiet --no-plots || fail "sim --no-plots: exit status $?"
ls "$work/bare"/*.png "$work/bare"/*.svg >/dev/null 2>&1 && fail "sim --no-plots drew pictures"
"$flockmap" plot "$work/bare" >"$work/stdout" 2>"$work/stderr" || fail "plot: exit status $?"
for p in "${pictures[@]}"; do
  [[ -s $work/bare/$p.png && -s $work/bare/$p.svg ]] || fail "plot drew no $p"
done
cmp -s "$work/run/maps.png" "$work/bare/maps.png" || fail "plot and sim drew different maps"

# expect_bad NAME TEXT... -- DIR: `flockmap plot DIR` exits 2 with every TEXT on stderr.
expect_bad() {
  local name=$1
  shift
  local wanted=()
  while [[ $1 != -- ]]; do wanted+=("$1"); shift; done
  shift
  "$flockmap" plot "$1" >/dev/null 2>"$work/stderr"
  local rc=$?
  [[ $rc -eq 2 ]] || fail "$name: exit status $rc, expected 2"
  for w in "${wanted[@]}"; do
    grep -qF -- "$w" "$work/stderr" || fail "$name: stderr lacks '$w': $(cat "$work/stderr")"
  done
  echo "ok   $name: $(head -n 1 "$work/stderr")"
}

expect_bad no_folder "DIR" "no such directory" -- "$work/absent"
cp -r "$work/bare" "$work/no-map" && rm "$work/no-map/map.csv"
expect_bad no_map "map.csv" "missing" -- "$work/no-map"
cp -r "$work/bare" "$work/bad-series" && sed -i '5s/^\([0-9]*\),[^,]*,/\1,oops,/' "$work/bad-series/series.csv"
expect_bad bad_series "series.csv:5" "not a number" -- "$work/bad-series"

if ((failures > 0)); then
  echo "$failures failure(s)"
  exit 1
fi
echo "ok: plot"

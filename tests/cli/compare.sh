#!/usr/bin/env bash
# `flockmap compare` on the built-in paper scenario: it writes compare.md, compare.csv and the
# compare sheet, one results folder per variant, and ratio consensus beats both of the
# paper's weight designs.
# usage: compare.sh FLOCKMAP_BINARY
set -u
flockmap=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL $*"; failures=$((failures + 1)); }

out="$work/cmp"
"$flockmap" compare --out "$out" >"$work/stdout" 2>"$work/stderr"
rc=$?
[[ $rc -eq 0 ]] || { fail "exit status $rc, expected 0"; sed 's/^/  stderr: /' "$work/stderr"; }

for f in compare.md compare.csv compare.png compare.svg; do
  [[ -s $out/$f ]] || fail "$f missing or empty"
done
for v in ratio wd1 wd2 average; do
  [[ -s $out/$v/metrics.json && -s $out/$v/map.csv ]] || fail "$v: no results folder"
  [[ -s $out/$v/maps.png ]] || fail "$v: no pictures"
done

csv=$out/compare.csv
[[ $(head -n 1 "$csv") == "variant,rmse,max_error,coverage,consensus_iterations" ]] ||
  fail "compare.csv header is '$(head -n 1 "$csv")'"
for v in ratio wd1 wd2 average centralised; do
  grep -q "^$v," "$csv" || fail "compare.csv has no $v row"
done
rmse() { awk -F, -v v="$1" '$1 == v { print $2 }' "$csv"; }
ratio=$(rmse ratio)
wd1=$(rmse wd1)
wd2=$(rmse wd2)
echo "rmse: ratio $ratio, wd1 $wd1, wd2 $wd2, average $(rmse average), centralised $(rmse centralised)"
awk -v r="$ratio" -v a="$wd1" -v b="$wd2" 'BEGIN { exit !(r + 0 > 0 && r + 0 < a + 0 && r + 0 < b + 0) }' ||
  fail "ratio consensus ($ratio) does not beat wd1 ($wd1) and wd2 ($wd2)"
grep -q "^| variant | RMSE | max error | coverage |" "$out/compare.md" || fail "compare.md has no table"
grep -q "Section V-C" "$out/compare.md" || fail "compare.md lacks the explanation"

# A bad seed is bad input (exit 2) and writes nothing.
"$flockmap" compare --seed x --out "$work/bad" >/dev/null 2>"$work/stderr"
rc=$?
[[ $rc -eq 2 ]] || fail "--seed x: exit status $rc, expected 2"
grep -qF -- "--seed" "$work/stderr" || fail "--seed x: stderr does not name --seed"
[[ -e $work/bad ]] && fail "--seed x: a results folder was written"

if ((failures > 0)); then
  echo "$failures failure(s)"
  exit 1
fi
echo "ok: compare"

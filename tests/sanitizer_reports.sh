# Sourced by tests/asan/run.sh and tests/tsan/run.sh, after their test command ran:
#   sanitizer_verdict SANITIZER RC FILE...
# prints every report file that exists and exits 1 if there was one (naming SANITIZER and how
# many processes reported), else exits RC, the test command's own status.
sanitizer_verdict() {
  local name=$1 rc=$2 found=0 f
  shift 2
  for f in "$@"; do
    [[ -e $f ]] || continue
    found=$((found + 1))
    echo "----- $name report ${f##*/}"
    cat "$f"
  done
  if ((found > 0)); then
    echo "FAIL $name reported in $found process(es) (test exit $rc)"
    exit 1
  fi
  exit "$rc"
}

#!/usr/bin/env bash
# ros2/idl_fixup.py: the type names it gives the messages of ros2/msg (as the build made them,
# and again from a fresh `rosidl translate` here) against the golden list of ROS 2's wire
# names; every output file guarded, no reference left under its rosidl name, and a file
# included twice compiles (idlc, when installed); what it refuses, naming the file and line.
# usage: idl_fixup.sh SOURCE_DIR BUILD_TYPE_NAMES
set -u
src=$1 built=$2
passed=0 failed=0
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
check() {
  local what=$1
  shift
  if "$@"; then passed=$((passed + 1)); echo "ok   $what"; else failed=$((failed + 1)); echo "FAIL $what"; fi
}
golden=$src/tests/ros2/type_names.golden
fixup=$src/ros2/idl_fixup.py

check "the build's type names equal the golden list" cmp "$golden" "$built"

for dir in "$src"/ros2/msg/*/; do
  pkg=$(basename "$dir")
  (cd "$dir" && rosidl translate --to idl -o "$work/rosidl/$pkg" "$pkg" msg/*.msg >/dev/null) ||
    echo "rosidl translate failed for $pkg"
done
python3 "$fixup" "$work/rosidl" "$work/idl" --names "$work/names.txt"
check "a fresh translation: exit 0" test $? -eq 0
check "its type names equal the golden list" cmp "$golden" "$work/names.txt"
check "rosidl's own output names types pkg::msg::T (what the post-processor is for)" \
  grep -q "std_msgs::msg::Header header;" "$work/rosidl/nav_msgs/msg/OccupancyGrid.idl"
unguarded=0 leftover=0
for f in "$work"/idl/*/msg/*.idl; do
  head -n 1 "$f" | grep -q '^#ifndef FLOCKMAP_ROS2__' || unguarded=$((unguarded + 1))
  tail -n 1 "$f" | grep -q '^#endif' || unguarded=$((unguarded + 1))
  grep -Pq '::msg::(?!dds_::)' "$f" && leftover=$((leftover + 1))
done
check "every file has an include guard" test $unguarded -eq 0
check "no reference keeps its rosidl name" test $leftover -eq 0
check "no @verbatim or @default annotation left (fastddsgen cannot parse them)" \
  test -z "$(grep -l '@verbatim\|@default' "$work"/idl/*/msg/*.idl)"
if command -v idlc >/dev/null; then
  # GridMap.idl includes Header.idl directly and through nothing else, PoseArray through Pose:
  # a file that includes two files that both include Header.idl.
  printf '#include "nav_msgs/msg/OccupancyGrid.idl"\n#include "geometry_msgs/msg/PoseArray.idl"\n' \
    >"$work/idl/both.idl"
  (cd "$work/idl" && idlc -I . -o "$work/c" both.idl 2>"$work/idlc.err")
  check "idlc accepts a file that includes Header.idl twice over" test $? -eq 0
  mkdir -p "$work/raw"
  (cd "$work/rosidl" && printf '#include "nav_msgs/msg/OccupancyGrid.idl"\n#include "geometry_msgs/msg/PoseArray.idl"\n' >both.idl &&
     idlc -I . -o "$work/raw" both.idl 2>/dev/null)
  check "(rosidl's unguarded output: idlc refuses the same file)" test $? -ne 0
fi

# Refusals: exit 1, the file and line named.
refuse() {  # refuse DESCRIPTION EXPECTED_TEXT  (input: $work/bad/pkg/msg/T.idl)
  python3 "$fixup" "$work/bad" "$work/bad_out" 2>"$work/err"
  local rc=$?
  check "$1: exit 1" test $rc -eq 1
  check "$1: says '$2'" grep -qF -- "$2" "$work/err"
}
mkdir -p "$work/bad/p/msg"
cp "$work/rosidl/std_msgs/msg/Header.idl" "$work/bad/p/msg/T.idl"
sed -i 's/module std_msgs/module p/; s/struct Header/struct T/' "$work/bad/p/msg/T.idl"
refuse "an include of a file that is not there" "T.idl:5: includes builtin_interfaces/msg/Time.idl"
cp -r "$work/rosidl/builtin_interfaces" "$work/bad/"
python3 "$fixup" "$work/bad" "$work/bad_out" 2>"$work/err"
check "with it there, accepted" test $? -eq 0
sed -i 's/^\(\s*\)string frame_id;/\1const int32 X = 1;/' "$work/bad/p/msg/T.idl"
refuse "a constant" "T.idl:"
check "a constant: the line named" grep -q "const int32 X = 1" "$work/err"
sed -i 's/const int32 X = 1;/double__9 covariance;/' "$work/bad/p/msg/T.idl"
refuse "a member of a typedef'd array type" "member type 'double__9'"
sed -i 's/double__9 covariance;/@key string frame_id;/' "$work/bad/p/msg/T.idl"
refuse "an annotation it does not know" "annotation '@key string frame_id;'"
printf 'module p {\n  module srv {\n  };\n};\n' >"$work/bad/p/msg/T.idl"
refuse "a service" "only messages (module msg) are supported"
rm -rf "$work/bad"
mkdir -p "$work/bad"
refuse "no input" "no PACKAGE/msg/*.idl files"
echo "$passed passed, $failed failed"
((failed == 0))

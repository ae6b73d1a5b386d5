#!/usr/bin/env bash
# The ROS 2 topics of `flockmap run --ros2` as a ROS 2 tool on another vendor's DDS sees them:
# flockmap-cyclone-ros2-reader (Eclipse Cyclone DDS, types compiled by idlc from the IDL that
# rosidl and ros2/idl_fixup.py make of ros2/msg) reads rt/flockmap/map (OccupancyGrid),
# rt/flockmap/grid_map (GridMap) and rt/flockmap/poses (PoseArray) by name and type, with the
# README's Cyclone configuration. Three readers start before the swarm, one more reader of the
# map after the monitor has published maps (transient local); tests/ros2/check_topics.py
# compares what they received with map.csv (the OccupancyGrid's scaling, the GridMap's
# float32) and trajectories.csv. The run's own files stay those of flockmap sim.
# A Fast DDS participant made from ros2/fastdds-loopback.xml alone (what a ROS 2 process on
# rmw_fastrtps_cpp gets from FASTRTPS_DEFAULT_PROFILES_FILE) reads the final map too.
# usage (inside scripts/netns-run): ros2_topics.sh BIN_DIR SOURCE_DIR DOMAIN READER FASTDDS_READER
source "$(dirname "$0")/lib.sh"
bin=$1 src=$2 domain=$3 reader=$4 fastdds_reader=$5
if [[ ! -x $reader ]]; then
  echo "FAIL flockmap-cyclone-ros2-reader was not built ($reader): install cyclonedds-dev and" \
       "cyclonedds-tools (scripts/deps.sh --tests) and configure again"
  exit 1
fi
"$reader" --topic tf >/dev/null 2>"$work/bad.err"
check "--topic tf is refused (exit 2), naming --topic" \
  test $? -eq 2 -a -n "$(grep -- "--topic must be map, grid_map or poses" "$work/bad.err")"
"$bin/flockmap" run --ros2 --secure auto --scenario "$src/scenarios/paper.yaml" --domain "$domain" \
  --out "$work/refused" >/dev/null 2>"$work/secure.err"
rc=$?
check "flockmap run --ros2 --secure is refused (exit $rc), naming --ros2" \
  test $rc -ne 0 -a -n "$(grep -- "--ros2" "$work/secure.err")"

steps=300
dt=0.02
short_scenario "$src" $steps "$work/s.yaml" || exit 1
check "the scenario's dt is $dt" grep -qE "^  dt: $dt " "$work/s.yaml"
until=$(python3 -c "print(($steps - 1) * $dt)")
export CYCLONEDDS_URI=file://$src/tools/cyclone_map_reader/cyclonedds-loopback.xml
for t in map grid_map poses; do
  "$reader" --topic $t --domain "$domain" --timeout 150 --until "$until" --out "$work/$t.txt" \
    2>"$work/$t.err" &
  pid=$!
  cleanup_pids+=($pid)
  eval "pid_$t=$pid"
done
"$fastdds_reader" "$src/ros2/fastdds-loopback.xml" "$domain" "$until" 150 >"$work/fastdds.txt" \
  2>"$work/fastdds.err" &
fastdds=$!
cleanup_pids+=($fastdds)
sleep 0.5
"$bin/flockmap" run --ros2 --scenario "$work/s.yaml" --out "$work/run" --domain "$domain" \
  --lease 30 --timeout 120 --quiet >"$work/run.out" 2>&1 &
run=$!
cleanup_pids+=($run)
check "the monitor has published maps (past step 60)" wait_for_steps "$work/run" 60
"$reader" --topic map --domain "$domain" --timeout 150 --until "$until" --out "$work/late.txt" \
  2>"$work/late.err" &
late=$!
cleanup_pids+=($late)
wait $run
rc=$?
cat "$work/run.out"
check "the run completes" test $rc -eq 0
((rc == 0)) || show_logs "$work/run"
for t in map grid_map poses; do
  eval "wait \$pid_$t"
  r=$?
  cat "$work/$t.err"
  check "the $t reader received its topic up to the final step (exit $r)" test $r -eq 0
done
wait $late
late_rc=$?
cat "$work/late.err"
check "the map reader started after the monitor published received the final map too" \
  test $late_rc -eq 0
check "the late reader's final map is the early one's" \
  cmp <(tail -n 3 "$work/late.txt") <(tail -n 3 "$work/map.txt")
wait $fastdds
fastdds_rc=$?
cat "$work/fastdds.err"
check "the Fast DDS reader with ros2/fastdds-loopback.xml received the final map (exit $fastdds_rc)" \
  test $fastdds_rc -eq 0
check "the same map as the Cyclone reader's: stamp, frame, every cell" \
  cmp "$work/fastdds.txt" <(tail -n 3 "$work/map.txt" | sed -n '1p;3p')
read -r maps_sent poses_sent < <(json "$work/run/metrics.json" "f\"{m['ros2_sent']['maps']} {m['ros2_sent']['poses']}\"")
check "metrics.json: the monitor sent $maps_sent maps and $poses_sent pose arrays ($steps steps)" \
  test "$maps_sent" -ge 1 -a "$poses_sent" -eq $steps
check "the monitor's log names the ROS 2 topics and the domain" \
  grep -q "publishing /flockmap/map (nav_msgs/OccupancyGrid).* domain $domain (ROS_DOMAIN_ID=$domain)" \
  "$work/run/logs/monitor.log"
python3 "$src/tests/ros2/check_topics.py" "$work/run" "$dt" "$steps" "$work/map.txt" \
  "$work/grid_map.txt" "$work/poses.txt"
check "check_topics.py: every check passed" test $? -eq 0

"$bin/flockmap" sim --scenario "$work/s.yaml" --out "$work/sim" --quiet
check "with --ros2, map.csv is still byte-identical to flockmap sim's" \
  cmp "$work/run/map.csv" "$work/sim/map.csv"
check "and trajectories.csv" cmp "$work/run/trajectories.csv" "$work/sim/trajectories.csv"
finish

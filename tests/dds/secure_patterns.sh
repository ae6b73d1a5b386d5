# The swarm's numbers as byte patterns, to search what a run leaves readable (/dev/shm in
# secure_run.sh, a capture on a veth in secure_veth.sh). Source it.
#
#   patterns CSV COLUMNS OUT      the values of COLUMNS (comma-separated) of CSV as 8-byte
#                                 little-endian doubles (the wire's and shared memory's
#                                 encoding), one a line for grep -F: those with a newline or a
#                                 NUL byte are left out (grep reads lines)
#   swarm_patterns SIM_DIR PREFIX the map's doubles (estimate and confidence of every cell of
#                                 SIM_DIR/map.csv) into PREFIX.map and the poses' (x, y of
#                                 trajectories.csv) into PREFIX.pose; sets map_n and pose_n
#   matches PATTERNS FILE...      every occurrence of a pattern in the FILEs, one a line
#   found MATCHES                 how many different patterns MATCHES holds
patterns() {  # patterns CSV COLUMNS OUT
  python3 - "$1" "$2" "$3" <<'EOF'
import csv, math, struct, sys
seen = set()
with open(sys.argv[1]) as f:
    for row in csv.DictReader(f):
        for k in sys.argv[2].split(","):
            v = float(row[k])
            if not math.isfinite(v):
                continue
            b = struct.pack("<d", v)
            if b"\n" not in b and b"\0" not in b:
                seen.add(b)
with open(sys.argv[3], "wb") as out:
    for b in sorted(seen):
        out.write(b + b"\n")
EOF
}

swarm_patterns() {  # swarm_patterns SIM_DIR PREFIX
  patterns "$1/map.csv" estimate,confidence "$2.map" &&
    patterns "$1/trajectories.csv" x,y "$2.pose" || return 1
  map_n=$(wc -l <"$2.map") pose_n=$(wc -l <"$2.pose")
}

matches() {  # matches PATTERNS FILE...
  local p=$1
  shift
  LC_ALL=C grep -a -h -o -F -f "$p" "$@"
  return 0
}

# (wc, not grep -c .: in a UTF-8 locale `.` matches no invalid byte, and a match may be all
# invalid bytes)
found() { LC_ALL=C sort -u "$1" | wc -l; }

#!/usr/bin/env python3
"""Checks what flockmap-cyclone-ros2-reader wrote against the run's map.csv and
trajectories.csv, with the conversions ros2/README.md states. Prints ok/FAIL lines.

usage: check_topics.py RUN_DIR DT STEPS MAP_TXT GRID_MAP_TXT POSES_TXT
"""
import csv
import math
import struct
import sys

run, dt, steps = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
map_txt, grid_txt, poses_txt = sys.argv[4:7]
failed = 0


def check(what, ok):
    global failed
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failed += 1


def f32(x):
    """x rounded to the nearest float32 (NaN stays NaN)."""
    return struct.unpack("<f", struct.pack("<f", x))[0]


def same(a, b):
    return (math.isnan(a) and math.isnan(b)) or a == b


def stamp_of(step):
    """step_time(step, dt) as ros2/README.md defines it."""
    t = step * dt
    sec = math.floor(t)
    ns = round_half_away((t - sec) * 1e9)
    if ns >= 1000000000:
        sec, ns = sec + 1, ns - 1000000000
    return int(sec), int(ns)


def round_half_away(q):
    r = math.floor(abs(q))
    if abs(q) - r >= 0.5:
        r += 1
    return int(math.copysign(r, q))


def samples(path, first):
    """The reader's samples: lists of lines, each starting with the line whose first word is
    `first`."""
    out = []
    with open(path) as f:
        for line in f:
            w = line.split()
            if not w:
                continue
            if w[0] == first:
                out.append([w])
            elif out:
                out[-1].append(w)
    return out


# map.csv: x,y,field,estimate,confidence,... rows iy-major (the order the map's cells have).
with open(f"{run}/map.csv") as f:
    rows = list(csv.DictReader(f))
xs = sorted({float(r["x"]) for r in rows})
ys = sorted({float(r["y"]) for r in rows})
nx, ny = len(xs), len(ys)
est = [float(r["estimate"]) for r in rows]
conf = [float(r["confidence"]) for r in rows]
check(f"map.csv: {nx} x {ny} cells, in cell order", len(rows) == nx * ny and
      all(float(rows[k]["x"]) == xs[k % nx] and float(rows[k]["y"]) == ys[k // nx]
          for k in range(len(rows))))
spacing = (xs[-1] - xs[0]) / (nx - 1)
final = stamp_of(steps - 1)

# --- /flockmap/map, nav_msgs/OccupancyGrid --------------------------------------------------
maps = samples(map_txt, "occupancy_grid")
check(f"OccupancyGrid: {len(maps)} maps received", len(maps) >= 1)
m = maps[-1]
head, info, data = m[0], m[1], m[2]
check(f"OccupancyGrid: the last one is of step {steps - 1} (stamp {final})",
      (int(head[1]), int(head[2])) == final)
check("OccupancyGrid: frame_id map", head[3] == "map")
check("OccupancyGrid: map_load_time = stamp", (int(info[1]), int(info[2])) == final)
check(f"OccupancyGrid: resolution {spacing} as float32", float(info[3]) == f32(spacing))
check(f"OccupancyGrid: width {nx}, height {ny}", (int(info[4]), int(info[5])) == (nx, ny))
origin = [float(v) for v in info[6:13]]
check("OccupancyGrid: origin the lower-left corner of cell (0, 0), no rotation",
      origin == [xs[0] - spacing / 2, ys[0] - spacing / 2, 0.0, 0.0, 0.0, 0.0, 1.0])
known = [v for v in est if not math.isnan(v)]
lo, hi = min(known), max(known)
expected = [-1 if math.isnan(v) else round_half_away(100.0 * (v - lo) / (hi - lo)) for v in est]
got = [int(v) for v in data[1:]]
unknown = sum(math.isnan(v) for v in est)
check(f"OccupancyGrid: {len(got)} cells = round(100 (v - {lo}) / ({hi} - {lo})) of map.csv's "
      f"estimates, -1 at its {unknown} unknown cells", got == expected)
check("OccupancyGrid: values span 0 .. 100 and include unknown cells",
      min(v for v in got if v >= 0) == 0 and max(got) == 100 and -1 in got)

# --- /flockmap/grid_map, grid_map_msgs/GridMap ----------------------------------------------
grids = samples(grid_txt, "grid_map")
check(f"GridMap: {len(grids)} maps received", len(grids) >= 1)
g = grids[-1]
check(f"GridMap: the last one is of step {steps - 1}", (int(g[0][1]), int(g[0][2])) == final)
check("GridMap: frame_id map", g[0][3] == "map")
gi = [float(v) for v in g[1][1:11]]
check("GridMap: resolution, lengths nx and ny cells, pose the grid's centre",
      gi == [spacing, nx * spacing, ny * spacing, xs[0] + (nx - 1) * spacing / 2,
             ys[0] + (ny - 1) * spacing / 2, 0.0, 0.0, 0.0, 0.0, 1.0])
check("GridMap: start indices 0 0", g[1][11:13] == ["0", "0"])
check("GridMap: layers estimate confidence", g[2] == ["layers", "estimate", "confidence"])
check("GridMap: basic layer estimate", g[3] == ["basic_layers", "estimate"])
check("GridMap: two layers of data", len(g) == 8)
layout = ["layout", "0", "column_index", str(ny), str(nx * ny), "row_index", str(nx), str(nx)]
for name, layer, lines in (("estimate", est, g[4:6]), ("confidence", conf, g[6:8])):
    check(f"GridMap {name}: column-major layout (column_index {ny}, row_index {nx})",
          lines[0] == layout)
    vals = [float(v) for v in lines[1][1:]]
    ok = len(vals) == nx * ny
    for iy in range(ny):
        for ix in range(nx):
            k = iy * nx + ix
            want = float("nan") if math.isnan(est[k]) else f32(layer[k])
            if ok and not same(vals[(ny - 1 - iy) * nx + (nx - 1 - ix)], want):
                ok = False
    check(f"GridMap {name}: map.csv's doubles as float32 at grid_map's indices, NaN where "
          "unknown", ok)

# --- /flockmap/poses, geometry_msgs/PoseArray -----------------------------------------------
with open(f"{run}/trajectories.csv") as f:
    traj = {}
    for r in csv.DictReader(f):
        traj.setdefault(int(r["step"]), []).append(r)
arrays = samples(poses_txt, "poses")
check(f"PoseArray: {len(arrays)} of {steps} steps received", len(arrays) >= 1)
bad = []
seen = set()
for a in arrays:
    sec, ns = int(a[0][1]), int(a[0][2])
    step = round((sec + ns * 1e-9) / dt)
    seen.add(step)
    rows_ = traj.get(step, [])
    if stamp_of(step) != (sec, ns) or a[0][3] != "map" or int(a[0][4]) != len(rows_) or \
            len(a) != 1 + len(rows_):
        bad.append(f"step {step}: header {a[0]}, {len(rows_)} agents in trajectories.csv")
        continue
    for r, line in zip(rows_, a[1:]):
        p = [float(v) for v in line[1:]]
        x, y, vx, vy = (float(r[k]) for k in ("x", "y", "vx", "vy"))
        if vx == 0 and vy == 0:
            q = [0.0, 0.0, 0.0, 1.0]
        else:
            yaw = math.atan2(vy, vx)
            q = [0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]
        if p[0:3] != [x, y, 0.0] or any(abs(u - v) > 1e-15 for u, v in zip(p[3:], q)):
            bad.append(f"step {step} agent {r['agent']}: {p} against {x} {y} {q}")
            break
for b in bad[:3]:
    print("  " + b)
check("PoseArray: every one received equals trajectories.csv at its step (positions exactly, "
      "the heading of the velocity as a quaternion)", not bad)
check(f"PoseArray: the final step {steps - 1} received", steps - 1 in seen)
check("PoseArray: no step twice", len(seen) == len(arrays))
if seen:
    gaps = [s for s in range(min(seen), steps) if s not in seen]
    print(f"     (steps {min(seen)} .. {steps - 1} received but {len(gaps)}: "
          "the reader matched the writer at the first; keep last 10 may drop more)")
print(f"{'FAILED' if failed else 'all passed'} ({failed} failed)")
sys.exit(1 if failed else 0)

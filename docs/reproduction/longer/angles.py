#!/usr/bin/env python3
"""Line-of-centres angle of particles I and J, their orientations and their distance, every 0.5 s.

    angles.py out/longer/3d/trajectories.csv 0 1
"""
import csv, math, sys
from collections import defaultdict
rows = defaultdict(dict)
for r in csv.DictReader(open(sys.argv[1])):
    rows[float(r["time"])][int(r["particle"])] = (float(r["x"]), float(r["y"]), float(r["angle"]))
i, j = int(sys.argv[2]), int(sys.argv[3])
for t in sorted(rows):
    if abs(t * 2 - round(t * 2)) < 1e-9:
        a, b = rows[t][i], rows[t][j]
        th = math.degrees(math.atan2(b[1] - a[1], b[0] - a[0]))
        print(f"{t:6.1f} pair {th:8.3f}  orient {math.degrees(a[2]):8.3f} {math.degrees(b[2]):8.3f}  d {math.hypot(b[0]-a[0], b[1]-a[1])*1e6:7.3f}")

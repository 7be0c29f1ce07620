#!/usr/bin/env python3
"""Largest deviation of a run's trajectories from a reference run's, at the output times.

    deviation.py REFERENCE/trajectories.csv RUN/trajectories.csv [--until T]

At every output time t both runs have (the reference's outputs must include the run's),
it takes for each particle the distance between the two centres, relative to the distance
that particle travelled in the reference up to t, and the difference of the line-of-centres
angle of each pair and of each particle's orientation, in degrees. It prints the largest of
each over t <= T (default: every time), and the time where it occurs.
"""
import argparse
import csv
import math
from collections import defaultdict


def read(path):
    rows = defaultdict(dict)
    with open(path) as f:
        for r in csv.DictReader(f):
            t = round(float(r["time"]), 9)
            rows[t][int(r["particle"])] = (float(r["x"]), float(r["y"]), float(r["angle"]))
    return dict(sorted(rows.items()))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("reference")
    ap.add_argument("run")
    ap.add_argument("--until", type=float, default=math.inf)
    a = ap.parse_args()
    ref, run = read(a.reference), read(a.run)
    times = [t for t in run if t in ref and t <= a.until]
    missing = [t for t in run if t not in ref and t <= a.until]
    if missing:
        raise SystemExit(f"reference has no rows at {missing[:5]}")
    travelled = defaultdict(float)
    last = None
    worst = {"position (fraction of distance travelled)": (0.0, 0.0),
             "pair angle (deg)": (0.0, 0.0), "orientation (deg)": (0.0, 0.0)}

    def keep(key, v, t):
        if v > worst[key][0]:
            worst[key] = (v, t)

    for t in sorted(ref):
        if t > a.until:
            break
        if last is not None:
            for k, (x, y, _) in ref[t].items():
                x0, y0, _ = ref[last][k]
                travelled[k] += math.hypot(x - x0, y - y0)
        last = t
        if t not in run or t == 0:
            continue
        ks = sorted(ref[t])
        for k in ks:
            (x, y, th), (u, v, ph) = ref[t][k], run[t][k]
            keep("position (fraction of distance travelled)",
                 math.hypot(x - u, y - v) / travelled[k], t)
            keep("orientation (deg)", abs(math.degrees(th - ph)), t)
        for i in ks:
            for j in ks:
                if j <= i:
                    continue
                def ang(s):
                    return math.atan2(s[j][1] - s[i][1], s[j][0] - s[i][0])
                d = math.degrees(ang(ref[t]) - ang(run[t]))
                d = (d + 180.0) % 360.0 - 180.0
                keep("pair angle (deg)", abs(d), t)
    print(f"{len(times)} output times up to t = {max(times)} s")
    for k, (v, t) in worst.items():
        print(f"  largest {k}: {v:.3e} at t = {t} s")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Largest deviation of a run's trajectories from a reference run's, at the output times.

    deviation.py REFERENCE/trajectories.csv RUN/trajectories.csv [--until T] [--at T1,T2,...]

At every output time t both runs have (the reference's outputs must include the run's),
it takes for each particle the distance between the two centres, relative to the distance
that particle travelled in the reference up to t, and the difference of the line-of-centres
angle of each pair and of each particle's orientation, in degrees. It prints the largest of
each over t <= T (default: every time), and the time where it occurs. With --at it prints
instead one line per listed time: the largest position deviation over the particles (as a
fraction of the distance travelled), the largest pair-angle difference (degrees, signed as
reference minus run) and the reference's pair angle there.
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
    ap.add_argument("--at", default=None,
                    help="comma-separated output times: one line of deviations per time")
    a = ap.parse_args()
    ref, run = read(a.reference), read(a.run)
    times = [t for t in run if t in ref and t <= a.until]
    missing = [t for t in run if t not in ref and t <= a.until]
    if missing:
        raise SystemExit(f"reference has no rows at {missing[:5]}")
    travelled = defaultdict(float)
    last = None
    at = None if a.at is None else [round(float(t), 9) for t in a.at.split(",")]
    if at is not None:
        absent = [t for t in at if t not in ref or t not in run]
        if absent:
            raise SystemExit(f"no rows at t = {absent} in both runs")
        a.until = max(at)
    per_time = {}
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
        position, pair = 0.0, (0.0, 0.0)
        for k in ks:
            (x, y, th), (u, v, ph) = ref[t][k], run[t][k]
            dev = math.hypot(x - u, y - v) / travelled[k]
            position = max(position, dev)
            keep("position (fraction of distance travelled)", dev, t)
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
                if abs(d) >= abs(pair[0]):
                    pair = (d, math.degrees(ang(ref[t])))
        per_time[t] = (position, pair)
    if at is not None:
        print("t (s) | position / distance travelled | pair angle difference (deg) | reference pair angle (deg)")
        for t in at:
            position, (d, angle) = per_time[t]
            print(f"{t:g} | {position:.2e} | {d:+.4f} | {angle:.3f}")
        return
    print(f"{len(times)} output times up to t = {max(times)} s")
    for k, (v, t) in worst.items():
        print(f"  largest {k}: {v:.3e} at t = {t} s")


if __name__ == "__main__":
    main()

"""Run time against velocity error, depsim and the body-fitted FEM peer side by side.

    python3 benchmarks/fem/time_against_error.py [--fem-dir benchmarks/fem] [--depsim target/release/depsim]
        [--cells 128,192,256,384,512,768,1024] [--orders 2,3,4,5] [--references pair_2c,ellipse_pair]
        [--out docs/figures/time_against_error] [--repeat 3]

For each FEM reference (benchmarks/fem/reference/NAME.json, its DEP case), on this machine and
in this one process:

- depsim: `depsim velocities SCENE --json` on the reference's scene at each grid (scenes from
  benchmarks/fem/scenes.py), the wall time it reports (`wall_time_seconds`: the whole
  evaluation, electric solve and Maxwell stress included, the process start left out);
- FEM: the peer's `reference.run_one` at each order on the base mesh (mesh, 3N Stokes solves
  for the resistance matrix, electric solve and Maxwell-stress force; Python start-up and
  imports left out), one thread.

Errors as issue 14 defines them (benchmarks/fem/compare.py): translation = max |U - U_ref| over
the largest reference speed, rotation = max |Omega - Omega_ref| over (largest speed / largest
semi-axis); for depsim also the hydrodynamic part alone ("mobility": the reference mobility
applied to depsim's own loads). Each time is the best of --repeat runs (the machine is shared).
Writes a markdown table (stdout and OUT.md) and a log-log plot of time against error (OUT.svg),
and the speed ratios at errors 1e-3 and 1e-4 (log-log interpolation of each method's curve).
"Hydrodynamics alone" is depsim's time against its mobility error alone (the error its
velocities would have with exact DEP loads; the time is still the whole evaluation's).
"""

import argparse
import json
import math
import os
import sys

import numpy as np


def svg_plot(series, path, xlabel, ylabel, title):
    """A log-log plot of (name, style, [(x, y)]) series as a standalone SVG."""
    W, H, L, R, T, B = 640, 440, 70, 20, 30, 50
    xs = [x for _, _, pts in series for x, _ in pts if x > 0]
    ys = [y for _, _, pts in series for _, y in pts if y > 0]
    lx0, lx1 = math.floor(math.log10(min(xs))), math.ceil(math.log10(max(xs)))
    ly0, ly1 = math.floor(math.log10(min(ys))), math.ceil(math.log10(max(ys)))
    px = lambda x: L + (math.log10(x) - lx0) / (lx1 - lx0) * (W - L - R)
    py = lambda y: H - B - (math.log10(y) - ly0) / (ly1 - ly0) * (H - T - B)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
           f'<rect width="{W}" height="{H}" fill="white"/>',
           f'<text x="{W / 2}" y="18" text-anchor="middle" font-size="14">{title}</text>']
    for e in range(lx0, lx1 + 1):
        x = px(10 ** e)
        out.append(f'<line x1="{x}" y1="{T}" x2="{x}" y2="{H - B}" stroke="#ddd"/>')
        out.append(f'<text x="{x}" y="{H - B + 16}" text-anchor="middle">1e{e}</text>')
    for e in range(ly0, ly1 + 1):
        y = py(10 ** e)
        out.append(f'<line x1="{L}" y1="{y}" x2="{W - R}" y2="{y}" stroke="#ddd"/>')
        out.append(f'<text x="{L - 6}" y="{y + 4}" text-anchor="end">1e{e}</text>')
    out.append(f'<rect x="{L}" y="{T}" width="{W - L - R}" height="{H - T - B}" fill="none" stroke="black"/>')
    out.append(f'<text x="{(L + W - R) / 2}" y="{H - 12}" text-anchor="middle">{xlabel}</text>')
    out.append(f'<text x="16" y="{(T + H - B) / 2}" text-anchor="middle" transform="rotate(-90 16 {(T + H - B) / 2})">{ylabel}</text>')
    for i, (name, (colour, dash), pts) in enumerate(series):
        pts = sorted((x, y) for x, y in pts if x > 0 and y > 0)
        d = " ".join(f"{px(x):.1f},{py(y):.1f}" for x, y in pts)
        out.append(f'<polyline points="{d}" fill="none" stroke="{colour}" stroke-width="2" stroke-dasharray="{dash}"/>')
        for x, y in pts:
            out.append(f'<circle cx="{px(x):.1f}" cy="{py(y):.1f}" r="3" fill="{colour}"/>')
        ly = T + 16 + 16 * i
        out.append(f'<line x1="{W - R - 190}" y1="{ly}" x2="{W - R - 160}" y2="{ly}" stroke="{colour}" stroke-width="2" stroke-dasharray="{dash}"/>')
        out.append(f'<text x="{W - R - 154}" y="{ly + 4}">{name}</text>')
    out.append("</svg>")
    with open(path, "w") as fh:
        fh.write("\n".join(out) + "\n")


def time_at(points, target):
    """Time at error `target` by log-log interpolation of (time, error) points, or None."""
    pts = sorted(points)
    best = None
    for (t0, e0), (t1, e1) in zip(pts, pts[1:]):
        if (e0 - target) * (e1 - target) <= 0 and e0 != e1:
            a = (math.log(target) - math.log(e0)) / (math.log(e1) - math.log(e0))
            t = math.exp(math.log(t0) + a * (math.log(t1) - math.log(t0)))
            best = t if best is None else min(best, t)
    # A point already below the target at a smaller time counts too.
    for t, e in pts:
        if e <= target and (best is None or t < best):
            best = t
    return best


def fem_errors(ref, ci, vel):
    """Issue 14's errors of velocities `vel` (3 per body) against case `ci` of `ref`."""
    cfg = ref["config"]
    rc = ref["cases"][ci]
    n = len(cfg["particles"])
    v = np.asarray(vel).reshape(n, 3)
    Ur = np.array([p["velocity"] for p in rc["particles"]])
    Wr = np.array([p["angular_velocity"] for p in rc["particles"]])
    vmax = np.max(np.hypot(Ur[:, 0], Ur[:, 1]))
    L = max(max(p["semi_axes"]) if p["shape"] == "ellipse" else p["radius"] for p in cfg["particles"]) * 1e-6
    return (float(np.max(np.hypot(*(v[:, :2] - Ur).T)) / vmax),
            float(np.max(np.abs(v[:, 2] - Wr)) / (vmax / L)))


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.join(here, "..", "..")
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fem-dir", default=os.path.join(root, "benchmarks", "fem"))
    ap.add_argument("--depsim", default=os.path.join(root, "target", "release", "depsim"))
    ap.add_argument("--cells", default="128,192,256,384,512,768,1024")
    ap.add_argument("--orders", default="2,3,4,5")
    ap.add_argument("--references", default="pair_2c,ellipse_pair")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", default=os.path.join(root, "docs", "figures", "time_against_error"))
    a = ap.parse_args()
    os.environ["OMP_NUM_THREADS"] = "1"
    sys.path.insert(0, os.path.abspath(a.fem_dir))
    import compare  # noqa: E402  (the peer's scripts)
    import reference as fem  # noqa: E402

    cells = [int(c) for c in a.cells.split(",")]
    orders = [int(o) for o in a.orders.split(",")]
    lines = ["| reference | method | resolution | translation error | rotation error | mobility alone: translation | rotation | seconds |",
             "|---|---|---|---|---|---|---|---|"]
    summary = []
    series = []
    colours = {"pair_2c": "#1f77b4", "ellipse_pair": "#d62728", "lone_circle": "#2ca02c"}
    for name in a.references.split(","):
        ref = json.load(open(os.path.join(a.fem_dir, "reference", name + ".json")))
        cfg = ref["config"]
        ci = next(i for i, c in enumerate(cfg["cases"]) if c.get("dep", False))
        case = cfg["cases"][ci]
        dpts, fpts, mpts = [], [], []
        for nx in cells:
            runs = [compare.run_depsim(a.depsim, cfg, case, nx, nice=False) for _ in range(a.repeat)]
            d = min(runs, key=lambda r: r["wall_time_seconds"])
            e = compare.errors(ref, ci, d)
            t = d["wall_time_seconds"]
            err = max(e["translation"], e["rotation"])
            dpts.append((t, err))
            mpts.append((t, max(e["translation_mobility"], e["rotation_mobility"])))
            lines.append(f"| {name} | depsim | {nx}² | {e['translation']:.2e} | {e['rotation']:.2e} | "
                         f"{e['translation_mobility']:.2e} | {e['rotation_mobility']:.2e} | {t:.3f} |")
            print(lines[-1], flush=True)
        for k in orders:
            runs = [fem.run_one(cfg, 0, k) for _ in range(a.repeat)]
            r = min(runs, key=lambda r: r["seconds_total"])
            et, er = fem_errors(ref, ci, r["velocities"][ci])
            t = r["seconds_total"]
            fpts.append((t, max(et, er)))
            lines.append(f"| {name} | FEM | p = {k} | {et:.2e} | {er:.2e} | | | {t:.3f} |")
            print(lines[-1], flush=True)
        cell = lambda t: f"{t:.3f}" if t else "not reached"
        for target in (1e-3, 1e-4):
            td, tf, tm = time_at(dpts, target), time_at(fpts, target), time_at(mpts, target)
            ratio = lambda a, b: f"{a / b:.2f}" if a and b else "–"
            summary.append(f"| {name} | {target:.0e} | {cell(td)} | {cell(tm)} | {cell(tf)} | {ratio(tf, td)} | {ratio(tf, tm)} |")
        col = colours.get(name, "black")
        series.append((f"{name}, depsim", (col, ""), dpts))
        series.append((f"{name}, depsim, hydrodynamics alone", (col, "2,3"), mpts))
        series.append((f"{name}, FEM", (col, "6,4"), fpts))
    lines += ["", "| reference | velocity error | depsim s | depsim s, hydrodynamic error alone | FEM s | FEM / depsim | FEM / depsim, hydrodynamics alone |",
              "|---|---|---|---|---|---|---|"] + summary
    text = "\n".join(lines)
    print("\n".join([""] + lines[-(len(summary) + 2):]))
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out + ".md", "w") as fh:
        fh.write(text + "\n")
    svg_plot(series, a.out + ".svg", "wall time, s (one core)", "velocity error (max of translation, rotation)",
             "DEP-driven velocities: depsim (solid) and body-fitted FEM (dashed)")


if __name__ == "__main__":
    main()

"""depsim's DEP forces and torques (`depsim forces --json`) against the FEM references.

    python3 electric_forces.py [REFERENCE.json ...] --cells 256,512,1024
                               [--depsim ../../target/release/depsim] [--json out.json]

Without references: pair_2c, ellipse_pair and every pair of reference/acceptance/.  The
reference force is the volume-form Maxwell stress of the body-fitted FEM (README.md; estimated
errors <= 1e-8 relative).  Per case and grid:

  force:  max_k |F_k - F_ref,k| / |F_ref,k|
  torque: max_k |tau_k - tau_ref,k| / max(|tau_ref,k|, F_max a_k), F_max = max_j |F_ref,j|,
          a_k the largest semi-axis of body k (a circle's DC torque is zero: the scale
          F_max a_k is the torque a force of the pair's size exerts at the body's radius)
  net:    |sum_k F_k - sum_k F_ref,k| / F_max  (the error of the pair's net force, which
          pumps flow in a free-net-flux channel); `ref net` is |sum_k F_ref,k| / F_max

`c.torque` is the same torque error of the contour torque (`contour_torque`, a cross-check).
Then per grid the largest error over the cases with the least-squares order between grids, and
the per-case table (markdown).  `--tables-from A.json B.json` prints the tables of earlier
`--json` outputs without running depsim.
"""

import argparse
import glob
import json
import math
import os
import subprocess
import sys
import tempfile

import numpy as np

import scenes as scene_writer

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_DEPSIM = os.path.join(HERE, "..", "..", "target", "release", "depsim")
DEFAULT_REFS = ["reference/pair_2c.json", "reference/ellipse_pair.json"]


def semi_axis(p):
    return (max(p["semi_axes"]) if p["shape"] == "ellipse" else p["radius"]) * 1e-6


def run_forces(depsim, cfg, nx):
    case = next(c for c in cfg["cases"] if c.get("dep", False))
    text = scene_writer.scene_text(cfg, case, nx)
    depsim = os.path.abspath(depsim)
    # `depsim forces` writes its field files under out/ of the working directory: a scratch one
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "scene.toml")
        with open(path, "w") as fh:
            fh.write(text)
        out = subprocess.run(["nice", depsim, "forces", path, "--json"], check=True, capture_output=True, text=True, cwd=tmp).stdout
    return json.loads(out)


def errors(ref, d):
    """Force, torque and net-force errors of one `depsim forces --json` result."""
    cfg = ref["config"]
    F = np.array([p["force"] for p in d["particles"]])
    T = np.array([p["torque"] for p in d["particles"]])
    Fr = np.array([p["force"] for p in ref["dep"]["particles"]])
    Tr = np.array([p["torque"] for p in ref["dep"]["particles"]])
    fmax = float(np.max(np.hypot(*Fr.T)))
    a = np.array([semi_axis(p) for p in cfg["particles"]])
    return {
        "force": float(np.max(np.hypot(*(F - Fr).T) / np.hypot(*Fr.T))),
        "torque": float(np.max(np.abs(T - Tr) / np.maximum(np.abs(Tr), fmax * a))),
        "torque_contour": float(
            np.max(np.abs(np.array([p["contour_torque"] for p in d["particles"]]) - Tr) / np.maximum(np.abs(Tr), fmax * a))
        ),
        "net": float(np.hypot(*(F.sum(0) - Fr.sum(0))) / fmax),
        "ref_net": float(np.hypot(*Fr.sum(0)) / fmax),
        "wall_time": d.get("wall_time_seconds", math.nan),
    }


def order(cells, values):
    x, y = np.log(np.array(cells, float)), np.log(np.array(values, float))
    return float(-np.polyfit(x, y, 1)[0]) if len(cells) > 1 else math.nan


def summary(rows, cells):
    """The largest error per grid over the cases, and the per-case markdown table."""
    print("| grid | force (max over the cases) | torque | net force |")
    print("|---|---|---|---|")
    worst = {}
    for nx in cells:
        w = {}
        for k in ("force", "torque", "net"):
            r = max((r for r in rows if r["cells"] == nx), key=lambda r: r[k])
            w[k] = (r[k], r["reference"])
        worst[nx] = w
        print(f"| {nx}² | {w['force'][0]:.2e} ({w['force'][1]}) | {w['torque'][0]:.2e} ({w['torque'][1]}) | {w['net'][0]:.2e} ({w['net'][1]}) |")
    if len(cells) > 1:
        print()
        print(
            "least-squares order of the largest error: "
            + ", ".join(f"{k} {order(cells, [worst[nx][k][0] for nx in cells]):.2f}" for k in ("force", "torque", "net"))
        )
    print()
    grids = " / ".join(f"{nx}²" for nx in cells)
    print(f"| case | force {grids} | torque {grids} | net force {grids} |")
    print("|---|---|---|---|")
    for name in dict.fromkeys(r["reference"] for r in rows):
        by = {r["cells"]: r for r in rows if r["reference"] == name}
        cols = [" / ".join(f"{by[nx][k]:.1e}" if nx in by else "–" for nx in cells) for k in ("force", "torque", "net")]
        print(f"| {name} | " + " | ".join(cols) + " |")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("references", nargs="*")
    ap.add_argument("--cells", default="256,512,1024")
    ap.add_argument("--depsim", default=DEFAULT_DEPSIM)
    ap.add_argument("--json", default=None)
    ap.add_argument("--tables-from", nargs="+", default=None, metavar="JSON", help="print the tables of earlier --json outputs, run nothing")
    a = ap.parse_args()
    cells = [int(s) for s in a.cells.split(",")]
    if a.tables_from:
        rows = [r for p in a.tables_from for r in json.load(open(p))]
        summary(rows, cells)
        return
    paths = a.references or [os.path.join(HERE, p) for p in DEFAULT_REFS] + sorted(
        glob.glob(os.path.join(HERE, "reference", "acceptance", "acc*.json"))
    )
    refs = [json.load(open(p)) for p in paths]
    refs = [r for r in refs if "dep" in r]
    if not refs:
        sys.exit("no reference with DEP forces given")
    rows = []
    print(f"{'case':48} {'grid':>6} {'force':>9} {'torque':>9} {'net':>9} {'ref net':>9} {'s':>6} {'c.torque':>9}")
    for ref in refs:
        for nx in cells:
            e = errors(ref, run_forces(a.depsim, ref["config"], nx))
            e.update(reference=ref["name"], cells=nx)
            rows.append(e)
            print(
                f"{ref['name']:48} {nx:5}² {e['force']:9.2e} {e['torque']:9.2e} {e['net']:9.2e} {e['ref_net']:9.2e} {e['wall_time']:6.2f} {e['torque_contour']:9.2e}",
                flush=True,
            )
    print()
    summary(rows, cells)
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(rows, fh, indent=1)


if __name__ == "__main__":
    main()

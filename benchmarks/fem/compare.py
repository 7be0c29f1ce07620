"""Run `depsim velocities --json` on a reference's scenes and print its errors.

    python3 compare.py reference/pair_2c.json [...] --cells 256,384,512,1024
                       [--depsim ../../target/release/depsim] [--json out.json]

Errors (issue 14's definitions; with these its tables are reproduced to the printed digits):
  force:        max over particles of |F_k - F_ref,k| / |F_ref,k|   (vector norms; DEP cases)
  translation:  max over particles of |U_k - U_ref,k| / max_k |U_ref,k|  (the largest speed)
  rotation:     max over particles of |Omega_k - Omega_ref,k| / (max_k |U_ref,k| / L),
                L the largest semi-axis
  lone body:    relative error of the driven component (U_x for force_x, U_y for force_y,
                Omega for torque); the other components against the driven scale
                (speed, or |Omega| L for a torque)
  mobility-only: the same translation/rotation errors of depsim's velocities against
                M_ref (F, tau) with depsim's own loads: the hydrodynamic error alone.
"""

import argparse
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


def largest_semi_axis(cfg):
    return max(max(p["semi_axes"]) if p["shape"] == "ellipse" else p["radius"] for p in cfg["particles"]) * 1e-6


def run_depsim(depsim, cfg, case, nx, nice=True):
    text = scene_writer.scene_text(cfg, case, nx)
    with tempfile.NamedTemporaryFile("w", suffix=".toml", delete=False) as fh:
        fh.write(text)
        path = fh.name
    try:
        cmd = (["nice"] if nice else []) + [depsim, "velocities", path, "--json"]
        out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    finally:
        os.unlink(path)
    return json.loads(out)


def errors(ref, case_index, d):
    """Errors of one depsim result `d` against case `case_index` of reference `ref`."""
    cfg = ref["config"]
    case = cfg["cases"][case_index]
    rc = ref["cases"][case_index]
    n = len(cfg["particles"])
    U = np.array([p["velocity"] for p in d["particles"]])
    W = np.array([p["angular_velocity"] for p in d["particles"]])
    Ur = np.array([p["velocity"] for p in rc["particles"]])
    Wr = np.array([p["angular_velocity"] for p in rc["particles"]])
    vmax = np.max(np.hypot(Ur[:, 0], Ur[:, 1]))
    L = largest_semi_axis(cfg)
    out = {"wall_time": d.get("wall_time_seconds", math.nan)}
    du = np.hypot(*(U - Ur).T)
    if case.get("dep", False):
        F = np.array([p["dep_force"] for p in d["particles"]])
        Fr = np.array([p["force"] for p in ref["dep"]["particles"]])
        out["force"] = float(np.max(np.hypot(*(F - Fr).T) / np.hypot(*Fr.T)))
        out["translation"] = float(np.max(du) / vmax)
        out["rotation"] = float(np.max(np.abs(W - Wr)) / (vmax / L))
        # hydrodynamics alone: reference mobility applied to depsim's own total loads
        M = np.array(ref["mobility"]["matrix"])
        Ld = np.concatenate([[p["force"][0], p["force"][1], p["torque"]] for p in d["particles"]])
        Y = M @ Ld
        out["translation_mobility"] = float(np.max(np.hypot(*(U - Y.reshape(n, 3)[:, :2]).T)) / vmax)
        out["rotation_mobility"] = float(np.max(np.abs(W - Y.reshape(n, 3)[:, 2])) / (vmax / L))
    else:
        name = case["name"]
        if name.endswith("torque"):
            out["driven"] = float(abs(W[0] - Wr[0]) / abs(Wr[0]))
            vscale = abs(Wr[0]) * L
        else:
            c = 0 if name.endswith("force_x") else 1
            out["driven"] = float(abs(U[0, c] - Ur[0, c]) / abs(Ur[0, c]))
            vscale = vmax
        out["translation"] = float(np.max(du) / vscale)
        out["rotation"] = float(np.max(np.abs(W - Wr)) / (vscale / L))
    out["velocities"] = U.tolist()
    out["angular_velocities"] = W.tolist()
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("references", nargs="+")
    ap.add_argument("--cells", default="256,384,512,1024")
    ap.add_argument("--depsim", default=DEFAULT_DEPSIM)
    ap.add_argument("--json", default=None, help="write every error to this file")
    a = ap.parse_args()
    cells = [int(s) for s in a.cells.split(",")]
    rows = []
    for path in a.references:
        ref = json.load(open(path))
        for ci, case in enumerate(ref["config"]["cases"]):
            for nx in cells:
                d = run_depsim(a.depsim, ref["config"], case, nx)
                e = errors(ref, ci, d)
                e.update(reference=ref["name"], case=case["name"], cells=nx)
                rows.append(e)
                if "driven" in e:
                    print(f"{ref['name']:>14} {case['name']:>8} {nx:5}²  driven-component error {e['driven']:.2e}"
                          f"  (other components: translation {e['translation']:.1e}, rotation {e['rotation']:.1e})  {e['wall_time']:.2f} s")
                else:
                    print(f"{ref['name']:>14} {case['name']:>8} {nx:5}²  force {e['force']:.2e}  translation {e['translation']:.2e}"
                          f"  rotation {e['rotation']:.2e}  | with depsim's forces: translation {e['translation_mobility']:.2e}"
                          f"  rotation {e['rotation_mobility']:.2e}  {e['wall_time']:.2f} s")
                sys.stdout.flush()
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(rows, fh, indent=1)


if __name__ == "__main__":
    main()

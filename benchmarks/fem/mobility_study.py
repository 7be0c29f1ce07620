"""depsim's mobility matrix against a reference's, over grids and IB options.

    python3 mobility_study.py reference/lone_circle.json --cells 256,512,1024 \
        [--opts "inset=0.43 spacing=2" ...] [--example ../../target/release/examples/fem_mobility]

Runs the `fem_mobility` example (cargo build --release --example fem_mobility) and prints,
per grid and option set, the error of every column of the nondimensional mobility
D M D (D = diag(1, 1, L) per body, L its largest semi-axis: U, Omega L per F, tau / L): max over rows of the error
over the column's largest entry; and for one body the relative error of each diagonal entry.
For a reference with a DEP case, also the errors (issue 14's metrics, compare.py) of the
velocities M (F_dep, tau_dep) with the reference's own DEP loads: the hydrodynamic error of
the DEP-driven velocities alone.
"""

import argparse
import json
import os
import subprocess

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
EXAMPLE = os.path.join(HERE, "..", "..", "target", "release", "examples", "fem_mobility")


def scale(cfg):
    d = []
    for p in cfg["particles"]:
        L = (max(p["semi_axes"]) if p["shape"] == "ellipse" else p["radius"]) * 1e-6
        d += [1.0, 1.0, L]
    return np.diag(d)


def column_errors(M, Mref, D):
    A, B = D @ M @ D, D @ Mref @ D
    return np.max(np.abs(A - B), axis=0) / np.max(np.abs(B), axis=0)


def run(example, ref_path, nx, opts):
    out = subprocess.run(["nice", example, ref_path, str(nx)] + opts, check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("reference")
    ap.add_argument("--cells", default="256,512,1024")
    ap.add_argument("--opts", nargs="*", default=[""])
    ap.add_argument("--example", default=EXAMPLE)
    a = ap.parse_args()
    ref = json.load(open(a.reference))
    Mref = np.array(ref["mobility"]["matrix"])
    D = scale(ref["config"])
    n = len(ref["config"]["particles"])
    for o in a.opts:
        for nx in [int(s) for s in a.cells.split(",")]:
            d = run(a.example, a.reference, nx, o.split())
            M = np.array(d["mobility"])
            if n == 1:
                rel = (np.diag(M) - np.diag(Mref)) / np.diag(Mref)
                A, B = D @ M @ D, D @ Mref @ D
                # translation-rotation coupling, against the geometric mean of the diagonal
                cpl = np.abs(A - B)[[0, 1, 0, 1], [2, 2, 1, 0]].max() / np.sqrt(B[0, 0] * B[2, 2])
                print(f"{o or 'default':>28} {nx:5}²  U_x/F_x {rel[0]:+.3e}  U_y/F_y {rel[1]:+.3e}  Ω/τ {rel[2]:+.3e}"
                      f"  coupling {cpl:.1e}  (its {d['constraint_iterations']}, {d['seconds']:.2f} s)", flush=True)
            else:
                ce = column_errors(M, Mref, D)
                extra = ""
                for ci, c in enumerate(ref["config"]["cases"]):
                    if c.get("dep"):
                        L = np.concatenate([[q["force"][0], q["force"][1], q["torque"]] for q in ref["cases"][ci]["load"]])
                        Y, Yr = (M @ L).reshape(n, 3), (Mref @ L).reshape(n, 3)
                        vmax = np.max(np.hypot(Yr[:, 0], Yr[:, 1]))
                        Lmax = np.max(np.diag(D)[2::3])
                        et = np.max(np.hypot(*(Y[:, :2] - Yr[:, :2]).T)) / vmax
                        er = np.max(np.abs(Y[:, 2] - Yr[:, 2])) / (vmax / Lmax)
                        extra = f"  DEP velocities: translation {et:.2e} rotation {er:.2e}"
                print(f"{o or 'default':>28} {nx:5}²  columns " + " ".join(f"{e:.2e}" for e in ce)
                      + f"  max {ce.max():.2e}{extra}  (its {d['constraint_iterations']}, {d['seconds']:.2f} s)", flush=True)


if __name__ == "__main__":
    main()

"""Convergence of depsim's rigid-body mobilities against the body-fitted references, by coupling.

    cargo build --release --example fem_mobility
    cd benchmarks/fem && nice python3 coupling_convergence.py [--cells 128,256,512,1024]
        [--couplings interface,multiblob] [--out ../../docs/figures/coupling_convergence.md]

For each reference (the lone circle and the lone 2:1 ellipse at 0° and 30° of the acceptance
set, and the case-2c pair and the ellipse pair) and each coupling, runs `fem_mobility`
(mobility_study.py's driver: the 3N x 3N mobility from 3N unit loads) at each grid and reports

- lone body: the relative error of each driven mobility, U_x/F_x, U_y/F_y, Omega/tau (what
  tests/fem_reference.rs asserts for the lone bodies), with the observed order between grids;
- pair: the hydrodynamic error of the DEP-driven velocities alone, the depsim mobility applied
  to the reference's own DEP loads against the reference's velocities (issue 14's metrics:
  translation over the largest speed, rotation over largest speed / largest semi-axis);

and the constraint iterations and seconds of the 3N solves. Writes the markdown table to OUT
with the command and the date.
"""

import argparse
import datetime
import math
import os
import sys

import numpy as np

from mobility_study import EXAMPLE, run, scale

HERE = os.path.dirname(os.path.abspath(__file__))
LONE = ["acceptance/lone_circle", "acceptance/lone_ellipse_0", "acceptance/lone_ellipse_30"]
PAIRS = ["pair_2c", "ellipse_pair"]


def dep_errors(ref, M, D):
    """Translation and rotation errors of M L against the reference's DEP-driven velocities."""
    n = M.shape[0] // 3
    for ci, c in enumerate(ref["config"]["cases"]):
        if c.get("dep"):
            L = np.concatenate([[q["force"][0], q["force"][1], q["torque"]] for q in ref["cases"][ci]["load"]])
            Mref = np.array(ref["mobility"]["matrix"])
            Y, Yr = (M @ L).reshape(n, 3), (Mref @ L).reshape(n, 3)
            vmax = np.max(np.hypot(Yr[:, 0], Yr[:, 1]))
            lmax = np.max(np.diag(D)[2::3])
            return (np.max(np.hypot(*(Y[:, :2] - Yr[:, :2]).T)) / vmax,
                    np.max(np.abs(Y[:, 2] - Yr[:, 2])) / (vmax / lmax))
    raise ValueError(ref["name"] + ": no DEP case")


def order(prev, e, n_prev, n):
    if prev is None or prev <= 0 or e <= 0:
        return ""
    return f" ({math.log(prev / e) / math.log(n / n_prev):.1f})"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cells", default="128,256,512,1024")
    ap.add_argument("--couplings", default="interface,multiblob")
    ap.add_argument("--example", default=EXAMPLE)
    ap.add_argument("--out", default=os.path.join(HERE, "..", "..", "docs", "figures", "coupling_convergence.md"))
    a = ap.parse_args()
    cells = [int(s) for s in a.cells.split(",")]
    lines = [f"`cd benchmarks/fem && nice python3 coupling_convergence.py {' '.join(sys.argv[1:])}`".replace(" `", "`"),
             f"({datetime.date.today().isoformat()}; errors relative, observed order in brackets)", "",
             "| reference | coupling | grid | error 1 | error 2 | error 3 | iterations (3N solves) | s |",
             "|---|---|---|---|---|---|---|---|"]
    print("\n".join(lines), flush=True)
    for name in LONE + PAIRS:
        path = os.path.join(HERE, "reference", name + ".json")
        import json
        ref = json.load(open(path))
        Mref = np.array(ref["mobility"]["matrix"])
        D = scale(ref["config"])
        for coupling in a.couplings.split(","):
            prev, n_prev = None, None
            for nx in cells:
                d = run(a.example, path, nx, [f"coupling={coupling}"])
                M = np.array(d["mobility"])
                if name in LONE:
                    e = np.abs((np.diag(M) - np.diag(Mref)) / np.diag(Mref))
                    labels = ["U_x/F_x", "U_y/F_y", "Ω/τ"]
                else:
                    e = np.array(dep_errors(ref, M, D) + (float("nan"),))
                    labels = ["translation", "rotation", ""]
                cellsx = [f"{labels[i]} {e[i]:.2e}{order(prev[i] if prev is not None else None, e[i], n_prev, nx)}"
                          if labels[i] else "" for i in range(3)]
                row = (f"| {os.path.basename(name)} | {coupling} | {nx}² | " + " | ".join(cellsx)
                       + f" | {d['constraint_iterations']} | {d['seconds']:.2f} |")
                lines.append(row)
                print(row, flush=True)
                prev, n_prev = e, nx
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    with open(a.out, "w") as fh:
        fh.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()

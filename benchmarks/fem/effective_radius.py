"""Effective hydrodynamic radius of depsim's marker ring for a lone circle, from the FEM.

    nice python3 effective_radius.py reference/calibration_circle_r6.json \
        --cells 256,384,512,768,1024,1536 [--opts "inset=0.43"]

For each driven mode (U_x/F_x, U_y/F_y, Omega/tau) the relative mobility error e of depsim
(the `fem_mobility` example) is turned into an effective-radius error with the FEM
sensitivity s = d ln M / d ln a (central difference over a +-0.1% radius change, same mesh
and order as the reference):  delta_a = a e / s.  Then delta_a / h is fitted as
c1 + c2 h / a (least squares over the grids) — a first-order offset of the ring's
hydrodynamic surface plus a curvature term.  An inset that removes the first-order error is
the used inset plus c1.
"""

import argparse
import copy
import json
import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import femref  # noqa: E402
import mobility_study  # noqa: E402


def sensitivity(cfg, rel=1e-3, order=6):
    out = []
    for f in (1 - rel, 1 + rel):
        c = copy.deepcopy(cfg)
        c["particles"][0]["radius"] *= f
        mesh = femref.build_mesh(c, 0, order, 0)
        R, _, _, _ = femref.stokes_resistance(c, mesh, order)
        out.append(np.diag(np.linalg.inv(R)))
    return (np.log(out[1]) - np.log(out[0])) / (np.log(1 + rel) - np.log(1 - rel))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("reference")
    ap.add_argument("--cells", default="256,384,512,768,1024,1536")
    ap.add_argument("--opts", default="")
    ap.add_argument("--example", default=mobility_study.EXAMPLE)
    a = ap.parse_args()
    femref.SetNumThreads(1)
    ref = json.load(open(a.reference))
    cfg = ref["config"]
    p = cfg["particles"][0]
    assert len(cfg["particles"]) == 1 and p["shape"] == "circle", "a lone circle"
    radius = p["radius"]
    s = sensitivity(cfg)
    print(f"FEM sensitivity d ln M / d ln a: U_x {s[0]:+.5f}, U_y {s[1]:+.5f}, Omega {s[2]:+.5f}")
    Mref = np.diag(np.array(ref["mobility"]["matrix"]))
    cells = [int(c) for c in a.cells.split(",")]
    rows = []
    for nx in cells:
        d = mobility_study.run(a.example, a.reference, nx, a.opts.split())
        e = (np.diag(np.array(d["mobility"])) - Mref) / Mref
        h = cfg["domain"]["width"] / nx
        da_h = radius * e / s / h
        rows.append((nx, h, e, da_h))
        print(f"{nx:5}²  a/h {radius / h:6.2f}  errors {e[0]:+.3e} {e[1]:+.3e} {e[2]:+.3e}   delta_a/h {da_h[0]:+.4f} {da_h[1]:+.4f} {da_h[2]:+.4f}", flush=True)
    H = np.array([r[1] for r in rows])
    A = np.vstack([np.ones_like(H), H / radius]).T
    for k, name in enumerate(("U_x", "U_y", "Omega")):
        y = np.array([r[3][k] for r in rows])
        c, *_ = np.linalg.lstsq(A, y, rcond=None)
        print(f"{name:>5}: delta_a = ({c[0]:+.4f} + {c[1]:+.3f} h/a) h   (largest misfit {np.abs(A @ c - y).max():.1e} h)")


if __name__ == "__main__":
    main()

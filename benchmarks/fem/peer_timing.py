"""The body-fitted FEM as a peer code: run time against velocity error.

    nice python3 peer_timing.py reference/pair_2c.json [--orders 2,3,4,5,6] [--levels 0]
                                [--repeat 3] [--json out.json]

For each (mesh level, order) it times, on one thread and without the task manager, what a
user of the FEM would pay for the velocities: the mesh (netgen, curved), the electric solve
and the volume-form Maxwell-stress forces (when the case has DEP), the 3N Stokes solves of
the resistance matrix with residual forces, and M (F, tau); no cross-checks.  Python's
start-up and the imports are not timed.  The error is issue 14's (compare.py) against the
reference file (which comes from a finer sweep).  The fastest of --repeat runs is kept.
Level 0 is the reference's base mesh; level -1 doubles every mesh size, level 1 halves it.
"""

import argparse
import json
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import femref  # noqa: E402
import reference as refmod  # noqa: E402


def velocity_errors(cfg, ref, Y, case_index):
    n = len(cfg["particles"])
    rc = ref["cases"][case_index]
    Ur = np.array([p["velocity"] for p in rc["particles"]])
    Wr = np.array([p["angular_velocity"] for p in rc["particles"]])
    Y = Y.reshape(n, 3)
    vmax = np.max(np.hypot(Ur[:, 0], Ur[:, 1]))
    L = max(max(p["semi_axes"]) if p["shape"] == "ellipse" else p["radius"] for p in cfg["particles"]) * 1e-6
    if cfg["cases"][case_index].get("dep") or n > 1:
        return float(np.max(np.hypot(*(Y[:, :2] - Ur).T)) / vmax), float(np.max(np.abs(Y[:, 2] - Wr)) / (vmax / L))
    scale = vmax if vmax > 0 else abs(Wr[0]) * L
    return float(np.max(np.hypot(*(Y[:, :2] - Ur).T)) / scale), float(np.max(np.abs(Y[:, 2] - Wr)) / (scale / L))


def one_run(cfg, level, order):
    t0 = time.perf_counter()
    mesh = femref.build_mesh(cfg, level, order, 0)
    t1 = time.perf_counter()
    n = len(cfg["particles"])
    dep = np.zeros((n, 3))
    if refmod.needs_electric(cfg):
        dep, _, _, _, _ = femref.electric(cfg, mesh, order, crosscheck=False)
    t2 = time.perf_counter()
    R, _, _, _ = femref.stokes_resistance(cfg, mesh, order, crosscheck=False)
    M = np.linalg.inv(R)
    Ys = [M @ refmod.case_loads(cfg, c, dep) for c in cfg["cases"]]
    t3 = time.perf_counter()
    return {"elements": mesh.ne, "seconds_mesh": t1 - t0, "seconds_electric": t2 - t1, "seconds_stokes": t3 - t2, "seconds": t3 - t0}, Ys


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("reference")
    ap.add_argument("--orders", default="2,3,4,5,6")
    ap.add_argument("--levels", default="0")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", default=None)
    a = ap.parse_args()
    femref.SetNumThreads(1)
    ref = json.load(open(a.reference))
    cfg = ref["config"]
    rows = []
    print(f"{'level':>5} {'order':>5} {'elements':>8} {'mesh s':>7} {'electric s':>10} {'stokes s':>8} {'total s':>8}  errors (translation, rotation) per case")
    for level in [int(s) for s in a.levels.split(",")]:
        for order in [int(s) for s in a.orders.split(",")]:
            best = None
            for _ in range(a.repeat):
                t, Ys = one_run(cfg, level, order)
                if best is None or t["seconds"] < best[0]["seconds"]:
                    best = (t, Ys)
            t, Ys = best
            errs = [velocity_errors(cfg, ref, Y, ci) for ci, Y in enumerate(Ys)]
            rows.append(dict(t, level=level, order=order, errors=errs))
            print(f"{level:5} {order:5} {t['elements']:8} {t['seconds_mesh']:7.3f} {t['seconds_electric']:10.3f} {t['seconds_stokes']:8.3f} {t['seconds']:8.3f}  "
                  + "  ".join(f"{e[0]:.2e} {e[1]:.2e}" for e in errs), flush=True)
    if a.json:
        with open(a.json, "w") as fh:
            json.dump({"reference": a.reference, "rows": rows}, fh, indent=1)


if __name__ == "__main__":
    main()

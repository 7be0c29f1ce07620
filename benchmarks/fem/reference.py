"""Compute a body-fitted FEM reference for one configuration and write it as JSON.

    python3 reference.py configs/lone_circle.json [more.json ...] [--out reference/]
                         [--orders 3,4,5,6,7] [--fine-orders 5,6]
    python3 reference.py --reestimate reference/NAME.json [...]

For each configuration: a p-sweep on the base mesh (orders --orders) and on the uniformly
refined mesh (--fine-orders).  The reported value is the one at the highest fine order on
the refined mesh; its estimated error is the largest difference to its two nearest
neighbours in the sweep (one order lower on the refined mesh, the highest order on the base
mesh), an upper bound in practice since the sweep converges exponentially in p.  Every
sweep entry is kept in the output; `--reestimate` recomputes values and errors from the
stored sweeps.  Output format: README.md.  One thread (OMP_NUM_THREADS=1, no task manager);
run under `nice`.
"""

import argparse
import json
import os
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import femref  # noqa: E402

FORMAT = "depsim-fem-reference/1"


def needs_electric(cfg):
    return any(c.get("dep", False) for c in cfg["cases"])


def case_loads(cfg, case, dep):
    """Load vector (F_x, F_y, tau per body, SI) of one case: DEP (if asked) plus external."""
    n = len(cfg["particles"])
    L = np.zeros(3 * n)
    if case.get("dep", False):
        L += dep.ravel()
    for i, p in enumerate(case.get("external", [])):
        L[3 * i : 3 * i + 3] += [p["force"][0], p["force"][1], p["torque"]]
    return L


def needs_stokes(cfg):
    """A configuration with "solve": ["electric"] computes the DEP forces only."""
    return "stokes" in cfg.get("solve", ["stokes", "electric"])


def run_one(cfg, refinements, order, exterior=None):
    """One sweep entry.  exterior: optional potential imposed on the whole box boundary
    (femref.electric)."""
    t0 = time.perf_counter()
    mesh = femref.build_mesh(cfg, 0, order, refinements)
    t_mesh = time.perf_counter() - t0
    out = {"refinements": refinements, "order": order, "elements": mesh.ne, "seconds_mesh": t_mesh}
    if needs_stokes(cfg):
        R, Rtr, nds, ts = femref.stokes_resistance(cfg, mesh, order)
        M = np.linalg.inv(R)
        out.update(stokes_dofs=nds, seconds_stokes=ts, resistance=R, resistance_traction=Rtr, mobility=M)
    n = len(cfg["particles"])
    dep = np.zeros((n, 3))
    if needs_electric(cfg):
        vol, bnd, nde, te, deltas = femref.electric(cfg, mesh, order, exterior=exterior)
        dep = vol
        out.update(
            electric_dofs=nde,
            seconds_electric=te,
            dep_volume=vol,
            dep_boundary=bnd,
            cutoff_widths=deltas,
        )
    if needs_stokes(cfg):
        out["velocities"] = [M @ case_loads(cfg, c, dep) for c in cfg["cases"]]
    out["seconds_total"] = time.perf_counter() - t0
    return out


def estimate(best, neighbours):
    return np.max([np.abs(best - nb) for nb in neighbours], axis=0)


def tolist(a):
    return np.asarray(a).tolist()


def reference(cfg, orders, fine_orders, exterior=None):
    sweep = []
    for o in orders:
        sweep.append(run_one(cfg, 0, o, exterior))
        print(f"  base mesh, order {o}: {sweep[-1]['seconds_total']:.2f} s", file=sys.stderr)
    for o in fine_orders:
        sweep.append(run_one(cfg, 1, o, exterior))
        print(f"  refined mesh, order {o}: {sweep[-1]['seconds_total']:.2f} s", file=sys.stderr)
    return assemble(cfg, sweep)


def assemble(cfg, sweep):
    """The reference values (the last sweep entry: refined mesh, highest order) and their
    estimated errors: the largest difference to its two nearest neighbours in the sweep, the
    refined mesh one order lower and the base mesh at the highest order."""
    for s_ in sweep:
        if "resistance" not in s_ and "mobility" in s_:
            s_["resistance"] = np.linalg.inv(np.asarray(s_["mobility"]))
    base = [s_ for s_ in sweep if s_["refinements"] == 0]
    best = sweep[-1]
    nbrs = [sweep[-2], base[-1]]

    def est(key):
        return estimate(np.asarray(best[key]), [np.asarray(nb[key]) for nb in nbrs])

    n = len(cfg["particles"])
    res = {
        "format": FORMAT,
        "name": cfg["name"],
        "description": cfg.get("description", ""),
        "config": cfg,
        "method": {
            "code": "NGSolve " + femref.ngsolve_version(),
            "stokes": "Taylor-Hood P_k/P_{k-1}, curved (mesh.Curve(k)), forces from the variational residual",
            "electric": "H1 P_k, curved; Maxwell stress force and torque in volume form over a C2 cut-off ring",
            "reference_at": {"refinements": best["refinements"], "order": best["order"]},
            "error_estimate": "max |best - x| over its two nearest neighbours in the sweep, x in {refined mesh at order k-1, base mesh at order k_max}",
        },
        "units": {
            "resistance": "rows (F_x N/m, F_y N/m, tau N m/m) per body; columns (U_x m/s, U_y m/s, Omega rad/s) per body",
            "mobility": "inverse of resistance",
            "force": "N/m",
            "torque": "N m/m",
            "velocity": "m/s",
            "angular_velocity": "rad/s",
        },
    }
    if "mobility" in best:
        res["resistance"] = {"matrix": tolist(best["resistance"]), "error": tolist(est("resistance"))}
        res["mobility"] = {"matrix": tolist(best["mobility"]), "error": tolist(est("mobility"))}
        res["resistance_traction_crosscheck"] = tolist(best["resistance_traction"]) if "resistance_traction" in best else None
    if needs_electric(cfg):
        dv, de = np.asarray(best["dep_volume"]), est("dep_volume")
        db = np.asarray(best["dep_boundary"])
        res["dep"] = {
            "particles": [
                {
                    "force": tolist(dv[i, :2]),
                    "force_error": tolist(de[i, :2]),
                    "torque": float(dv[i, 2]),
                    "torque_error": float(de[i, 2]),
                    "force_boundary_form": tolist(db[i, :2]),
                    "torque_boundary_form": float(db[i, 2]),
                }
                for i in range(n)
            ],
            "cutoff_widths": best["cutoff_widths"],
        }
    keep = [
        "refinements",
        "order",
        "elements",
        "stokes_dofs",
        "electric_dofs",
        "seconds_mesh",
        "seconds_stokes",
        "seconds_electric",
        "seconds_total",
        "mobility",
        "dep_volume",
        "dep_boundary",
        "cutoff_widths",
        "velocities",
    ]
    res["sweep"] = [{k: (tolist(s[k]) if isinstance(s[k], np.ndarray) or isinstance(s[k], list) else s[k]) for k in keep if k in s} for s in sweep]
    if "velocities" not in best:
        return res
    vel_err = estimate(
        np.asarray(best["velocities"]), [np.asarray(nb["velocities"]) for nb in nbrs]
    )
    cases = []
    dep = np.asarray(best.get("dep_volume", np.zeros((n, 3))))
    for c_i, c in enumerate(cfg["cases"]):
        Y = np.asarray(best["velocities"][c_i])
        E = vel_err[c_i]
        L = case_loads(cfg, c, dep)
        cases.append(
            {
                "name": c["name"],
                "load": [{"force": tolist(L[3 * i : 3 * i + 2]), "torque": float(L[3 * i + 2])} for i in range(n)],
                "particles": [
                    {
                        "velocity": tolist(Y[3 * i : 3 * i + 2]),
                        "velocity_error": tolist(E[3 * i : 3 * i + 2]),
                        "angular_velocity": float(Y[3 * i + 2]),
                        "angular_velocity_error": float(E[3 * i + 2]),
                    }
                    for i in range(n)
                ],
            }
        )
    res["cases"] = cases
    return res


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("configs", nargs="+")
    ap.add_argument("--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "reference"))
    ap.add_argument("--orders", default="3,4,5,6,7")
    ap.add_argument("--fine-orders", default="5,6")
    ap.add_argument("--reestimate", action="store_true", help="the arguments are reference files: recompute their values and errors from their stored sweeps")
    a = ap.parse_args()
    if a.reestimate:
        for path in a.configs:
            old = json.load(open(path))
            sweep = old["sweep"]
            if old.get("resistance_traction_crosscheck") is not None:
                sweep[-1]["resistance_traction"] = old["resistance_traction_crosscheck"]
            if "dep" in old:
                sweep[-1]["cutoff_widths"] = old["dep"]["cutoff_widths"]
            res = assemble(old["config"], sweep)
            res["seconds"] = old["seconds"]
            with open(path + ".tmp", "w") as fh:
                json.dump(res, fh, indent=1)
            os.replace(path + ".tmp", path)
            print(f"re-estimated {path}", file=sys.stderr)
        return
    femref.SetNumThreads(1)
    orders = [int(s) for s in a.orders.split(",")]
    fine = [int(s) for s in a.fine_orders.split(",")]
    os.makedirs(a.out, exist_ok=True)
    for path in a.configs:
        with open(path) as fh:
            cfg = json.load(fh)
        print(f"{cfg['name']}:", file=sys.stderr)
        t0 = time.perf_counter()
        res = reference(cfg, orders, fine)
        res["seconds"] = time.perf_counter() - t0
        out = os.path.join(a.out, cfg["name"] + ".json")
        with open(out + ".tmp", "w") as fh:
            json.dump(res, fh, indent=1)
        os.replace(out + ".tmp", out)
        print(f"  wrote {out} ({res['seconds']:.1f} s)", file=sys.stderr)


if __name__ == "__main__":
    main()

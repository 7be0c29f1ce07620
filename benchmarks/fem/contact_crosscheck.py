"""Cross-checks of the near-contact references (reference/contact/) against exact solutions.

    nice python3 contact_crosscheck.py electric [--redo]  # -> reference/contact/crosscheck_bipolar.json
    nice python3 contact_crosscheck.py wall         # -> reference/contact/crosscheck_wall.json
    python3 contact_crosscheck.py lubrication       # -> reference/contact/lubrication.json
    python3 contact_crosscheck.py table             # markdown tables of all of them

electric: the same FEM (contact mesh, H1 P_k) with the box boundary carrying the exact
    potential of the unbounded problem (bipolar.py's series, as Dirichlet data on all four
    sides) against the series' force, for every pair of configs/contact/e_*.json.  The same
    discretisation as the box references, so the difference measures the FEM error at near
    contact; the box references themselves differ from the unbounded series by the box's
    effect (reported too: never compare those two as an accuracy check).
wall: a r = 9 µm cylinder approaching a no-slip wall at gaps GAPS cells (h = 150/256 µm) in
    a box 200 a wide and high (the other wall and the periodic images far away, as in
    validate.py), the FEM drag against Jeffrey & Onishi's exact bipolar solution
    F/(mu U) = 4 pi / (alpha - tanh alpha), cosh alpha = d/a (Q. J. Mech. Appl. Math. 34,
    1981, 129-137), d the centre's height.
lubrication: the pair resistances of reference/contact/s_*.json in the approach and shear
    modes of zero net force against Reynolds lubrication for two equal cylinders of radius a
    at gap delta, gap profile h(x) = delta + x^2 / a:
      approach (relative velocity V along the line of centres): F = (3 pi / 2) mu V (a/delta)^{3/2},
      shear (relative velocity V across it, no rotation):       F = pi mu V (a/delta)^{1/2},
    (p' = 12 mu V x / h^3, resp. the antisymmetric Couette flow with no pressure, integrated
    over the gap; the wall case of the first is Jeffrey & Onishi's limit 3 pi sqrt(2)
    (a/delta)^{3/2}).  The ratio FEM / leading term must approach 1 as delta -> 0, the
    remainder being the next-order terms (and, for shear, the logarithmic terms).
"""

import glob
import json
import math
import os
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import bipolar  # noqa: E402
import femref  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "reference", "contact")
H_CELL = 150.0 / 256.0
GAPS = (4.0, 2.0, 1.0, 0.5, 0.25, 0.1)
LEVELS = ((0, 4), (1, 4))  # (refinements, order): the second is reported, the first gives its error


def write(name, obj):
    path = os.path.join(OUT, name)
    with open(path + ".tmp", "w") as fh:
        json.dump(obj, fh, indent=1)
    os.replace(path + ".tmp", path)
    print(f"wrote {path}", file=sys.stderr)


def electric(redo=False):
    """Rows already in crosscheck_bipolar.json with their box reference are kept unless redo."""
    old = {}
    op = os.path.join(OUT, "crosscheck_bipolar.json")
    if os.path.exists(op) and not redo:
        old = {r["name"]: r for r in json.load(open(op))["rows"] if r["box_reference"] is not None}
    rows = []
    for path in sorted(glob.glob(os.path.join(HERE, "configs", "contact", "e_*.json"))):
        cfg = json.load(open(path))
        if cfg["name"] in old:
            rows.append(old[cfg["name"]])
            continue
        if any(p["shape"] != "circle" for p in cfg["particles"]):
            continue  # the series is for circles only
        p0, p1 = cfg["particles"]
        el, fl = cfg["electric"], cfg["fluid"]
        E = (-(el["right_potential"] - el["left_potential"]) / cfg["domain"]["width"], 0.0)
        P = bipolar.CylinderPair(p0["center"], p0["radius"], p0["conductivity"], p1["center"], p1["radius"], p1["conductivity"], fl["conductivity"], E, fl["relative_permittivity"])
        series = np.array([P.force_torque(0), P.force_torque(1)])
        ext = P.exterior_cf(E)
        fem = []
        t0 = time.perf_counter()
        for refs, k in LEVELS:
            mesh = femref.build_mesh(cfg, 0, k, refs)
            vol, _, _, _, _ = femref.electric(cfg, mesh, k, crosscheck=False, exterior=ext)
            fem.append(vol)
        box = None
        rp = os.path.join(OUT, cfg["name"] + ".json")
        if os.path.exists(rp):
            box = np.array([q["force"] + [q["torque"]] for q in json.load(open(rp))["dep"]["particles"]])
        fmag = np.abs(series[:, :2]).max()
        row = {
            "name": cfg["name"],
            "gap_um": float(np.hypot(*np.subtract(p1["center"], p0["center"])) - p0["radius"] - p1["radius"]),
            "series": series.tolist(),
            "fem_exterior": fem[-1].tolist(),
            "fem_exterior_levels": [{"refinements": r, "order": k, "dep": f.tolist()} for (r, k), f in zip(LEVELS, fem)],
            "fem_vs_series": float(np.abs(fem[-1][:, :2] - series[:, :2]).max() / fmag),
            "fem_error_estimate": float(np.abs(fem[-1][:, :2] - fem[0][:, :2]).max() / fmag),
            "box_reference": box.tolist() if box is not None else None,
            "box_vs_series": float(np.abs(box[:, :2] - series[:, :2]).max() / fmag) if box is not None else None,
        }
        rows.append(row)
        print(f"{cfg['name']:24s} gap {row['gap_um']:.4f} µm  |F| {fmag:.6e}  FEM(exact exterior) vs series {row['fem_vs_series']:.1e}  (FEM level difference {row['fem_error_estimate']:.1e})  box vs series {row['box_vs_series'] if box is not None else float('nan'):.2e}  {time.perf_counter() - t0:.0f} s", flush=True)
    write("crosscheck_bipolar.json", {
        "what": "DEP force on circle pairs: FEM with the exact unbounded potential on the box boundary vs the bipolar series (bipolar.py); relative differences are max over bodies and components over the largest force component",
        "levels": LEVELS,
        "rows": rows,
    })


def wall():
    a = 9.0
    L = 200 * a
    rows = []
    for g in GAPS:
        d = a + g * H_CELL
        cfg = {
            "name": "wall",
            "domain": {"width": L, "height": L},
            "fluid": {"conductivity": 1e-4, "viscosity": 1e-3, "net_flux": "free"},
            "mesh": {"kind": "contact"},
            "particles": [{"shape": "circle", "radius": a, "center": [L / 2, d], "conductivity": 1e-4}],
            "cases": [],
        }
        vals = []
        t0 = time.perf_counter()
        for refs, k in LEVELS:
            mesh = femref.build_mesh(cfg, 0, k, refs)
            R, _, _, _ = femref.stokes_resistance(cfg, mesh, k, crosscheck=False)
            vals.append(R[1, 1] / cfg["fluid"]["viscosity"])
        al = math.acosh(d / a)
        jo = 4 * math.pi / (al - math.tanh(al))
        lub = 3 * math.pi * math.sqrt(2) * (a / (d - a)) ** 1.5
        row = {"gap_cells": g, "gap_um": d - a, "fem": vals[-1], "fem_levels": vals, "fem_error_estimate": abs(vals[-1] - vals[0]) / jo, "jeffrey_onishi": jo, "fem_vs_exact": (vals[-1] - jo) / jo, "lubrication_leading": lub}
        rows.append(row)
        print(f"gap {g:5.2f} cells ({d - a:.4f} µm, delta/a {(d - a) / a:.2e}): FEM {vals[-1]:.8e}  exact {jo:.8e}  rel {row['fem_vs_exact']:+.1e}  (level diff {row['fem_error_estimate']:.1e})  leading lubrication / exact {lub / jo:.4f}  {time.perf_counter() - t0:.0f} s", flush=True)
    write("crosscheck_wall.json", {
        "what": "F_y/(mu U_y) of a r = 9 µm cylinder approaching a wall, box 200 a x 200 a, free flux: FEM (contact mesh) vs Jeffrey-Onishi exact",
        "levels": LEVELS,
        "rows": rows,
    })


def lubrication():
    rows = []
    for path in sorted(glob.glob(os.path.join(OUT, "s_*.json"))):
        ref = json.load(open(path))
        cfg = ref["config"]
        p0, p1 = cfg["particles"]
        a = p0["radius"]
        dvec = np.subtract(p1["center"], p0["center"])
        dist = float(np.hypot(*dvec))
        delta = dist - 2 * a
        e = dvec / dist
        nrm = np.array([-e[1], e[0]])
        mu = cfg["fluid"]["viscosity"]
        R = np.array(ref["resistance"]["matrix"]) / mu
        Re = np.array(ref["resistance"]["error"]) / mu

        def mode(v):
            # body 0 moves -v/2, body 1 +v/2 (unit relative velocity v, no rotation): the load
            # on body 1 along v (R maps velocities to the loads that drive them), and its error
            U = np.concatenate([-v / 2, [0.0], v / 2, [0.0]])
            w = np.concatenate([np.zeros(3), v, [0.0]])
            return float(w @ R @ U), float(np.abs(w) @ Re @ np.abs(U))

        (app, app_e), (sh, sh_e) = mode(e), mode(nrm)
        app_l = 1.5 * math.pi * (a / delta) ** 1.5
        sh_l = math.pi * (a / delta) ** 0.5
        row = {
            "name": ref["name"], "gap_um": delta, "delta_over_a": delta / a,
            "approach": app, "approach_error": app_e, "approach_leading": app_l, "approach_ratio": app / app_l,
            "shear": sh, "shear_error": sh_e, "shear_leading": sh_l, "shear_ratio": sh / sh_l,
        }
        rows.append(row)
    rows.sort(key=lambda r: (r["name"].split("_")[1], -r["gap_um"]))
    print("name                 delta/a    approach F/(mu V)   err      / leading    shear F/(mu V)   err     / leading")
    for r in rows:
        print(f"{r['name']:18s} {r['delta_over_a']:.3e}  {r['approach']:15.8e} {r['approach_error']:.1e}  {r['approach_ratio']:.5f}   {r['shear']:13.7e} {r['shear_error']:.1e}  {r['shear_ratio']:.5f}")
    write("lubrication.json", {
        "what": "pair resistance per unit relative velocity (nondimensional F/(mu V), force on the body moving with +V/2), approach and shear modes of zero net force, without rotation, from reference/contact/s_*.json, against Reynolds lubrication's leading terms",
        "rows": rows,
    })


def table():
    xe = {r["name"]: r for r in json.load(open(os.path.join(OUT, "crosscheck_bipolar.json")))["rows"]}
    print("| reference | gap (cells) | F on body 1 along the line of centres (N/m) | est. error (rel.) | boundary form (rel.) | FEM, exact exterior, vs series | box vs unbounded series |")
    print("|---|---|---|---|---|---|---|")
    refs = [json.load(open(p)) for p in glob.glob(os.path.join(OUT, "e_*.json"))]

    def gap(r):
        p0, p1 = r["config"]["particles"]
        d = np.subtract(p1["center"], p0["center"])
        if p0["shape"] == "circle":
            return float(np.hypot(*d) - p0["radius"] - p1["radius"])
        return float(np.hypot(*d) - 2 * p0["semi_axes"][0 if abs(d[0]) > abs(d[1]) else 1])  # axis-aligned ellipses

    refs.sort(key=lambda r: (r["config"]["particles"][0].get("radius") != 9.0, r["name"].startswith("e_ell"), r["name"].split("_g")[0], -gap(r)))
    for r in refs:
        ps = r["config"]["particles"]
        e = np.subtract(ps[1]["center"], ps[0]["center"])
        e = e / np.hypot(*e)
        d = r["dep"]["particles"]
        fmag = max(abs(v) for q in d for v in q["force"])
        err = max(abs(v) for q in d for v in q["force_error"]) / fmag
        bnd = max(abs(a - b) for q in d for a, b in zip(q["force"], q["force_boundary_form"])) / fmag
        x = xe.get(r["name"])
        xs = f"{x['fem_vs_series']:.1e}" if x else "–"
        xb = f"{x['box_vs_series']:.2e}" if x and x["box_vs_series"] is not None else "–"
        print(f"| `{r['name']}` | {gap(r) / H_CELL:.4g} | {float(np.dot(d[1]['force'], e)):+.9e} | {err:.1e} | {bnd:.1e} | {xs} | {xb} |")
    print()
    lub = json.load(open(os.path.join(OUT, "lubrication.json")))["rows"]
    print("Pair resistances per unit relative velocity (`lubrication.json`):")
    print()
    print("| reference | δ/a | approach F/(μV) | est. error (rel.) | / (3π/2)(a/δ)^{3/2} | shear F/(μV) | est. error (rel.) | / π(a/δ)^{1/2} |")
    print("|---|---|---|---|---|---|---|---|")
    for r in lub:
        print(f"| `{r['name']}` | {r['delta_over_a']:.4e} | {r['approach']:.9e} | {r['approach_error'] / r['approach']:.1e} | {r['approach_ratio']:.5f} | {r['shear']:.9e} | {r['shear_error'] / r['shear']:.1e} | {r['shear_ratio']:.5f} |")
    wp = os.path.join(OUT, "crosscheck_wall.json")
    if os.path.exists(wp):
        print()
        print("Cylinder approaching a wall, box 200 a (`crosscheck_wall.json`):")
        print()
        print("| gap (cells) | δ/a | FEM F/(μU) | Jeffrey–Onishi | FEM vs exact | FEM level difference | 3π√2 (a/δ)^{3/2} / exact |")
        print("|---|---|---|---|---|---|---|")
        for r in json.load(open(wp))["rows"]:
            print(f"| {r['gap_cells']:g} | {r['gap_um'] / 9.0:.4e} | {r['fem']:.9e} | {r['jeffrey_onishi']:.9e} | {r['fem_vs_exact']:+.1e} | {r['fem_error_estimate']:.1e} | {r['lubrication_leading'] / r['jeffrey_onishi']:.5f} |")


if __name__ == "__main__":
    femref.SetNumThreads(1)
    if sys.argv[1] == "electric":
        electric("--redo" in sys.argv[2:])
    else:
        {"wall": wall, "lubrication": lubrication, "table": table}[sys.argv[1]]()

"""The estimated error of every reference, in issue 14's measures.

    python3 errtable.py reference/*.json reference/acceptance/*.json

Per reference: the largest estimated error of the DEP force (relative, per particle), of the
velocities (translation: over the largest speed; rotation: over speed / largest semi-axis;
lone bodies: the driven component, relative) and of the nondimensional mobility D M D
(D = diag(1, 1, L) per body; relative to its largest entry per column).
"""

import json
import sys

import numpy as np


def row(r):
    cfg = r["config"]
    L = max(max(p["semi_axes"]) if p["shape"] == "ellipse" else p["radius"] for p in cfg["particles"]) * 1e-6
    D = np.diag(sum(([1.0, 1.0, L] for _ in cfg["particles"]), []))
    mob = float("nan")  # electric-only references (reference/contact/e_*) have no mobility
    if "mobility" in r:
        M, E = D @ np.array(r["mobility"]["matrix"]) @ D, D @ np.array(r["mobility"]["error"]) @ D
        mob = float(np.max(E.max(0) / np.abs(M).max(0)))
    force = max((np.hypot(*p["force_error"]) / np.hypot(*p["force"]) for p in r.get("dep", {}).get("particles", [])), default=float("nan"))
    vel = 0.0
    for c in r.get("cases", []):
        ps = c["particles"]
        vmax = max(np.hypot(*q["velocity"]) for q in ps)
        if c["name"] in ("dep", "approach", "shear"):  # pair cases: issue 14's pair measures
            e = max(max(np.hypot(*q["velocity_error"]) for q in ps) / vmax, max(q["angular_velocity_error"] for q in ps) / (vmax / L))
        elif c["name"] == "torque":
            e = ps[0]["angular_velocity_error"] / abs(ps[0]["angular_velocity"])
        else:
            k = 0 if c["name"] == "force_x" else 1
            e = ps[0]["velocity_error"][k] / abs(ps[0]["velocity"][k])
        vel = max(vel, e)
    return mob, force, vel


def main():
    print("| reference | mobility | DEP force | velocities |")
    print("|---|---|---|---|")
    worst = [0.0, 0.0, 0.0]
    for path in sys.argv[1:]:
        r = json.load(open(path))
        m, f, v = row(r)
        worst = [max(a, b) if b == b else a for a, b in zip(worst, (m, f, v))]
        print(f"| `{r['name']}` | {m:.1e} | {f:.1e} | {v:.1e} |".replace("nan", "–"))
    print(f"| largest | {worst[0]:.1e} | {worst[1]:.1e} | {worst[2]:.1e} |")


if __name__ == "__main__":
    main()

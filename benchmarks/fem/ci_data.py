"""Write tests/data/fem_reference.json: a few FEM reference velocities for the Rust test
tests/fem_reference.rs (which needs no Python).

    python3 ci_data.py [--out ../../tests/data/fem_reference.json]

Each case holds the depsim scene (from scenes.py, with `{nx}` and `{ny}` in place of the cell
counts), the reference velocities and angular velocities, their estimated FEM error, the
largest semi-axis, and the kind of error measure (a DEP-driven pair, or the driven component
of a lone body); a DEP-driven pair also its reference DEP forces and torques (`dep`: per body
`force`, `torque`, the largest semi-axes, and the largest estimated relative force error).  The bounds are issue 14's targets at 256² and 512² (for a lone body the
second-order path to its 1e-4 at 1024²).
"""

import argparse
import json
import math
import os

import scenes

HERE = os.path.dirname(os.path.abspath(__file__))
CASES = [
    ("reference/lone_circle.json", ["force_x", "force_y", "torque"]),
    ("reference/acceptance/lone_ellipse_30.json", ["force_x", "force_y", "torque"]),
    ("reference/pair_2c.json", ["dep"]),
    ("reference/ellipse_pair.json", ["dep"]),
    ("reference/acceptance/acc03_circles1_t60_d3.50_s100-100.json", ["dep"]),
    ("reference/acceptance/acc16_ellipses_t60_d2.80_s100-100_o30-0.json", ["dep"]),
    # the hardest of the set today: the smallest gap along the field, and tips face to face
    ("reference/acceptance/acc06_circles2_t0_d2.30_s100-0.01.json", ["dep"]),
    ("reference/acceptance/acc14_ellipses_t30_d3.50_s100-0.1_o30-30.json", ["dep"]),
]
TARGETS = {
    "256": {"translation": 5e-3, "rotation": 1e-2, "lone": 1.6e-3},
    "512": {"translation": 1e-3, "rotation": 2e-3, "lone": 4e-4},
}


def largest_semi_axis(cfg):
    return max(max(p["semi_axes"]) if p["shape"] == "ellipse" else p["radius"] for p in cfg["particles"]) * 1e-6


def semi_axis(p):
    return (max(p["semi_axes"]) if p["shape"] == "ellipse" else p["radius"]) * 1e-6


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(HERE, "..", "..", "tests", "data", "fem_reference.json"))
    a = ap.parse_args()
    out = {
        "source": "benchmarks/fem: body-fitted curved Taylor-Hood FEM (NGSolve), see benchmarks/fem/README.md",
        "metrics": "pair: max_k |U_k - U_ref,k| / max_k |U_ref,k| and max_k |Omega_k - Omega_ref,k| / (max_k |U_ref,k| / L); lone: relative error of the driven component",
        "targets": TARGETS,
        "cases": [],
    }
    for path, names in CASES:
        ref = json.load(open(os.path.join(HERE, path)))
        cfg = ref["config"]
        for name in names:
            ci = [c["name"] for c in cfg["cases"]].index(name)
            text = scenes.scene_text(cfg, cfg["cases"][ci], 256)
            text = text.replace("cells = [256, 256]", "cells = [{nx}, {ny}]").replace("at 256 x 256", "at {nx} x {ny}")
            assert "{nx}" in text
            rc = ref["cases"][ci]
            err = max(max(max(p["velocity_error"]), p["angular_velocity_error"]) for p in rc["particles"])
            out["cases"].append(
                {
                    "name": f"{ref['name']}/{name}",
                    "kind": "pair" if name == "dep" else name,
                    "aspect": cfg["domain"]["height"] / cfg["domain"]["width"],
                    "largest_semi_axis": largest_semi_axis(cfg),
                    "reference_error": err,
                    "particles": [{"velocity": p["velocity"], "angular_velocity": p["angular_velocity"]} for p in rc["particles"]],
                    "scene": text,
                }
            )
            if name == "dep":
                # the DEP force and torque (volume-form Maxwell stress) for tests/fem_reference.rs
                dep = ref["dep"]["particles"]
                out["cases"][-1]["dep"] = {
                    "semi_axes": [semi_axis(p) for p in cfg["particles"]],
                    "reference_error": max(max(p["force_error"]) / math.hypot(*p["force"]) for p in dep),
                    "particles": [{"force": p["force"], "torque": p["torque"]} for p in dep],
                }
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    with open(a.out, "w") as fh:
        json.dump(out, fh, indent=1)
    print(f"wrote {a.out}: {len(out['cases'])} cases")


if __name__ == "__main__":
    main()

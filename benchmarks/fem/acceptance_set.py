"""Write the configurations of issue 14's acceptance set to configs/acceptance/.

    python3 acceptance_set.py            # writes the files, prints the table and the coverage

The set: pairs of circles (radius ratio 1: 9 and 9 µm; ratio 2: 9 and 4.5 µm) and of 2:1
ellipses (9 x 4.5 µm), centred on the box centre; line-of-centre angles 0, 30, 45, 60, 90
degrees; ellipse orientations 0, 30, 90 degrees; particle/fluid conductivity ratios 1e-2,
1e-1, 10, 1e2 in similar and dissimilar pairs; centre distances from 2.2 to 3.5 mean radii
(mean radius of a pair: the mean of its semi-axes, (r1 + r2)/2 for circles, (a + b)/2 for
ellipses), surface gaps of at least 3 cells at 256^2 (h = 150/256 µm) and at least 4 cells
from the walls.  Not the full product: every value of every parameter occurs at least once
(checked below).  Plus lone bodies (a circle, a 2:1 ellipse at 0 and 30 degrees) driven by a
force along x, along y and a torque.  Stokes, free net flux, the 150 µm box.
"""

import itertools
import json
import math
import os

import femref

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "configs", "acceptance")
SIGMA_F = 1e-4
BOX = 150.0
H256 = BOX / 256

BASE = {
    "domain": {"width": BOX, "height": BOX},
    "electric": {"left_potential": -0.5, "right_potential": 0.5},
    "fluid": {"conductivity": SIGMA_F, "relative_permittivity": 80.0, "viscosity": 1e-3, "net_flux": "free"},
}

# (kind, line angle deg, distance / mean radius, sigma ratios, ellipse orientations deg)
PAIRS = [
    ("circles1", 0, 2.2, (1e-2, 1e-2), None),
    ("circles1", 30, 2.6, (10, 10), None),
    ("circles1", 45, 3.0, (1e-1, 1e2), None),
    ("circles1", 60, 3.5, (1e2, 1e2), None),
    ("circles1", 90, 2.4, (1e-2, 10), None),
    ("circles1", 90, 3.5, (1e-1, 1e-1), None),
    ("circles2", 0, 2.3, (1e2, 1e-2), None),
    ("circles2", 30, 3.5, (1e-1, 1e-1), None),
    ("circles2", 45, 2.6, (10, 1e-1), None),
    ("circles2", 60, 3.0, (1e-2, 1e-2), None),
    ("circles2", 90, 2.8, (1e2, 10), None),
    ("circles2", 45, 22.0 / 6.75, (1e-1, 1e-1), None),  # case 2c's geometry
    ("ellipses", 0, 2.2, (1e-2, 1e-2), (90, 90)),
    ("ellipses", 0, 3.2, (10, 10), (0, 0)),
    ("ellipses", 30, 3.5, (1e2, 1e-1), (30, 30)),
    ("ellipses", 45, 2.6, (1e-1, 10), (0, 90)),
    ("ellipses", 60, 2.8, (1e2, 1e2), (30, 0)),
    ("ellipses", 90, 2.2, (1e-2, 1e2), (0, 0)),
    ("ellipses", 90, 3.0, (1e-1, 1e-2), (90, 30)),
    ("ellipses", 45, 21.25 / 6.75, (10, 1e-1), (30, 30)),  # the ellipse pair
    ("ellipses", 30, 2.5, (10, 1e-2), (90, 0)),
    ("ellipses", 60, 3.3, (1e-2, 1e-1), (90, 90)),
]

LONE = [
    ("lone_circle", {"shape": "circle", "radius": 9.0}),
    ("lone_ellipse_0", {"shape": "ellipse", "semi_axes": [9.0, 4.5], "angle": 0.0}),
    ("lone_ellipse_30", {"shape": "ellipse", "semi_axes": [9.0, 4.5], "angle": 30.0}),
]


def fmt_ratio(r):
    return f"{r:g}".replace("+", "")


def pair_config(idx, kind, theta, dist, ratios, orient):
    if kind == "circles1":
        shapes = [{"shape": "circle", "radius": 9.0}, {"shape": "circle", "radius": 9.0}]
        rbar = 9.0
    elif kind == "circles2":
        shapes = [{"shape": "circle", "radius": 9.0}, {"shape": "circle", "radius": 4.5}]
        rbar = 6.75
    else:
        shapes = [
            {"shape": "ellipse", "semi_axes": [9.0, 4.5], "angle": float(orient[0])},
            {"shape": "ellipse", "semi_axes": [9.0, 4.5], "angle": float(orient[1])},
        ]
        rbar = 6.75
    d = dist * rbar
    t = math.radians(theta)
    c = BOX / 2
    centres = [[c - d / 2 * math.cos(t), c - d / 2 * math.sin(t)], [c + d / 2 * math.cos(t), c + d / 2 * math.sin(t)]]
    parts = []
    for s, cen, r in zip(shapes, centres, ratios):
        p = dict(s)
        p.setdefault("angle", 0.0)
        p["center"] = cen
        p["conductivity"] = SIGMA_F * r
        parts.append(p)
    o = f"_o{orient[0]}-{orient[1]}" if orient else ""
    name = f"acc{idx:02d}_{kind}_t{theta}_d{dist:.2f}_s{fmt_ratio(ratios[0])}-{fmt_ratio(ratios[1])}{o}"
    desc = (
        f"acceptance set: {kind}, line of centres at {theta} deg, d = {d:.4f} µm = {dist:.4f} mean radii, "
        f"sigma/sigma_f = {ratios[0]:g}, {ratios[1]:g}" + (f", orientations {orient[0]}, {orient[1]} deg" if orient else "")
    )
    return dict(BASE, name=name, description=desc, particles=parts, cases=[{"name": "dep", "dep": True}])


def lone_config(name, shape):
    p = dict(shape)
    p.setdefault("angle", 0.0)
    p["center"] = [BOX / 2, BOX / 2]
    p["conductivity"] = SIGMA_F
    b = min(p["semi_axes"]) if p["shape"] == "ellipse" else p["radius"]
    F = 1e-8
    cases = [
        {"name": "force_x", "external": [{"force": [F, 0.0], "torque": 0.0}]},
        {"name": "force_y", "external": [{"force": [0.0, F], "torque": 0.0}]},
        {"name": "torque", "external": [{"force": [0.0, 0.0], "torque": F * b * 1e-6}]},
    ]
    desc = f"acceptance set: lone {p['shape']} at the box centre driven by an external force along x, along y, and a torque; sigma = fluid's (no DEP)"
    return dict(BASE, name=name, description=desc, particles=[p], cases=cases)


def wall_clearance(cfg):
    cl = math.inf
    for p in cfg["particles"]:
        x, y = femref.boundary_points(p, 2000)
        cl = min(cl, x.min(), y.min(), BOX - x.max(), BOX - y.max())
    return cl


def pair_gap(cfg):
    import numpy as np

    (px, py), (qx, qy) = (femref.boundary_points(p, 4000) for p in cfg["particles"])
    return float(np.sqrt((px[:, None] - qx[None, :]) ** 2 + (py[:, None] - qy[None, :]) ** 2).min())


def main():
    os.makedirs(OUT, exist_ok=True)
    cfgs = [pair_config(i, *p) for i, p in enumerate(PAIRS)] + [lone_config(*l) for l in LONE]
    print(f"{'name':58} {'gap µm':>7} {'cells':>6} {'wall cells':>10}")
    for cfg in cfgs:
        if len(cfg["particles"]) == 2:
            g = pair_gap(cfg)
            assert g >= 3 * H256, f"{cfg['name']}: gap {g} µm below 3 cells at 256^2"
        else:
            g = math.nan
        w = wall_clearance(cfg)
        assert w >= 4 * H256
        print(f"{cfg['name']:58} {g:7.3f} {g / H256:6.2f} {w / H256:10.1f}")
        with open(os.path.join(OUT, cfg["name"] + ".json"), "w") as fh:
            json.dump(cfg, fh, indent=1)
    # coverage: every value of every parameter at least once
    kinds = {p[0] for p in PAIRS}
    thetas = {p[1] for p in PAIRS}
    orients = set(itertools.chain.from_iterable(p[4] for p in PAIRS if p[4]))
    ratios = set(itertools.chain.from_iterable(p[3] for p in PAIRS))
    similar = [p for p in PAIRS if p[3][0] == p[3][1]]
    dissimilar = [p for p in PAIRS if p[3][0] != p[3][1]]
    dists = [p[2] for p in PAIRS]
    assert kinds == {"circles1", "circles2", "ellipses"}
    assert thetas == {0, 30, 45, 60, 90}
    assert orients == {0, 30, 90}
    assert ratios == {1e-2, 1e-1, 10, 1e2}
    assert min(dists) >= 2.2 and max(dists) <= 3.5
    for r in (1e-2, 1e-1, 10, 1e2):
        assert any(r in p[3] for p in similar) and any(r in p[3] for p in dissimilar), r
    print(
        f"{len(PAIRS)} pairs ({len(similar)} similar, {len(dissimilar)} dissimilar), distances {min(dists)} to {max(dists)} mean radii; "
        f"{len(LONE)} lone bodies; every angle, orientation and ratio covered, each ratio in a similar and a dissimilar pair"
    )


if __name__ == "__main__":
    main()

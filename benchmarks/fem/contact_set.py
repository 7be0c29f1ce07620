"""Write the near-contact configurations (configs/contact/) for issue 18's references.

    python3 contact_set.py            # -> configs/contact/*.json, prints the table

A pair of r = 9 µm circles about the centre of the 150 µm box (the box, fluid and electrodes
of configs/pair_2c.json), surface gaps g h for g in GAPS cells of a 256² grid
(h = 150/256 µm = 0.586 µm), the line of centres along the field (x, parallel to the walls)
or across it (y).

- Electric (e_*): particle conductivities 1e-6, 1e-5, 1e-3 and 1e-1 S/m in a 1e-4 S/m fluid
  (σ ratios 1e-2, 1e-1, 10 and 1e3); the DEP force and torque only ("solve": ["electric"]).
- Stokes (s_*): particles of the fluid's conductivity, free net flux; the 6 x 6 resistance
  and mobility, and the velocities under equal and opposite forces along and across the line
  of centres (the approach and shear modes of zero net force).

2:1 ellipses (e_ell_*): semi-axes 9 and 4.5 µm, major axes along x, tip to tip (along) or
side by side (across), σ ratios 1e-2, 10, 1e3, the same gaps.
And issue 18's r = 4.5 µm pair with a 1 µm gap (e_*_r4p5_gap1um), electric, every σ ratio.
All use the near-contact mesh ("mesh": {"kind": "contact"}, contact_mesh.py).
"""

import json
import os

H_CELL = 150.0 / 256.0
GAPS = (4.0, 2.0, 1.0, 0.5, 0.25, 0.1)
RADIUS = 9.0
RATIOS = (("0p01", 1e-6), ("0p1", 1e-5), ("10", 1e-3), ("1000", 1e-1))  # sigma_p / sigma_f, sigma_p
ELLIPSE_RATIOS = (("0p01", 1e-6), ("10", 1e-3), ("1000", 1e-1))
FLUID = {"conductivity": 1e-4, "relative_permittivity": 80.0, "viscosity": 1e-3, "net_flux": "free"}


def tag(g):
    return f"{g:g}".replace(".", "p")


def pair(gap_cells, axis, sigma, radius=RADIUS):
    d = 2 * radius + gap_cells * H_CELL
    c = 75.0
    if axis == "along":
        centres = ([c - d / 2, c], [c + d / 2, c])
    else:
        centres = ([c, c - d / 2], [c, c + d / 2])
    return [{"shape": "circle", "radius": radius, "center": list(x), "angle": 0.0, "conductivity": sigma} for x in centres]


def ellipse_pair(gap_cells, axis, sigma):
    """Semi-axes (9, 4.5) µm, major axes along x: tip to tip (along) or side by side (across)."""
    a, b = 9.0, 4.5
    d = 2 * (a if axis == "along" else b) + gap_cells * H_CELL
    c = 75.0
    centres = ([c - d / 2, c], [c + d / 2, c]) if axis == "along" else ([c, c - d / 2], [c, c + d / 2])
    return [{"shape": "ellipse", "semi_axes": [a, b], "center": list(x), "angle": 0.0, "conductivity": sigma} for x in centres]


BASE = {
    "domain": {"width": 150.0, "height": 150.0},
    "electric": {"left_potential": -0.5, "right_potential": 0.5},
    "fluid": FLUID,
    "mesh": {"kind": "contact"},
}


def electric_config(name, what, particles):
    return dict(BASE, name=name, description=f"{what}: DEP force", solve=["electric"], particles=particles, cases=[{"name": "dep", "dep": True}])


def gap_words(g):
    return f"gap {g:g} cells of 256² ({g * H_CELL:.6g} µm)"


def configs():
    out = []
    for axis in ("along", "across"):
        for ratio, sig in RATIOS:
            for g in GAPS:
                what = f"r = 9 µm circle pair, {gap_words(g)}, line of centres {axis} the field, sigma ratio {sig / 1e-4:g}"
                out.append(electric_config(f"e_{axis}_s{ratio}_g{tag(g)}", what, pair(g, axis, sig)))
    for axis in ("along", "across"):
        for ratio, sig in RATIOS:
            g = 1.0 / H_CELL  # issue 18's case: r = 4.5 µm, a 1 µm gap
            what = f"r = 4.5 µm circle pair, gap 1 µm ({g:.6g} cells of 256²), line of centres {axis} the field, sigma ratio {sig / 1e-4:g}"
            out.append(electric_config(f"e_{axis}_s{ratio}_r4p5_gap1um", what, pair(g, axis, sig, 4.5)))
    for axis in ("along", "across"):
        for ratio, sig in ELLIPSE_RATIOS:
            for g in GAPS:
                what = f"2:1 ellipse pair (semi-axes 9, 4.5 µm, major axes along x), {gap_words(g)}, line of centres {axis} the field, sigma ratio {sig / 1e-4:g}"
                out.append(electric_config(f"e_ell_{axis}_s{ratio}_g{tag(g)}", what, ellipse_pair(g, axis, sig)))
    f = 1e-8
    for axis in ("along", "across"):
        e = (1.0, 0.0) if axis == "along" else (0.0, 1.0)
        n = (-e[1], e[0])
        for g in GAPS:

            def opposite(v):  # equal and opposite forces along v: zero net force
                return {"external": [{"force": [f * v[0], f * v[1]], "torque": 0.0}, {"force": [-f * v[0], -f * v[1]], "torque": 0.0}]}

            out.append(
                dict(
                    BASE,
                    name=f"s_{axis}_g{tag(g)}",
                    description=f"r = 9 µm circle pair, {gap_words(g)}, line of centres {axis} x (the walls), Stokes",
                    solve=["stokes"],
                    particles=pair(g, axis, FLUID["conductivity"]),
                    cases=[dict(name="approach", **opposite(e)), dict(name="shear", **opposite(n))],
                )
            )
    return out


def main():
    d = os.path.join(os.path.dirname(os.path.abspath(__file__)), "configs", "contact")
    os.makedirs(d, exist_ok=True)
    for c in configs():
        with open(os.path.join(d, c["name"] + ".json"), "w") as fh:
            json.dump(c, fh, indent=1)
        print(c["name"], c["description"])


if __name__ == "__main__":
    main()

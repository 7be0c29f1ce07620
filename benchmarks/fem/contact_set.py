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

All use the near-contact mesh ("mesh": {"kind": "contact"}, contact_mesh.py).
"""

import json
import os

H_CELL = 150.0 / 256.0
GAPS = (4.0, 2.0, 1.0, 0.5, 0.25, 0.1)
RADIUS = 9.0
RATIOS = (("0p01", 1e-6), ("0p1", 1e-5), ("10", 1e-3), ("1000", 1e-1))  # sigma_p / sigma_f, sigma_p
FLUID = {"conductivity": 1e-4, "relative_permittivity": 80.0, "viscosity": 1e-3, "net_flux": "free"}


def tag(g):
    return f"{g:g}".replace(".", "p")


def pair(gap_cells, axis, sigma):
    d = 2 * RADIUS + gap_cells * H_CELL
    c = 75.0
    if axis == "along":
        centres = ([c - d / 2, c], [c + d / 2, c])
    else:
        centres = ([c, c - d / 2], [c, c + d / 2])
    return [{"shape": "circle", "radius": RADIUS, "center": list(x), "angle": 0.0, "conductivity": sigma} for x in centres]


def configs():
    out = []
    base = {
        "domain": {"width": 150.0, "height": 150.0},
        "electric": {"left_potential": -0.5, "right_potential": 0.5},
        "fluid": FLUID,
        "mesh": {"kind": "contact"},
    }
    for axis in ("along", "across"):
        for ratio, sig in RATIOS:
            for g in GAPS:
                out.append(
                    dict(
                        base,
                        name=f"e_{axis}_s{ratio}_g{tag(g)}",
                        description=f"r = 9 µm circle pair, gap {g:g} cells of 256² ({g * H_CELL:.6g} µm), line of centres {axis} the field, sigma ratio {sig / 1e-4:g}: DEP force",
                        solve=["electric"],
                        particles=pair(g, axis, sig),
                        cases=[{"name": "dep", "dep": True}],
                    )
                )
    for axis in ("along", "across"):
        for g in GAPS:
            e = (1.0, 0.0) if axis == "along" else (0.0, 1.0)
            n = (-e[1], e[0])
            f = 1e-8
            out.append(
                dict(
                    base,
                    name=f"s_{axis}_g{tag(g)}",
                    description=f"r = 9 µm circle pair, gap {g:g} cells of 256² ({g * H_CELL:.6g} µm), line of centres {axis} x (the walls), Stokes",
                    solve=["stokes"],
                    particles=pair(g, axis, FLUID["conductivity"]),
                    cases=[
                        {"name": "approach", "external": [{"force": [f * e[0], f * e[1]], "torque": 0.0}, {"force": [-f * e[0], -f * e[1]], "torque": 0.0}]},
                        {"name": "shear", "external": [{"force": [f * n[0], f * n[1]], "torque": 0.0}, {"force": [-f * n[0], -f * n[1]], "torque": 0.0}]},
                    ],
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

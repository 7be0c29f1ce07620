"""Write the depsim scene (TOML) of every case of a configuration, at given grids.

    python3 scenes.py configs/pair_2c.json [...] --cells 256,512 [--out scenes/]
    python3 scenes.py reference/pair_2c.json --cells 256          (a reference works too)

One scene per (configuration, case, grid): scenes/NAME/CASE_NX.toml.  The geometry and
material values are written with full precision (Python repr), so depsim and the FEM
reference solve the same problem.  The scenes hold the Stokes model, the configuration's
net flux, and the repulsion switched off (strength 0: it is not part of the reference).
A case with "dep": false gets the particles' conductivity replaced by the fluid's, so that
the DEP force vanishes; its loads are the case's external force and torque.
"""

import argparse
import json
import os


def toml_number(v):
    return repr(float(v))


def cells_for(cfg, nx):
    W, H = cfg["domain"]["width"], cfg["domain"]["height"]
    ny = nx * H / W
    if abs(ny - round(ny)) > 1e-9:
        raise ValueError(f"{cfg['name']}: {nx} cells across {W} µm do not give square cells over {H} µm")
    return nx, int(round(ny))


def scene_text(cfg, case, nx):
    d, el, fl = cfg["domain"], cfg.get("electric", {}), cfg["fluid"]
    nx, ny = cells_for(cfg, nx)
    dep = case.get("dep", False)
    ext = case.get("external", [])
    lines = [
        f"# {cfg['name']} / {case['name']} at {nx} x {ny}: written by benchmarks/fem/scenes.py",
        f"# {cfg.get('description', '')}",
        "[domain]",
        f"width = {toml_number(d['width'])}",
        f"height = {toml_number(d['height'])}",
        f"cells = [{nx}, {ny}]",
        "",
        "[electric]",
        f"left_potential = {toml_number(el.get('left_potential', -0.5))}",
        f"right_potential = {toml_number(el.get('right_potential', 0.5))}",
        "",
        "[fluid]",
        f"conductivity = {toml_number(fl['conductivity'])}",
        f"relative_permittivity = {toml_number(fl.get('relative_permittivity', 80.0))}",
        f"viscosity = {toml_number(fl['viscosity'])}",
        'model = "stokes"',
        f"net_flux = \"{fl.get('net_flux', 'free')}\"",
        "",
        "[repulsion]",
        "strength = 0.0",
        "",
    ]
    for i, p in enumerate(cfg["particles"]):
        lines.append("[[particles]]")
        lines.append(f"shape = \"{p['shape']}\"")
        if p["shape"] == "circle":
            lines.append(f"radius = {toml_number(p['radius'])}")
        else:
            lines.append(f"semi_axes = [{toml_number(p['semi_axes'][0])}, {toml_number(p['semi_axes'][1])}]")
        lines.append(f"angle = {toml_number(p.get('angle', 0.0))}")
        lines.append(f"center = [{toml_number(p['center'][0])}, {toml_number(p['center'][1])}]")
        sigma = p["conductivity"] if dep else fl["conductivity"]
        lines.append(f"conductivity = {toml_number(sigma)}")
        if i < len(ext):
            f = ext[i]["force"]
            lines.append(f"external_force = [{toml_number(f[0])}, {toml_number(f[1])}]")
            lines.append(f"external_torque = {toml_number(ext[i]['torque'])}")
        lines.append("")
    return "\n".join(lines)


def load_config(path):
    with open(path) as fh:
        data = json.load(fh)
    return data["config"] if "config" in data else data


def write_scenes(cfg, cells, out):
    paths = []
    d = os.path.join(out, cfg["name"])
    os.makedirs(d, exist_ok=True)
    for case in cfg["cases"]:
        if not case.get("dep", False) and any(p["conductivity"] != cfg["fluid"]["conductivity"] for p in cfg["particles"]):
            raise ValueError(f"{cfg['name']}/{case['name']}: a case without DEP needs particles of the fluid's conductivity")
        for nx in cells:
            path = os.path.join(d, f"{case['name']}_{nx}.toml")
            with open(path, "w") as fh:
                fh.write(scene_text(cfg, case, nx))
            paths.append(path)
    return paths


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("configs", nargs="+")
    ap.add_argument("--cells", default="256,384,512,1024")
    ap.add_argument("--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "scenes"))
    a = ap.parse_args()
    cells = [int(s) for s in a.cells.split(",")]
    for path in a.configs:
        for p in write_scenes(load_config(path), cells, a.out):
            print(p)


if __name__ == "__main__":
    main()

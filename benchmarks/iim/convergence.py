"""Convergence of the rigid-body mobilities against the body-fitted FEM references.

    python3 benchmarks/iim/convergence.py [--fem-dir benchmarks/fem]
        [--references lone_circle,pair_2c,ellipse_pair] [--cells 128,192,256,384,512,768,1024]
        [--methods interface,multiblob] [--out docs/figures/iim_convergence.md]

Runs `examples/iim_mobility.rs` (built by `cargo build --release --examples`) on each reference
configuration: the 3N x 3N mobility matrix, one unit load at a time, constraint tolerance 1e-10.
Per grid it reports the largest translation and rotation error over the loads (each relative
to that load's largest response; rotations times the largest semi-axis), the observed order
against the previous grid, the constraint iterations per load and the seconds for all loads.
"""

import argparse
import json
import math
import os
import subprocess


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.abspath(os.path.join(here, "..", ".."))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fem-dir", default=os.path.join(root, "benchmarks", "fem"))
    ap.add_argument("--references", default="lone_circle,pair_2c,ellipse_pair")
    ap.add_argument("--cells", default="128,192,256,384,512,768,1024")
    ap.add_argument("--methods", default="interface,multiblob")
    ap.add_argument("--out", default=os.path.join(root, "docs", "figures", "iim_convergence.md"))
    a = ap.parse_args()
    exe = os.path.join(root, "target", "release", "examples", "iim_mobility")
    lines = ["| reference | coupling | grid | translation | order | rotation | order | iterations per load | s (all loads) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for name in a.references.split(","):
        path = os.path.join(a.fem_dir, "reference", name + ".json")
        for method in a.methods.split(","):
            out = subprocess.run(["nice", exe, path, method] + a.cells.split(","), check=True,
                                 capture_output=True, text=True).stdout
            prev = None
            for row in (json.loads(l) for l in out.splitlines() if l.startswith("{")):
                t = max(c[0] for c in row["columns"])
                r = max(c[1] for c in row["columns"])
                order = lambda p, v: f"{math.log(p[0] / v) / math.log(row['cells'] / p[1]):.2f}" if p and p[0] > 0 and v > 0 else ""
                ot = order(prev and (prev[0], prev[2]), t)
                orr = order(prev and (prev[1], prev[2]), r)
                its = "/".join(str(i) for i in row["iterations"])
                lines.append(f"| {name} | {method} | {row['cells']}² | {t:.2e} | {ot} | {r:.2e} | {orr} | {its} | {row['seconds']:.2f} |")
                print(lines[-1], flush=True)
                prev = (t, r, row["cells"])
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out, "w") as fh:
        fh.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()

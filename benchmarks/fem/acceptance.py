"""Run depsim on issue 14's acceptance set and print the error table against the FEM.

    python3 acceptance.py --cells 256,512,1024 [--depsim ../../target/release/depsim]
                          [--references reference/acceptance] [--json out.json] [--cases acc0*]

References: reference/acceptance/*.json (acceptance_set.py writes the configurations,
`nice python3 reference.py configs/acceptance/*.json --out reference/acceptance` computes
them, about 2.5 min each on one core).  For every pair: the DEP-driven velocities of
`depsim velocities --json` against the reference (issue 14's metrics, compare.py): the
translation error over the largest particle speed, the angular-velocity error over
(largest speed / largest semi-axis).  For every lone body: the relative error of the driven
component.  Then per grid the largest error over the set and the target:

    grid    translation  rotation          lone body (driven component)
    256²    0.5%         1%                (second order to 1e-4 at 1024²: 1.6e-3)
    512²    0.1%         0.2%              (4e-4)
    1024²   3e-4         5e-4              1e-4
"""

import argparse
import fnmatch
import glob
import json
import os
import sys

import compare

HERE = os.path.dirname(os.path.abspath(__file__))
TARGETS = {256: (5e-3, 1e-2, 1.6e-3), 512: (1e-3, 2e-3, 4e-4), 1024: (3e-4, 5e-4, 1e-4)}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cells", default="256,512,1024")
    ap.add_argument("--depsim", default=compare.DEFAULT_DEPSIM)
    ap.add_argument("--references", default=os.path.join(HERE, "reference", "acceptance"))
    ap.add_argument("--cases", default="*", help="glob on the reference names")
    ap.add_argument("--json", default=None)
    a = ap.parse_args()
    cells = [int(s) for s in a.cells.split(",")]
    refs = [json.load(open(p)) for p in sorted(glob.glob(os.path.join(a.references, "*.json")))]
    refs = [r for r in refs if fnmatch.fnmatch(r["name"], a.cases)]
    if not refs:
        sys.exit(f"no references in {a.references} (run reference.py on configs/acceptance first)")
    rows = []
    worst = {nx: {"translation": (0.0, ""), "rotation": (0.0, ""), "lone": (0.0, "")} for nx in cells}
    print(f"{'case':58} {'grid':>6} {'force':>9} {'transl.':>9} {'rotation':>9} {'s':>6}")
    for ref in refs:
        for ci, case in enumerate(ref["config"]["cases"]):
            for nx in cells:
                d = compare.run_depsim(a.depsim, ref["config"], case, nx)
                e = compare.errors(ref, ci, d)
                e.update(reference=ref["name"], case=case["name"], cells=nx)
                rows.append(e)
                label = ref["name"] if case["name"] == "dep" else f"{ref['name']}/{case['name']}"
                w = worst[nx]
                if "driven" in e:
                    print(f"{label:58} {nx:5}² {'':>9} {e['driven']:9.2e} {'(driven)':>9} {e['wall_time']:6.2f}", flush=True)
                    if e["driven"] > w["lone"][0]:
                        w["lone"] = (e["driven"], label)
                else:
                    print(f"{label:58} {nx:5}² {e['force']:9.2e} {e['translation']:9.2e} {e['rotation']:9.2e} {e['wall_time']:6.2f}", flush=True)
                    for k in ("translation", "rotation"):
                        if e[k] > w[k][0]:
                            w[k] = (e[k], label)
    print()
    print("| grid | translation (max over the pairs) | target | rotation | target | lone body, driven component | target |")
    print("|---|---|---|---|---|---|---|")
    for nx in cells:
        t = TARGETS.get(nx, (float("nan"),) * 3)
        w = worst[nx]
        print(
            f"| {nx}² | {w['translation'][0]:.2e} ({w['translation'][1]}) | {t[0]:.0e} | {w['rotation'][0]:.2e} ({w['rotation'][1]}) | {t[1]:.0e} |"
            f" {w['lone'][0]:.2e} ({w['lone'][1]}) | {t[2]:.0e} |"
        )
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(rows, fh, indent=1)


if __name__ == "__main__":
    main()

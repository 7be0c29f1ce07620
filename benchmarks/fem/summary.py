"""Print a reference file's values with their estimated relative errors.

    python3 summary.py reference/NAME.json [...]
"""

import json
import sys

import numpy as np


def main():
    for path in sys.argv[1:]:
        r = json.load(open(path))
        print(f"{r['name']}: reference at {r['method']['reference_at']}")
        if "mobility" in r:  # electric-only references have none
            M, E = np.array(r["mobility"]["matrix"]), np.array(r["mobility"]["error"])
            print(f"  mobility: max |error| / max |entry| per row: " + ", ".join(f"{e:.1e}" for e in E.max(1) / np.abs(M).max(1)))
        for i, p in enumerate(r.get("dep", {}).get("particles", [])):
            f, fe = np.array(p["force"]), np.array(p["force_error"])
            fb = np.array(p["force_boundary_form"])
            print(f"  particle {i}: DEP force {f[0]:.10e} {f[1]:.10e} N/m (est. error {fe.max() / np.abs(f).max():.1e} rel),"
                  f" torque {p['torque']:.10e} ({p['torque_error']:.1e}); boundary form differs by {np.abs(fb - f).max() / np.abs(f).max():.1e}")
        for c in r.get("cases", []):
            ps = c["particles"]
            vmax = max(np.hypot(*p["velocity"]) for p in ps)
            for i, p in enumerate(ps):
                v, ve = np.array(p["velocity"]), np.array(p["velocity_error"])
                print(f"  {c['name']} particle {i}: U = {v[0]:.10e} {v[1]:.10e} m/s, Omega = {p['angular_velocity']:.10e} rad/s,"
                      f" est. error {ve.max() / max(vmax, 1e-300):.1e} (of max speed), {p['angular_velocity_error'] / max(abs(p['angular_velocity']), 1e-300):.1e} (of Omega)")


if __name__ == "__main__":
    main()

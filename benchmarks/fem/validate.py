"""Check the FEM Stokes resistance against published results.

    nice python3 validate.py

1. Faxén: a cylinder midway between two walls, zero net flux, radius a, gap 2l, k = a/l:
   F/(mu U) = 4 pi / (ln(1/k) - 0.9157 + 1.7244 k^2 - 1.7302 k^4 + 2.4056 k^6 - 4.5913 k^8)
   (Faxén 1946, in Happel & Brenner 1965, section 7-4).  The series' coefficients are given
   to 4 decimals, i.e. to about 5e-5 of the denominator.  Channel 8 H long (periodic).
2. Jeffrey & Onishi (Q. J. Mech. Appl. Math. 34, 1981): a cylinder at height d above one
   wall moving normal to it, F/(mu U) = 4 pi / (alpha - tanh alpha), cosh alpha = d/a, exact.
   The second wall and the periodic images are moved away (box L x L, L/a = 200, 800): the
   difference falls with L.
"""

import math
import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import femref  # noqa: E402


def faxen(k):
    return 4 * math.pi / (math.log(1 / k) - 0.9157 + 1.7244 * k**2 - 1.7302 * k**4 + 2.4056 * k**6 - 4.5913 * k**8)


def drag(cfg, order=6, refinements=0):
    mesh = femref.build_mesh(cfg, 0, order, refinements)
    R, Rtr, _, _ = femref.stokes_resistance(cfg, mesh, order)
    mu = cfg["fluid"]["viscosity"]
    return R / mu, Rtr / mu


def main():
    femref.SetNumThreads(1)
    fluid = {"conductivity": 1e-4, "viscosity": 1e-3}
    print("Faxén, cylinder midway between walls, zero net flux, channel 8 H long")
    print("   k      FEM (order 5)    FEM (order 6)     Faxén series   rel. difference")
    for k in (0.1, 0.2, 0.3, 0.4):
        H = 150.0
        a = k * H / 2
        cfg = {
            "domain": {"width": 8 * H, "height": H},
            "fluid": dict(fluid, net_flux="zero"),
            "particles": [{"shape": "circle", "radius": a, "center": [4 * H, H / 2], "conductivity": 1e-4}],
        }
        r5 = drag(cfg, 5)[0][0, 0]
        r6 = drag(cfg, 6)[0][0, 0]
        f = faxen(k)
        print(f" {k:4.1f}  {r5:15.10f}  {r6:15.10f}  {f:15.10f}   {(r6 - f) / f:+.2e}")
    print("Jeffrey-Onishi, normal motion near one wall, box L x L, free net flux")
    print("  d/a    L/a    FEM (order 6)   Jeffrey-Onishi   rel. difference")
    for d in (1.5, 2.0, 4.0):
        for L in (200.0, 800.0):
            a = 1.0
            cfg = {
                "domain": {"width": L, "height": L},
                "fluid": dict(fluid, net_flux="free"),
                "particles": [{"shape": "circle", "radius": a, "center": [L / 2, d * a], "conductivity": 1e-4}],
            }
            r = drag(cfg, 6)[0][1, 1]
            al = math.acosh(d)
            jo = 4 * math.pi / (al - math.tanh(al))
            print(f" {d:4.1f}  {L:5.0f}  {r:15.10f}  {jo:15.10f}   {(r - jo) / jo:+.2e}")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Particle work per rank of a scene under depsim's slab partition, counted from the geometry.

    scripts/load_balance.py SCENE [--at TRAJECTORIES_CSV] [RANKS...]   (default ranks: 2 4 8)

With `--at`, the particles are placed where the last output time of a run's
trajectories.csv (docs/output.md) has them, instead of where the scene puts them.

Nothing in depsim reports per-rank particle counts, so they are counted here with the code's
rules (docs/decomposition.md, "Particles"):
  - slabs: `Partition::new` (decomposition/src/partition.rs), the first `nx % P` ranks one
    column more; a point belongs to the rank owning its column floor(x / h);
  - multiblob markers: `symmetric_count(perimeter / (2 h), 16)` per body at equal parameter
    steps, inset 0.43 h along the inward normal (HydroOptions' defaults,
    src/physics/hydrodynamics/markers.rs); a body belongs to the rank holding its centre;
  - electric control points (and their Maxwell-stress markers): `symmetric_count(perimeter /
    h, 16)` on the curve itself (control_spacing 1, src/physics/electrostatics/geometry.rs);
  - interface crossings: one per owned cell and each of its 4 neighbours whose cell centre
    lies in a different region (src/operators/iim/correction.rs, `Crossings::new`);
  - the owner's dense preconditioner blocks, reported as the sum over owned bodies of
    (markers)^3 (a Cholesky factor of a 2m x 2m block costs ∝ m^3).
Prints, per rank count, a markdown row of largest/mean per rank for each measure, and the
per-rank counts of markers.
"""
import bisect
import math
import sys
import tomllib

UM = 1e-6


def symmetric_count(n, lo):
    c = max(math.ceil(n), lo)
    return (c + 3) // 4 * 4


class Body:
    def __init__(self, p):
        self.c = (p["center"][0] * UM, p["center"][1] * UM)
        if p["shape"] == "circle":
            self.a = self.b = p["radius"] * UM
            self.angle = 0.0  # rotation-invariant: the frame has angle 0
        else:
            self.a, self.b = (x * UM for x in p["semi_axes"])
            self.angle = math.radians(p.get("angle", 0.0))
        n = 512
        dt = 2 * math.pi / n
        self.perimeter = sum(
            math.hypot(-self.a * math.sin(k * dt), self.b * math.cos(k * dt)) for k in range(n)
        ) * dt
        self.bounding = max(self.a, self.b)

    def xs(self, n, inset):
        """x of n points at equal parameter steps, moved `inset` along the inward normal."""
        sn, cs = math.sin(self.angle), math.cos(self.angle)
        out = []
        for k in range(n):
            t = k * (2 * math.pi / n)
            px, py = self.a * math.cos(t), self.b * math.sin(t)
            tx, ty = -self.a * math.sin(t), self.b * math.cos(t)
            s = math.hypot(tx, ty)
            nx_, ny_ = ty / s, -tx / s
            out.append(self.c[0] + (cs * px - sn * py) - inset * (cs * nx_ - sn * ny_))
        return out

    def inside(self, x, y):
        dx, dy = x - self.c[0], y - self.c[1]
        sn, cs = math.sin(self.angle), math.cos(self.angle)
        bx, by = cs * dx + sn * dy, -sn * dx + cs * dy
        return math.hypot(bx / self.a, by / self.b) < 1.0


def partition(nx, p):
    base, extra = divmod(nx, p)
    starts = [0]
    for r in range(p):
        starts.append(starts[-1] + base + (1 if r < extra else 0))
    return starts


def ratio(v):
    return "%.2f" % (max(v) / (sum(v) / len(v)))


def main():
    args = sys.argv[1:]
    if not args:
        sys.exit("usage: scripts/load_balance.py SCENE [--at TRAJECTORIES_CSV] [RANKS...]")
    scene = tomllib.load(open(args[0], "rb"))
    at = None
    if len(args) > 2 and args[1] == "--at":
        at = args[2]
        args = args[:1] + args[3:]
    ranks = [int(a) for a in args[1:]] or [2, 4, 8]
    nx, ny = scene["domain"]["cells"]
    h = scene["domain"]["width"] * UM / nx
    bodies = [Body(p) for p in scene["particles"]]
    when = "t = 0 (the scene)"
    if at is not None:
        rows = [line.split(",") for line in open(at).read().split("\n")[1:] if line]
        last = max(float(r[0]) for r in rows)
        for r in rows:
            if float(r[0]) == last:
                b = bodies[int(r[1])]
                b.c = (float(r[2]), float(r[3]))
                if b.a != b.b:
                    b.angle = float(r[4])
        when = "t = %g s (%s)" % (last, at)

    def col(x):
        return min(max(math.floor(x / h), 0), nx - 1)

    marker_cols, control_cols, centre_cols, cubes = [], [], [], []
    for b in bodies:
        m = symmetric_count(b.perimeter / (2.0 * h), 16)
        marker_cols += [col(x) for x in b.xs(m, 0.43 * h)]
        n = symmetric_count(b.perimeter / (1.0 * h), 16)
        control_cols += [col(x) for x in b.xs(n, 0.0)]
        centre_cols.append(col(b.c[0]))
        cubes.append(float(m) ** 3)

    # Region labels at cell centres (only near the particles), then crossings per column.
    label = {}
    for k, b in enumerate(bodies):
        i0 = max(int((b.c[0] - b.bounding) / h) - 1, 0)
        i1 = min(int((b.c[0] + b.bounding) / h) + 2, nx)
        j0 = max(int((b.c[1] - b.bounding) / h) - 1, 0)
        j1 = min(int((b.c[1] + b.bounding) / h) + 2, ny)
        for i in range(i0, i1):
            for j in range(j0, j1):
                if b.inside((i + 0.5) * h, (j + 0.5) * h):
                    label[(i, j)] = k + 1
    cross = [0] * nx
    for (i, j), lab in label.items():
        for di, dj in ((-1, 0), (1, 0), (0, -1), (0, 1)):
            q = (i + di, j + dj)
            if not (0 <= q[0] < nx and 0 <= q[1] < ny) or label.get(q, 0) == lab:
                continue
            cross[i] += 1  # the inside cell's crossing
            cross[q[0]] += 1  # and the outside (or other particle's) cell's, once per pair
    # A pair of two particles' cells would be counted twice by the loop above; the generator
    # keeps particles 4 cells apart, so no such pair occurs.

    print("%s at %s: %d x %d cells, %d particles, %d markers, %d control points, %d crossings"
          % (args[0], when, nx, ny, len(bodies), len(marker_cols), len(control_cols), sum(cross)))
    print()
    print("| ranks | columns per rank | markers, largest / mean | control points | crossings "
          "| bodies owned | Σ m³ of owned blocks |")
    print("|---|---|---|---|---|---|---|")
    detail = []
    for p in ranks:
        st = partition(nx, p)

        def owner(c):
            return bisect.bisect_right(st, c) - 1

        def per_rank(cols, weights=None):
            v = [0] * p
            for k, c in enumerate(cols):
                v[owner(c)] += 1 if weights is None else weights[k]
            return v

        mk = per_rank(marker_cols)
        cp = per_rank(control_cols)
        cr = [sum(cross[st[r]:st[r + 1]]) for r in range(p)]
        bo = per_rank(centre_cols)
        cu = per_rank(centre_cols, cubes)
        w = [st[r + 1] - st[r] for r in range(p)]
        print("| %d | %s | %s | %s | %s | %s | %s |" % (
            p, "%d–%d" % (min(w), max(w)) if min(w) != max(w) else str(w[0]),
            ratio(mk), ratio(cp), ratio(cr), ratio(bo), ratio(cu)))
        detail.append("%d ranks: markers %s; control points %s; crossings %s; bodies %s"
                      % (p, " ".join(map(str, mk)), " ".join(map(str, cp)),
                         " ".join(map(str, cr)), " ".join(map(str, bo))))
    print()
    for d in detail:
        print(d)


if __name__ == "__main__":
    main()

"""Near-contact meshes and force cut-offs for the body-fitted FEM reference (femref.py).

A configuration with "mesh": {"kind": "contact", ...} (keys and defaults in DEFAULTS) gets
this mesh from femref.build_mesh.  What differs from the standard mesh:

Gap grading.  For every pair of bodies, and every body and a wall, closer than the smaller
semi-axis, the closest points P, Q are found (sampling, then a local minimisation of
|P(t) - Q(s)|) and netgen's mesh size is restricted to gap_h x gap at five points of the
segment PQ; netgen's grading (h grows at most by `grading` per unit distance) and its
close-edge refinement (closeedgefac) then grade the mesh geometrically away from the gap,
so the lateral scale sqrt(a gap) of the gap region is resolved at every gap.

Guarded force cut-off.  The volume form of the Maxwell-stress force needs a cut-off chi_i
equal to 1 on body i's boundary and 0 on every other boundary.  A ring 1 < rho_i < 1 + delta
around body i cannot be wider than the gap, and a ring that thin everywhere would need
elements of the gap's size around the whole body.  Instead
    chi_i = S(t_i) prod_{j != i} (1 - S(tau_j)),   t_i = (rho_i - 1) / delta_i,
    tau_j = (rho_j - 1) / eta_j,   S(t) = s(min(max(t, 0), 1)),
    s(t) = 1 - 10 t^3 + 15 t^4 - 6 t^5   (the C^2 step of femref),
with rho_k the level-set radius of body k (1 on its boundary): a far ring of width delta_i
(far_ring, or 0.45 of the room to the box sides) that may overlap other bodies, and a guard
ring 1 < rho_j < 1 + eta_j around each other body j, eta_j = guard x (the room from body j to
the nearest other body, in rho_j), thinner than the gap.  chi_i = 1 on body i's boundary
(t_i = 0 there, and body i lies outside every guard), chi_i = 0 on body j's boundary
(tau_j = 0) and beyond the far ring.  chi_i is C^2 and every line where it is not smooth
(rho_i = 1 + delta_i, rho_j = 1 + eta_j inside the far ring) is a mesh line: the fluid is
split by the far-ring discs and by the pieces {rho_j < 1 + eta_j} n {rho_i < 1 + delta_i}
of the guards, so the integrand is smooth in every element and the guard's fine elements
are needed only where the far ring reaches body j.  For the exact field the volume form
-int T grad chi_i dA equals the boundary form for any such chi_i (div T = 0 in the fluid).
"""

import math

import numpy as np
from netgen.meshing import MeshingParameters
from netgen.occ import X, Y, Glue, IdentificationType, OCCGeometry, Rectangle
from ngsolve import IfPos, Mesh

import femref

DEFAULTS = {
    "kind": "contact",
    "far_ring": 0.5,  # largest far-ring width delta (in rho)
    "guard": 0.4,  # guard width eta as a fraction of the room to the nearest other body
    "gap_h": 0.5,  # mesh size at a gap, as a fraction of the gap
    "grading": 0.3,
    "closeedgefac": 3,
}


def options(cfg):
    o = dict(DEFAULTS)
    o.update(cfg.get("mesh", {}))
    return o


def curve_point(p, t, scale=1.0):
    a, b, ang = femref.body_frame(p)
    cx, cy = p["center"]
    ca, sa = math.cos(ang), math.sin(ang)
    xr, yr = scale * a * np.cos(t), scale * b * np.sin(t)
    return cx + ca * xr - sa * yr, cy + sa * xr + ca * yr


def closest_points(p, q):
    """Closest points of two bodies' boundaries (sampled, then minimised): (P, Q, gap)."""
    from scipy.optimize import minimize

    n = 1440
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    px, py = curve_point(p, t)
    qx, qy = curve_point(q, t)
    d2 = (px[:, None] - qx[None, :]) ** 2 + (py[:, None] - qy[None, :]) ** 2
    i, j = np.unravel_index(np.argmin(d2), d2.shape)

    def f(v):
        x1, y1 = curve_point(p, v[0])
        x2, y2 = curve_point(q, v[1])
        return (x1 - x2) ** 2 + (y1 - y2) ** 2

    r = minimize(f, [t[i], t[j]], method="Nelder-Mead", options={"xatol": 1e-13, "fatol": 1e-30, "maxiter": 4000})
    P = np.array(curve_point(p, r.x[0]))
    Q = np.array(curve_point(q, r.x[1]))
    return P, Q, float(np.hypot(*(P - Q)))


def wall_points(p, W, H):
    """(P, Q, gap) of the body and each wall y = 0, y = H (support points of the shape)."""
    t = np.linspace(0, 2 * np.pi, 20000, endpoint=False)
    x, y = curve_point(p, t)
    out = []
    for k, (yw, sgn) in enumerate(((0.0, 1), (H, -1))):
        i = np.argmin(sgn * (y - yw))
        out.append((np.array([x[i], y[i]]), np.array([x[i], yw]), float(sgn * (y[i] - yw))))
    return out


def cutoff_layout(cfg):
    """Far-ring widths delta_i, guard widths eta_j and, per body i, the bodies j whose guard
    its far ring reaches."""
    W, H = cfg["domain"]["width"], cfg["domain"]["height"]
    ps = cfg["particles"]
    o = options(cfg)
    s = np.linspace(0, 1, 4001)
    sides = ((s * W, 0 * s), (s * W, 0 * s + H), (0 * s, s * H), (0 * s + W, s * H))
    t = np.linspace(0, 2 * np.pi, 8000, endpoint=False)
    deltas, etas = [], []
    for i, p in enumerate(ps):
        room = min(femref.rho_numpy(p, px, py).min() for px, py in sides) - 1.0
        deltas.append(min(o["far_ring"], 0.45 * room))
        others = [femref.rho_numpy(p, *curve_point(q, t)).min() - 1.0 for j, q in enumerate(ps) if j != i]
        etas.append(o["guard"] * min(others + [room]))
    guards = []
    for i, p in enumerate(ps):
        g = []
        for j, q in enumerate(ps):
            if j != i and femref.rho_numpy(p, *curve_point(q, t, 1.0 + etas[j])).min() < 1.0 + deltas[i]:
                g.append(j)
        guards.append(g)
    return deltas, etas, guards


def gap_restrictions(cfg):
    """(point, gap) of every close pair and body-wall gap: five points along each gap."""
    W, H = cfg["domain"]["width"], cfg["domain"]["height"]
    ps = cfg["particles"]
    out = []
    for i, p in enumerate(ps):
        bi = femref.body_frame(p)[1]
        for j in range(i + 1, len(ps)):
            P, Q, g = closest_points(p, ps[j])
            if g < min(bi, femref.body_frame(ps[j])[1]):
                out += [(P + s * (Q - P), g) for s in np.linspace(0, 1, 5)]
        for P, Q, g in wall_points(p, W, H):
            if g < bi:
                out += [(P + s * (Q - P), g) for s in np.linspace(0, 1, 5)]
    return out


def build_contact_mesh(cfg, level, order, refinements=0):
    W, H = cfg["domain"]["width"], cfg["domain"]["height"]
    ps = cfg["particles"]
    o = options(cfg)
    f = 0.5**level
    electric = any(c.get("dep", False) for c in cfg["cases"])
    rect = Rectangle(W, H).Face()
    rect.edges.Min(Y).name = "wall"
    rect.edges.Max(Y).name = "wall"
    rect.edges.Min(X).name = "left"
    rect.edges.Max(X).name = "right"
    bodies = []
    for i, p in enumerate(ps):
        b = femref.body_frame(p)[1]
        s = femref.body_face(p, 1.0)
        s.edges.name = f"gamma{i}"
        s.faces.name = f"p{i}"
        for e in s.edges:
            e.maxh = 0.25 * b * f
        s.faces.maxh = 2 * b * f
        bodies.append(s)
    fluid = rect
    for s in bodies:
        fluid = fluid - s
    cuts = []
    deltas, etas, guards = [], [], []
    if electric:
        deltas, etas, guards = cutoff_layout(cfg)
        for i, p in enumerate(ps):
            b = femref.body_frame(p)[1]
            disc = femref.body_face(p, 1.0 + deltas[i])
            disc.edges.name = "cut"
            for e in disc.edges:
                e.maxh = 0.5 * b * f
            cuts.append((disc, frozenset([i])))
            for j in guards[i]:
                q = ps[j]
                gd = femref.body_face(q, 1.0 + etas[j])
                gd.edges.name = "cut"
                thick = etas[j] * femref.body_frame(q)[1]
                for e in gd.edges:
                    e.maxh = max(thick, 1e-3 * b) * f
                piece = gd * femref.body_face(p, 1.0 + deltas[i])
                piece.edges.name = "cut"
                cuts.append((piece, frozenset()))
    # split the fluid along every cut; a piece is named after the far rings holding it,
    # "ring0_1" inside the far rings of bodies 0 and 1, "fluid" outside all of them
    pieces = [(fc, frozenset()) for fc in fluid.faces]
    area = W * H
    for c, owner in cuts:
        new = []
        for pc, inside in pieces:
            for part, ins in ((pc * c, inside | owner), (pc - c, inside)):
                new += [(fc, ins) for fc in part.faces if fc.mass > 1e-14 * area]
        pieces = new
    for pc, inside in pieces:
        pc.name = "ring" + "_".join(str(k) for k in sorted(inside)) if inside else "fluid"
    pieces = [pc for pc, _ in pieces]
    outer = [pc for pc in pieces if any(abs(e.center.x) < 1e-9 * W for e in pc.edges)]
    assert len(outer) == 1, "contact mesh: the box sides must lie on one fluid piece"
    outer[0].edges.Min(X).Identify(outer[0].edges.Max(X), "periodic", IdentificationType.PERIODIC)
    geo = Glue(pieces + bodies)
    mp = MeshingParameters(maxh=H / 6 * f, grading=o["grading"])
    for pt, g in gap_restrictions(cfg):
        mp.RestrictH(x=float(pt[0]), y=float(pt[1]), z=0.0, h=o["gap_h"] * g * f)
    ngm = OCCGeometry(geo, dim=2).GenerateMesh(mp=mp, closeedgefac=o["closeedgefac"])
    for _ in range(refinements):
        ngm.Refine()
    mesh = Mesh(ngm)
    mesh.Curve(max(order, 1))
    mesh.cutoff_kind = "guarded"
    mesh.cutoff_deltas = deltas
    mesh.guard_etas = etas
    mesh.guards = guards
    return mesh


def force_region(i):
    """The fluid pieces inside body i's far ring (named by build_contact_mesh)."""
    return rf"ring(\d+_)*{i}(_\d+)*"


def _step(t):
    """S(t) and S'(t) of the clipped C^2 step, as coefficient functions."""
    tc = IfPos(t, IfPos(t - 1.0, 1.0, t), 0.0)
    s = 1 - 10 * tc**3 + 15 * tc**4 - 6 * tc**5
    ds = -30 * tc * tc * (1 - tc) * (1 - tc)
    return s, ds


def cutoff_gradient(mesh, ps, i):
    """grad chi_i of the guarded cut-off (a coefficient function, 1/µm)."""
    rho, grho = femref.rho_and_gradient(ps[i])
    d = mesh.cutoff_deltas[i]
    si, dsi = _step((rho - 1.0) / d)
    fac, dfac = [], []
    for j in mesh.guards[i]:
        rj, grj = femref.rho_and_gradient(ps[j])
        e = mesh.guard_etas[j]
        sj, dsj = _step((rj - 1.0) / e)
        fac.append(1.0 - sj)
        dfac.append(-dsj / e * grj)
    prod = 1.0
    for fc in fac:
        prod = prod * fc
    g = dsi / d * grho * prod
    for k in range(len(fac)):
        others = 1.0
        for m, fc in enumerate(fac):
            if m != k:
                others = others * fc
        g = g + si * others * dfac[k]
    return g

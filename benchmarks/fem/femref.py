"""Body-fitted high-order finite-element reference for depsim's rigid-particle problems.

Geometry: the box [0, W] x [0, H] (lengths in µm, as in a depsim scene) with N rigid
particles (circles and ellipses).  One mesh holds the fluid and every particle interior; the
particle boundaries are curved to the order of the elements (mesh.Curve(order)).

Stokes (fluid region only), periodic in x, no slip at y = 0 and y = H:
    -div(2 mu eps(u)) + grad p = 0,   div u = 0,
    u = U_j + Omega_j z x (x - c_j) on particle j.
Taylor-Hood P_k / P_{k-1}.  net_flux "free": periodic pressure (no mean gradient), mean
pressure fixed by a Lagrange multiplier.  net_flux "zero": a uniform body force g (a uniform
pressure gradient) is the multiplier of the flux constraint
    C(u) = int_fluid u_x dA + sum_k A_k U_k,x = 0      (A_k the exact particle area),
which is W times the mean channel flux of the fluid plus rigid particle interiors.

Resistance matrix, 3N x 3N, from 3N solves (unit rigid motion of one body, the others at
rest).  The hydrodynamic force and torque are taken in the variational (residual) form: with
x_j the discrete solution of motion j and e_i the Dirichlet data vector of motion i (zero
away from body i),
    R_ij = e_i^T K x_j  (+ g_j sum_k A_k e_i,k,x  for net_flux "zero")
         = a(u_i, u_j)   (the discrete dissipation, since K x_j vanishes on free dofs),
so R is symmetric by construction and its error is the square of the energy error
(superconvergent, O(h^2k) / exponential in p).  Pointwise traction is computed only as a
cross-check.  Loads L = (F, tau) drive Y = (U, Omega) = R^{-1} L.

Electric, whole box: div(sigma grad phi) = 0, phi = phi_L at x = 0 and phi_R at x = W,
d phi/dn = 0 at y = 0, H; sigma piecewise constant (continuity of phi and sigma d phi/dn is
natural in the conforming H^1 Galerkin method, the interfaces being mesh edges).  H^1 P_k.
DEP force and torque from the fluid-side Maxwell stress T = eps_f (E E - |E|^2 I / 2):
    boundary form:  F = oint_Gamma T n ds,  tau = oint_Gamma (x - c) x (T n) ds;
    volume form:    F.e = - int_fluid (T grad chi) . e dA,
                    tau = - int_fluid (z x (x - c)) . (T grad chi) dA,
chi a smooth (C^2) cut-off equal to 1 on Gamma and 0 before any other boundary; equal to the
boundary form for the exact field since div T = 0 in the uniform fluid.  The volume form of
such shape functionals converges at the rate of the energy, the boundary form at the rate of
the gradient (Hiptmair, Paganini & Sargheini, BIT Numer. Math. 55, 2015, 459-485).

Units: lengths in µm inside; every output is SI (N/m, N m/m, m/s, rad/s, per metre of depth).
"""

import math
import time

import numpy as np
from netgen.occ import (
    X,
    Y,
    Circle,
    Ellipse,
    Glue,
    IdentificationType,
    OCCGeometry,
    Rectangle,
    gp_Ax2d,
    gp_Dir2d,
    gp_Pnt2d,
)
from ngsolve import (
    H1,
    BilinearForm,
    CoefficientFunction,
    GridFunction,
    InnerProduct,
    Integrate,
    LinearForm,
    Mesh,
    NumberSpace,
    BitArray,
    FacetFESpace,
    Periodic,
    Sym,
    VectorH1,
    div,
    dx,
    ds,
    grad,
    specialcf,
    sqrt,
    x,
    y,
    Grad,
    IfPos,
    SetNumThreads,
)

EPS0 = 8.8541878128e-12  # F/m, vacuum permittivity (CODATA 2018)
UM = 1e-6  # m per µm
BONUS = 10
FLUID = r"fluid|ring[\d_]+"  # the fluid region: the outer fluid and the cut-off rings


def body_frame(p):
    """(a, b, angle in rad) with a >= b, the angle turning the a axis from +x."""
    if p["shape"] == "circle":
        r = float(p["radius"])
        return r, r, math.radians(float(p.get("angle", 0.0)))
    a, b = (float(s) for s in p["semi_axes"])
    ang = math.radians(float(p.get("angle", 0.0)))
    if a < b:
        a, b, ang = b, a, ang + math.pi / 2
    return a, b, ang


def particle_area(p):
    a, b, _ = body_frame(p)
    return math.pi * a * b


def rho_cf(p):
    """Level-set radius: rho = 1 on the particle boundary, rho - 1 ~ distance / semi-axis."""
    a, b, ang = body_frame(p)
    cx, cy = p["center"]
    ca, sa = math.cos(ang), math.sin(ang)
    xr = ca * (x - cx) + sa * (y - cy)
    yr = -sa * (x - cx) + ca * (y - cy)
    return sqrt(xr * xr / (a * a) + yr * yr / (b * b)), (xr, yr, a, b, ca, sa)


def rho_and_gradient(p):
    """rho (1 on the boundary) and grad rho, as coefficient functions (grad in 1/µm)."""
    rho, (xr, yr, a, b, ca, sa) = rho_cf(p)
    gxr = xr / (a * a) / rho
    gyr = yr / (b * b) / rho
    return rho, CoefficientFunction((ca * gxr - sa * gyr, sa * gxr + ca * gyr))


def body_face(p, scale):
    """The OCC face of a body scaled about its centre (rho < scale)."""
    a, b, ang = body_frame(p)
    cx, cy = p["center"]
    if p["shape"] == "circle":
        return Circle((cx, cy), a * scale).Face()
    ax = gp_Ax2d(gp_Pnt2d(cx, cy), gp_Dir2d(math.cos(ang), math.sin(ang)))
    return Ellipse(ax, a * scale, b * scale).Face()


def rho_numpy(p, px, py):
    a, b, ang = body_frame(p)
    cx, cy = p["center"]
    ca, sa = math.cos(ang), math.sin(ang)
    xr = ca * (px - cx) + sa * (py - cy)
    yr = -sa * (px - cx) + ca * (py - cy)
    return np.sqrt(xr * xr / (a * a) + yr * yr / (b * b))


def boundary_points(p, n=4000):
    a, b, ang = body_frame(p)
    cx, cy = p["center"]
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    ca, sa = math.cos(ang), math.sin(ang)
    xr, yr = a * np.cos(t), b * np.sin(t)
    return cx + ca * xr - sa * yr, cy + sa * xr + ca * yr


def cutoff_widths(cfg):
    """Width delta_i (in rho) of each particle's force cut-off ring 1 < rho_i < 1 + delta_i.

    Each ring stays clear of the box sides and of every other particle and ring: start from
    0.45 of the room to the nearest other boundary (at most 1, a ring as wide as the
    particle), and shrink a pair of rings by 0.8 until neither enters the other (sampled)."""
    W, H = cfg["domain"]["width"], cfg["domain"]["height"]
    ps = cfg["particles"]
    s = np.linspace(0, 1, 4001)
    sides = ((s * W, 0 * s), (s * W, 0 * s + H), (0 * s, s * H), (0 * s + W, s * H))
    deltas = []
    for i, p in enumerate(ps):
        rmin = np.inf
        for j, q in enumerate(ps):
            if j != i:
                qx, qy = boundary_points(q)
                rmin = min(rmin, rho_numpy(p, qx, qy).min())
        for px, py in sides:
            rmin = min(rmin, rho_numpy(p, px, py).min())
        deltas.append(min(1.0, 0.45 * (rmin - 1.0)))
    for _ in range(100):
        clash = False
        for i, p in enumerate(ps):
            px, py = boundary_points(p, 4000)
            cx, cy = p["center"]
            ox, oy = cx + (1 + deltas[i]) * (px - cx), cy + (1 + deltas[i]) * (py - cy)
            for j, q in enumerate(ps):
                if j != i and rho_numpy(q, ox, oy).min() < (1 + deltas[j]) * 1.02:
                    deltas[i] *= 0.8
                    deltas[j] *= 0.8
                    clash = True
        if not clash:
            return deltas
    raise RuntimeError("force cut-off rings: no separation found")


def gap_estimate(cfg):
    """Smallest surface gap between particles and from particles to the box (sampled), µm."""
    W, H = cfg["domain"]["width"], cfg["domain"]["height"]
    ps = cfg["particles"]
    g = np.inf
    pts = [boundary_points(p, 2000) for p in ps]
    for i in range(len(ps)):
        px, py = pts[i]
        g = min(g, px.min(), py.min(), W - px.max(), H - py.max())
        for j in range(i + 1, len(ps)):
            qx, qy = pts[j]
            d = np.sqrt((px[:, None] - qx[None, :]) ** 2 + (py[:, None] - qy[None, :]) ** 2)
            g = min(g, d.min())
    return g


def build_mesh(cfg, level, order, refinements=0):
    """Curved mesh of the box with every particle as a subdomain.

    level 0: particle boundary maxh = min(b/2, max(gap, b/4)) (b the smaller semi-axis, gap
    the smallest surface gap), its cut-off ring's outer boundary twice that, particle and
    ring interiors 2b, global maxh = H/6; each level halves all of them.  Gaps are graded
    by netgen's close-edge refinement (closeedgefac) and by the boundary sizes; grading 0.3
    keeps the transition smooth.  `refinements` then splits every triangle into four that
    many times (nested meshes for the h-sweep).  A configuration with "mesh": {"kind":
    "contact"} gets the near-contact mesh instead (build_contact_mesh)."""
    if cfg.get("mesh", {}).get("kind") == "contact":
        import contact_mesh

        return contact_mesh.build_contact_mesh(cfg, level, order, refinements)
    W, H = cfg["domain"]["width"], cfg["domain"]["height"]
    rect = Rectangle(W, H).Face()
    rect.edges.Min(Y).name = "wall"
    rect.edges.Max(Y).name = "wall"
    rect.edges.Min(X).name = "left"
    rect.edges.Max(X).name = "right"
    bodies, rings, outers = [], [], []
    f = 0.5**level
    gap = gap_estimate(cfg)
    deltas = cutoff_widths(cfg)
    for i, p in enumerate(cfg["particles"]):
        a, b, ang = body_frame(p)
        cx, cy = p["center"]
        dl = deltas[i]

        def shape(scale):
            if p["shape"] == "circle":
                return Circle((cx, cy), a * scale).Face()
            ax = gp_Ax2d(gp_Pnt2d(cx, cy), gp_Dir2d(math.cos(ang), math.sin(ang)))
            return Ellipse(ax, a * scale, b * scale).Face()

        s = shape(1.0)
        s.edges.name = f"gamma{i}"
        s.faces.name = f"p{i}"
        hb = min(b / 2, max(gap, 0.25 * b)) * f
        for e in s.edges:
            e.maxh = hb
        s.faces.maxh = 2 * b * f
        o = shape(1.0 + dl)
        o.edges.name = f"ring{i}"
        for e in o.edges:
            e.maxh = 2 * hb
        ring = o - s
        ring.faces.name = f"ring{i}"
        ring.faces.maxh = 2 * b * f
        bodies.append(s)
        outers.append(o)
        rings.append(ring)
    fluid = rect
    for o in outers:
        fluid = fluid - o
    fluid.faces.name = "fluid"
    fluid.edges.Min(X).Identify(fluid.edges.Max(X), "periodic", IdentificationType.PERIODIC)
    geo = Glue([fluid] + rings + bodies)
    ngm = OCCGeometry(geo, dim=2).GenerateMesh(maxh=H / 6 * f, grading=0.3, closeedgefac=3)
    for _ in range(refinements):
        ngm.Refine()  # uniform: each triangle into four, new boundary nodes on the geometry
    mesh = Mesh(ngm)
    mesh.Curve(max(order, 1))
    mesh.cutoff_deltas = deltas
    return mesh


def rigid_mode(p, m):
    """Velocity field of rigid mode m (0: x, 1: y, 2: rotation about the centre), µm units."""
    cx, cy = p["center"]
    if m == 0:
        return CoefficientFunction((1.0, 0.0))
    if m == 1:
        return CoefficientFunction((0.0, 1.0))
    return CoefficientFunction((-(y - cy), x - cx))


def stokes_resistance(cfg, mesh, k, crosscheck=True):
    """3N x 3N resistance matrix in SI (load = R (U, Omega)), and the traction cross-check.

    The pressure is fixed at one node instead of by a mean-value multiplier (a dense row
    that makes the sparse LU ten times slower); forces do not depend on the pressure
    constant.  net_flux "zero" superposes the flow past the bodies at rest driven by a
    uniform body force (pressure gradient) with the amplitude that cancels the flux, as
    depsim does, instead of a dense multiplier row."""
    ps = cfg["particles"]
    n = len(ps)
    mu = float(cfg["fluid"]["viscosity"])
    zero_flux = cfg["fluid"].get("net_flux", "free") == "zero"
    dirichlet = "|".join(["wall"] + [f"gamma{i}" for i in range(n)])
    V = Periodic(VectorH1(mesh, order=k, definedon=FLUID, dirichlet=dirichlet))
    Q = Periodic(H1(mesh, order=k - 1, definedon=FLUID))
    X_ = V * Q
    (u, p), (v, q) = X_.TnT()
    dxf = dx(definedon=mesh.Materials(FLUID))
    t0 = time.perf_counter()
    a = BilinearForm(X_)
    a += (2 * InnerProduct(Sym(Grad(u)), Sym(Grad(v))) - div(u) * q - div(v) * p) * dxf
    a.Assemble()
    free = BitArray(X_.FreeDofs())
    prange = X_.Range(1)
    for i in range(prange.start, prange.stop):
        if free[i]:
            free.Clear(i)  # pressure fixed at one node
            break
    inv = a.mat.Inverse(free, inverse="umfpack")
    areas = [particle_area(p_) for p_ in ps]
    sols, datas, rhss = [], [], []
    for j in range(n):
        for m in range(3):
            gf = GridFunction(X_)
            gf.components[0].Set(rigid_mode(ps[j], m), definedon=mesh.Boundaries(f"gamma{j}"))
            data = gf.vec.CreateVector()
            data.data = gf.vec
            r = gf.vec.CreateVector()
            r.data = -a.mat * gf.vec
            gf.vec.data += inv * r
            sols.append(gf)
            datas.append(data)
            rhss.append(None)
    if zero_flux:
        # bodies at rest, uniform body force -e_x (a unit pressure gradient dp/dx = 1)
        f = LinearForm(X_)
        f += -v[0] * dxf
        f.Assemble()
        gp = GridFunction(X_)
        gp.vec.data = inv * f.vec
        sols.append(gp)
        rhss.append(f.vec)
    Kx = sols[0].vec.CreateVector()
    F = np.zeros((3 * n, len(sols)))  # hydrodynamic force/torque on every body, per solution
    Ftr = np.zeros((3 * n, len(sols)))
    one = CoefficientFunction((1, 0, 0, 1), dims=(2, 2))
    inds = [_edge_indicator(mesh, i) for i in range(n)] if crosscheck else []
    for jj, gf in enumerate(sols):
        Kx.data = a.mat * gf.vec
        if rhss[jj] is not None:
            Kx.data -= rhss[jj]
        for ii in range(3 * n):
            F[ii, jj] = -InnerProduct(datas[ii], Kx)
        uu, pp = gf.components[0], gf.components[1]
        tn = -((2 * Sym(Grad(uu)) - pp * one) * specialcf.normal(2))  # sigma n_body
        for i in range(n if crosscheck else 0):
            cx, cy = ps[i]["center"]
            dxb = dx(element_boundary=True, definedon=mesh.Materials(_force_region(mesh, i)), bonus_intorder=k)
            comps = (tn[0], tn[1], (x - cx) * tn[1] - (y - cy) * tn[0])
            vals = [Integrate(inds[i] * c_ * dxb, mesh) for c_ in comps]
            Ftr[3 * i : 3 * i + 3, jj] = list(vals)
        if rhss[jj] is not None:
            # p_tot = p + x dp/dx adds -A e_x per unit gradient (no torque about the centroid)
            for i in range(n):
                F[3 * i, jj] -= areas[i]
                Ftr[3 * i, jj] -= areas[i]
    if zero_flux:
        def flux(jj):  # W x mean channel flux: fluid plus rigid interiors
            c = Integrate(sols[jj].components[0][0] * dxf, mesh)
            if jj < 3 * n and jj % 3 == 0:
                c += areas[jj // 3]
            return c

        cp = flux(3 * n)
        for jj in range(3 * n):
            beta = -flux(jj) / cp
            F[:, jj] += beta * F[:, 3 * n]
            Ftr[:, jj] += beta * Ftr[:, 3 * n]
    t1 = time.perf_counter()
    S = np.diag([1.0, 1.0, UM] * n)
    R = -mu * S @ F[:, : 3 * n] @ S
    Rtr = -mu * S @ Ftr[:, : 3 * n] @ S
    return R, Rtr, X_.ndof, t1 - t0


def _force_region(mesh, i):
    """The fluid elements a body's force integrals run over: its ring (standard mesh) or the
    pieces inside its far ring (contact mesh, where rings of near bodies overlap)."""
    if getattr(mesh, "cutoff_kind", "ring") == "guarded":
        import contact_mesh

        return contact_mesh.force_region(i)
    return f"ring{i}"


def _edge_indicator(mesh, i):
    """1 on the facets of particle i's boundary, 0 on every other facet (order-0 facet space)."""
    F = FacetFESpace(mesh, order=0)
    gf = GridFunction(F)
    gf.Set(1.0, definedon=mesh.Boundaries(f"gamma{i}"))
    return gf


def electric(cfg, mesh, k, crosscheck=True, exterior=None):
    """DEP force (N/m) and torque (N m/m) on every particle: volume and boundary forms.

    exterior: a coefficient function of the potential (V, lengths in µm) imposed on the whole
    box boundary instead of the electrodes and insulating walls (exact exterior data of an
    unbounded problem, e.g. bipolar.py's series)."""
    ps = cfg["particles"]
    n = len(ps)
    fl = cfg["fluid"]
    el = cfg.get("electric", {})
    phiL = float(el.get("left_potential", -0.5))
    phiR = float(el.get("right_potential", 0.5))
    W = cfg["domain"]["width"]
    eps = float(fl.get("relative_permittivity", 80.0)) * EPS0
    sig = {m: float(fl["conductivity"]) for m in set(mesh.GetMaterials())}  # the fluid pieces
    for i, p in enumerate(ps):
        sig[f"p{i}"] = float(p["conductivity"])
    sigma = mesh.MaterialCF(sig)
    t0 = time.perf_counter()
    sides = "left|right" if exterior is None else "left|right|wall"
    V = H1(mesh, order=k, dirichlet=sides)
    u, v = V.TnT()
    # static condensation: the element-interior dofs are eliminated element by element
    a = BilinearForm(V, symmetric=True, condense=True)
    a += sigma * grad(u) * grad(v) * dx
    a.Assemble()
    phi = GridFunction(V)
    data = phiL + (phiR - phiL) * x / W if exterior is None else exterior
    phi.Set(data, definedon=mesh.Boundaries(sides))
    r = phi.vec.CreateVector()
    a.Apply(phi.vec, r)  # the full operator (a.mat is the condensed one)
    r.data = -r
    r.data += a.harmonic_extension_trans * r
    du = phi.vec.CreateVector()
    du.data = a.mat.Inverse(V.FreeDofs(True), inverse="sparsecholesky") * r
    du.data += a.harmonic_extension * du
    du.data += a.inner_solve * r
    phi.vec.data += du
    E = -grad(phi)
    Id = CoefficientFunction((1, 0, 0, 1), dims=(2, 2))
    T = eps * (CoefficientFunction((E[0] * E[0], E[0] * E[1], E[1] * E[0], E[1] * E[1]), dims=(2, 2)) - 0.5 * InnerProduct(E, E) * Id)
    vol = []
    bnd = []
    deltas = []
    for i, p in enumerate(ps):
        cx, cy = p["center"]
        delta = mesh.cutoff_deltas[i]
        deltas.append(delta)
        if getattr(mesh, "cutoff_kind", "ring") == "guarded":
            import contact_mesh

            gchi = contact_mesh.cutoff_gradient(mesh, ps, i)
        else:
            rho, (xr, yr, aa, bb, ca, sa) = rho_cf(p)
            t = (rho - 1.0) / delta
            # C^2 smooth step s(t) = 1 - 10 t^3 + 15 t^4 - 6 t^5 on [0, 1]
            dsdt = -30 * t * t + 60 * t * t * t - 30 * t * t * t * t
            # grad rho = R diag(1/a^2, 1/b^2) x_r / rho (back to lab frame)
            gxr = xr / (aa * aa) / rho
            gyr = yr / (bb * bb) / rho
            grho = CoefficientFunction((ca * gxr - sa * gyr, sa * gxr + ca * gyr))
            gchi = dsdt / delta * grho
        Tg = T * gchi
        dxf = dx(definedon=mesh.Materials(_force_region(mesh, i)), bonus_intorder=BONUS)
        # Compile(): the same integrand, evaluated as one flat expression (8x faster)
        Fx = -Integrate(Tg[0].Compile() * dxf, mesh)
        Fy = -Integrate(Tg[1].Compile() * dxf, mesh)
        tq = -Integrate((-(y - cy) * Tg[0] + (x - cx) * Tg[1]).Compile() * dxf, mesh)
        vol.append([Fx * 1e6, Fy * 1e6, tq])
        if not crosscheck:
            bnd.append([math.nan] * 3)
            continue
        nf = specialcf.normal(2)
        ind = _edge_indicator(mesh, i)
        Tn = -(T * nf)
        dxb = dx(element_boundary=True, definedon=mesh.Materials(_force_region(mesh, i)), bonus_intorder=2 * k)
        bFx = Integrate(ind * Tn[0].Compile() * dxb, mesh)
        bFy = Integrate(ind * Tn[1].Compile() * dxb, mesh)
        btq = Integrate(ind * ((x - cx) * Tn[1] - (y - cy) * Tn[0]).Compile() * dxb, mesh)
        bnd.append([bFx * 1e6, bFy * 1e6, btq])
    t1 = time.perf_counter()
    return np.array(vol), np.array(bnd), V.ndof, t1 - t0, deltas


def ngsolve_version():
    import ngsolve

    return ngsolve.__version__

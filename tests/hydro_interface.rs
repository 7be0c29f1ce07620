//! The interface coupling on a manufactured flow (`tests/stokes_common`): a circle moving
//! rigidly, exact Stokes flow outside and inside, the boundary force density and a distant
//! body force that hold it. Checked, each at doubling resolutions:
//!
//! - the local truncation error of the corrected MAC rows (exact fields, exact force
//!   density): O(h²) at the crossed rows too, with the third-order jump expansion;
//! - the boundary-velocity fit alone (exact fields): O(h³);
//! - the forward operator (given the force density): the grid velocity is second order in
//!   max norm on both sides, and so is the boundary velocity; with the body force replaced
//!   by the discrete residual of the exact flow away from the boundary, only the interface
//!   treatment's error is left, and it is second order too;
//! - the rigid-body solve (given the body force and the net load): the rigid velocity, and
//!   the grid flow inside the body is the rigid motion, both second order.

mod stokes_common;

use decomposition::{Comm, Environment, Field};
use depsim::physics::hydrodynamics::sharp::{forward, SharpFlow, SharpGeometry};
use depsim::physics::hydrodynamics::{Drive, HydroMethod, HydroOptions, HydroSolver};
use depsim::physics::NetFlux;
use depsim::solvers::stokes::{StokesSolver, StokesVec};
use stokes_common::{body_force, flow, fluid, orders, point, sampled, setup, RigidManufactured};

/// Whether the MAC row of component `row` (0 u, 1 v, 2 continuity) at `(i, j)` has a stencil
/// point on the other side of the circle (grid-unit positions as in `iim_stokes::rows`).
fn crossed(m: &RigidManufactured, h: f64, row: usize, i: usize, j: usize) -> bool {
    let (i, j) = (i as f64, j as f64);
    let pts: Vec<[f64; 2]> = match row {
        0 => vec![
            [i, j + 0.5],
            [i - 1.0, j + 0.5],
            [i + 1.0, j + 0.5],
            [i, j - 0.5],
            [i, j + 1.5],
            [i + 0.5, j + 0.5],
            [i - 0.5, j + 0.5],
        ],
        1 => vec![
            [i + 0.5, j],
            [i - 0.5, j],
            [i + 1.5, j],
            [i + 0.5, j - 1.0],
            [i + 0.5, j + 1.0],
            [i + 0.5, j + 0.5],
            [i + 0.5, j - 0.5],
        ],
        _ => vec![
            [i + 0.5, j + 0.5],
            [i, j + 0.5],
            [i + 1.0, j + 0.5],
            [i + 0.5, j],
            [i + 0.5, j + 1.0],
        ],
    };
    let side = |p: &[f64; 2]| m.outside([p[0] * h, p[1] * h]);
    pts.iter().any(|p| side(p) != side(&pts[0]))
}

/// The exact control forces of `geo` (grid units, 2 per control point).
fn exact_lambda(geo: &SharpGeometry, h: f64) -> Vec<f64> {
    let m = flow();
    let mut lam = Vec::new();
    for (t, w) in geo.control(0).unwrap().t.iter().zip(geo.weights(0)) {
        let f = m.traction(*t);
        lam.extend([f[0] * h / m.mu * w, f[1] * h / m.mu * w]);
    }
    lam
}

/// What the exact-data checks need on an n² grid: cell size, geometry, exact control
/// forces, a Stokes solver and the sampled exact flow.
fn exact_data(comm: &Comm, n: usize) -> (f64, SharpGeometry, Vec<f64>, StokesSolver, StokesVec) {
    let (slab, particles) = setup(comm, n);
    let h = slab.grid.h;
    let geo = SharpGeometry::new(comm, &slab, &particles, 2.0).unwrap();
    let lam = exact_lambda(&geo, h);
    let stokes = StokesSolver::new(&slab, NetFlux::Free).unwrap();
    let exact = sampled(&stokes, h);
    (h, geo, lam, stokes, exact)
}

/// Largest `|A x_exact − f − C(F_exact)|` over the crossed u-, v-momentum (N/m³) and
/// continuity (1/s) rows.
fn truncation(comm: &Comm, n: usize) -> [f64; 3] {
    let m = flow();
    let (h, geo, lam, mut stokes, exact) = exact_data(comm, n);
    let mut b = stokes.zeros();
    stokes.apply(comm, &exact, &mut b);
    let mut flow = SharpFlow::new(&geo, &mut stokes);
    let (cu, cv, cg) = flow.corrections(comm, &lam);
    let mut out = [0.0f64; 3];
    for (k, (bf, cf, s)) in [
        (&b.u, cu, m.mu / (h * h)),
        (&b.v, cv, m.mu / (h * h)),
        (&b.p, cg, 1.0 / h),
    ]
    .into_iter()
    .enumerate()
    {
        for i in bf.owned_x() {
            for j in 0..bf.ny() {
                if crossed(&m, h, k, i, j) {
                    let (a, b) = (i as isize, j as isize);
                    out[k] = out[k].max(((bf[(a, b)] - cf[(a, b)]) * s).abs());
                }
            }
        }
    }
    out.map(|v| comm.max(v))
}

fn sci(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.2e}"))
        .collect::<Vec<_>>()
        .join(" ")
}

fn speed(m: &RigidManufactured) -> f64 {
    m.velocity[0].hypot(m.velocity[1]) + m.omega * m.radius
}

/// Largest error of boundary velocities `vel` (m/s, per control point of `geo`) against the
/// rigid motion, relative to the speed.
fn boundary_error(geo: &SharpGeometry, vel: impl IntoIterator<Item = [f64; 2]>) -> f64 {
    let m = flow();
    let mut e = 0.0f64;
    for (x, v) in geo.control(0).unwrap().x.iter().zip(vel) {
        let r = [x[0] - m.c[0], x[1] - m.c[1]];
        let rig = [
            m.velocity[0] - m.omega * r[1],
            m.velocity[1] + m.omega * r[0],
        ];
        e = e.max((v[0] - rig[0]).hypot(v[1] - rig[1]));
    }
    e / speed(&m)
}

/// The fit alone, from the exact grid velocities and force density.
fn fit_error(comm: &Comm, n: usize) -> f64 {
    let (_, geo, lam, mut stokes, exact) = exact_data(comm, n);
    let mut flow = SharpFlow::new(&geo, &mut stokes);
    let vel = flow.fitted_velocities(comm, &exact.u, &exact.v, &lam);
    boundary_error(&geo, vel.chunks_exact(2).map(|c| [c[0], c[1]]))
}

/// Largest error of `f` (component c) against the exact flow over the points `keep` selects,
/// relative to `scale`.
fn field_error(
    comm: &Comm,
    f: &Field,
    c: usize,
    h: f64,
    scale: f64,
    keep: impl Fn([f64; 2]) -> bool,
) -> f64 {
    let m = flow();
    let mut e = 0.0f64;
    for i in f.owned_x() {
        for j in 0..f.ny() {
            let x = point(c, i, j, h);
            if keep(x) {
                e = e.max((f[(i as isize, j as isize)] - m.fields(x)[c]).abs());
            }
        }
    }
    comm.max(e) / scale
}

/// Errors of (u, v, boundary velocity) of the forward solve on an n² grid. With `discrete`,
/// the body force and mass source are the MAC residual of the exact flow at every row the
/// boundary does not cross (zero at the crossed rows, where the exact force vanishes).
fn forward_errors(comm: &Comm, n: usize, discrete: bool) -> [f64; 3] {
    let m = flow();
    let (slab, particles) = setup(comm, n);
    let h = slab.grid.h;
    let geo = SharpGeometry::new(comm, &slab, &particles, 2.0).unwrap();
    let traction: Vec<Vec<[f64; 2]>> = vec![geo
        .control(0)
        .unwrap()
        .t
        .iter()
        .map(|&t| m.traction(t))
        .collect()];
    let (fu, fv, g) = if discrete {
        let stokes = StokesSolver::new(&slab, NetFlux::Free).unwrap();
        let exact = sampled(&stokes, h);
        let mut b = stokes.zeros();
        stokes.apply(comm, &exact, &mut b);
        let keep = |f: &Field, row: usize, s: f64| {
            Field::from_fn(f.layout().clone(), |i, j| {
                if crossed(&m, h, row, i, j) || (row == 1 && (j == 0 || j == n)) {
                    0.0
                } else {
                    f[(i as isize, j as isize)] * s
                }
            })
        };
        let s = m.mu / (h * h);
        (
            keep(&b.u, 0, s),
            keep(&b.v, 1, s),
            Some(keep(&b.p, 2, 1.0 / h)),
        )
    } else {
        let (fu, fv) = body_force(&slab);
        (fu, fv, None)
    };
    let (sol, vel) = forward(
        comm,
        &slab,
        &fluid(),
        &geo,
        &traction,
        Some((&fu, &fv)),
        g.as_ref(),
    )
    .unwrap();
    let s = speed(&m);
    [
        field_error(comm, &sol.u, 0, h, s, |_| true),
        field_error(comm, &sol.v, 1, h, s, |_| true),
        boundary_error(&geo, vel),
    ]
}

/// Errors of the rigid solve on an n² grid: U, Ω R (relative to the speed), the grid
/// velocity inside the body against the rigid motion; and the constraint iterations.
fn rigid_errors(comm: &Comm, n: usize) -> ([f64; 3], usize) {
    let m = flow();
    let (slab, particles) = setup(comm, n);
    let h = slab.grid.h;
    let (fu, fv) = body_force(&slab);
    let opts = HydroOptions {
        method: HydroMethod::Interface,
        rtol: 1e-10,
        ..Default::default()
    };
    let mut solver = HydroSolver::new(&slab, &fluid(), opts).unwrap();
    let drive = Drive {
        shift: 0.0,
        fu: &fu,
        fv: &fv,
    };
    let sol = solver
        .solve_driven(comm, &particles, &[m.load()], Some(drive))
        .unwrap();
    assert!(sol.converged, "residual {}", sol.residual);
    let s = speed(&m);
    let u = sol.velocities[0];
    let eu = (u[0] - m.velocity[0]).hypot(u[1] - m.velocity[1]) / s;
    let eo = (sol.angular_velocities[0] - m.omega).abs() * m.radius / s;
    let inside = |x: [f64; 2]| !m.outside(x);
    let ei =
        field_error(comm, &sol.u, 0, h, s, inside).max(field_error(comm, &sol.v, 1, h, s, inside));
    ([eu, eo, ei], sol.iterations)
}

#[test]
fn interface_coupling_is_second_order_on_a_manufactured_rigid_flow() {
    let env = Environment::init().unwrap();
    let comm = env.comm();
    let res = flow().stokes_residual();
    assert!(
        res < 1e-9,
        "the manufactured flow is not a Stokes flow: {res}"
    );

    // Truncation at the crossed rows (measured orders 1.76–1.94 momentum, 1.68–1.96
    // continuity: second order, as the third-order jump terms intend; first order without).
    let t: Vec<[f64; 3]> = [64, 128, 256]
        .iter()
        .map(|&n| truncation(comm, n))
        .collect();
    for (k, name) in ["u-momentum", "v-momentum", "continuity"]
        .iter()
        .enumerate()
    {
        let o = orders(&t.iter().map(|e| e[k]).collect::<Vec<_>>());
        println!(
            "truncation at crossed {name} rows: {:.2e} … {:.2e}, orders {o:.2?}",
            t[0][k], t[2][k]
        );
        assert!(o.iter().all(|&o| o > 1.5), "{name}: orders {o:?}");
    }

    // The fit (measured 1.8e-2, 9.2e-4, 8.7e-5, 9.9e-6 at 4.5 … 36 cells per radius).
    let f: Vec<f64> = [32, 64, 128, 256]
        .iter()
        .map(|&n| fit_error(comm, n))
        .collect();
    let o = orders(&f);
    println!("fit with exact data: {}, orders {o:.2?}", sci(&f));
    assert!(o[1..].iter().all(|&o| o > 2.7) && f[3] < 3e-5, "{f:?}");

    for discrete in [false, true] {
        let e: Vec<[f64; 3]> = [64, 128, 256]
            .iter()
            .map(|&n| forward_errors(comm, n, discrete))
            .collect();
        for (k, name) in ["u", "v", "boundary velocity"].iter().enumerate() {
            let ek: Vec<f64> = e.iter().map(|e| e[k]).collect();
            let o = orders(&ek);
            println!(
                "forward (discrete forcing {discrete}) {name}: {}, orders {o:.2?}",
                sci(&ek)
            );
            // Continuous forcing: the smooth MAC error of the cut-off annulus dominates the
            // field (orders 1.96–2.00); the interface error alone (discrete forcing) is
            // smaller and converges at least as fast (2.5–3.5).
            assert!(o.iter().all(|&o| o > 1.8), "{name}: orders {o:?}");
        }
        assert!(e[2][2] < 3e-4, "boundary velocity error {}", e[2][2]);
    }

    // The rigid solve (measured U 1.8e-3, 8.9e-5, 1.5e-5; the grid flow inside is the rigid
    // motion to 3.0e-3, 2.6e-4, 4.2e-5, as accurate as outside).
    let r: Vec<([f64; 3], usize)> = [64, 128, 256]
        .iter()
        .map(|&n| rigid_errors(comm, n))
        .collect();
    for (n, (e, its)) in [64, 128, 256].iter().zip(&r) {
        println!(
            "rigid solve {n}²: U {:.2e}, Ω R {:.2e}, inside {:.2e}, {its} iterations",
            e[0], e[1], e[2]
        );
    }
    let (e128, e256) = (r[1].0, r[2].0);
    assert!(e128[0] < 3e-4 && e256[0] < 1e-4, "U errors {:?}", r);
    assert!(e128[1] < 1e-4 && e256[1] < 3e-5, "Ω errors {:?}", r);
    assert!(e256[2] < 0.3 * r[0].0[2], "inside errors {:?}", r);
    assert!(r.iter().all(|(_, its)| *its <= 20), "iterations {r:?}");
}

//! Rigid-body mobilities against body-fitted finite-element references that depsim did not
//! compute: NGSolve, Taylor–Hood P6/P5 on a curved mesh refined once, periodic channel with
//! no-slip walls, free net flux, 150 µm box (`benchmarks/fem/reference/{lone_circle,
//! pair_2c,ellipse_pair}.json`, estimated mobility error ≤ 1.2e-8; the
//! matrices are copied below to 13 digits). Errors per load (unit force or torque on one
//! body), as issue 14 measures velocities: the largest velocity error over the bodies, and
//! the largest angular velocity error times the largest semi-axis L, relative to the load's
//! largest response (a reference speed, or |Ω| L for a torque).
//!
//! The multiblob coupling's rotational mobility of the lone circle is off by 3.4e-3 at 256²
//! (issue 14's floor); the same bound that the interface coupling meets here is checked to
//! fail on it. Navier–Stokes mode uses the same rigid-body treatment: with steps far longer
//! than the viscous time it reproduces the steady mobility to the same accuracy.
//!
//! Small bodies (a few cells of radius, where the control count is bounded below rather than
//! set by the 2-cell spacing) keep a well-conditioned constraint solve and their measured
//! accuracy.

use decomposition::{Comm, Environment};
use depsim::geometry::{Circle, Ellipse, Pose, Shape};
use depsim::grid::{Grid, SlabGrid};
use depsim::physics::hydrodynamics::inertial::InertialFlow;
use depsim::physics::hydrodynamics::{HydroMethod, HydroOptions, HydroSolver};
use depsim::physics::{FluidModel, FluidParams, Particle};
use std::sync::Arc;

/// Mobility `(U_x, U_y, Ω)` per `(F_x, F_y, τ)` of each body, SI (`lone_circle.json`).
const LONE: [[f64; 3]; 3] = [
    [282.6613322512, 1.883724303547e-10, -2.807740818665e-05],
    [1.884235660977e-10, 110.7836299264, 3.35811716624e-05],
    [-2.807262993455e-05, 3.357802110044e-05, 970282676782.4],
];

/// `pair_2c.json`: radii 9 and 4.5 µm, centres 22 µm apart at 45°.
const PAIR: [[f64; 6]; 6] = [
    [
        276.807383228,
        -2.303521117817,
        -118014.8079348,
        212.3723783934,
        28.65722450424,
        2529081.579694,
    ],
    [
        -2.303521117817,
        107.7967323939,
        -31238.81382329,
        29.33668644016,
        44.52133939483,
        -2286761.064179,
    ],
    [
        -118014.8079348,
        -31238.81382328,
        954427910839.3,
        -2547643.293725,
        2340794.382634,
        -5669464956.916,
    ],
    [
        212.3723783934,
        29.33668644016,
        -2547643.293725,
        320.6167547666,
        -12.51714250641,
        166202.4075723,
    ],
    [
        28.65722450424,
        44.52133939483,
        2340794.382634,
        -12.51714250641,
        151.9925778984,
        13298.23689646,
    ],
    [
        2529081.579694,
        -2286761.064179,
        -5669464956.915,
        166202.4075723,
        13298.23689647,
        3833464107596.0,
    ],
];

/// `ellipse_pair.json`: two 9 × 4.5 µm ellipses at 30°, centres 21.25 µm apart at 45°.
const ELLIPSES: [[f64; 6]; 6] = [
    [
        301.5117750642,
        3.365218134504,
        -189917.3917435,
        219.1436053783,
        31.89253688015,
        2153450.414333,
    ],
    [
        3.365218134504,
        117.177121205,
        -210707.3871404,
        31.89253688024,
        55.51290606216,
        -3541150.759268,
    ],
    [
        -189917.3917435,
        -210707.3871404,
        1514108383049.0,
        -2153450.414325,
        3541150.759268,
        -203187375144.4,
    ],
    [
        219.1436053783,
        31.89253688024,
        -2153450.414325,
        301.5117750644,
        3.365218134154,
        189917.3916713,
    ],
    [
        31.89253688015,
        55.51290606216,
        3541150.759268,
        3.365218134154,
        117.1771212053,
        210707.3871821,
    ],
    [
        2153450.414333,
        -3541150.759268,
        -203187375144.4,
        189917.3916713,
        210707.3871821,
        1514108383066.0,
    ],
];

fn fluid(model: FluidModel) -> FluidParams {
    FluidParams::water().with_model(model)
}

fn body(shape: Arc<dyn Shape>, c: [f64; 2], angle_deg: f64) -> Particle {
    Particle::new(
        shape,
        Pose::new([c[0] * 1e-6, c[1] * 1e-6], angle_deg.to_radians()),
        1e-5,
    )
}

fn slab(comm: &Comm, n: usize) -> SlabGrid {
    SlabGrid::new(Grid::new(150e-6, 150e-6, n, n), comm, 5).unwrap()
}

/// The load of column `col` (unit-sized: 1e-9 N/m, or 1e-9 L N m/m for a torque).
fn load(col: usize, bodies: usize, l: f64) -> Vec<([f64; 2], f64)> {
    let mut loads = vec![([0.0, 0.0], 0.0); bodies];
    let (k, c) = (col / 3, col % 3);
    if c < 2 {
        loads[k].0[c] = 1e-9;
    } else {
        loads[k].1 = 1e-9 * l;
    }
    loads
}

/// `(translation, rotation)` errors of the response `y` (`(U, Ω)` per body) to column
/// `col` of the reference `m` (row-major, 3 per body).
fn errors(y: &[f64], m: &dyn Fn(usize, usize) -> f64, col: usize, l: f64) -> (f64, f64) {
    let n = y.len() / 3;
    let f = if col % 3 < 2 { 1e-9 } else { 1e-9 * l };
    let want: Vec<f64> = (0..3 * n).map(|r| m(r, col) * f).collect();
    let vmax = (0..n)
        .map(|k| want[3 * k].hypot(want[3 * k + 1]))
        .fold(0.0, f64::max);
    let rot = (0..n)
        .map(|k| want[3 * k + 2].abs() * l)
        .fold(0.0, f64::max);
    let scale = vmax.max(rot);
    let (mut et, mut er) = (0.0f64, 0.0f64);
    for k in 0..n {
        et = et.max((y[3 * k] - want[3 * k]).hypot(y[3 * k + 1] - want[3 * k + 1]));
        er = er.max((y[3 * k + 2] - want[3 * k + 2]).abs() * l);
    }
    (et / scale, er / scale)
}

/// Largest (translation, rotation) errors over the columns of the reference.
fn worst(
    comm: &Comm,
    n: usize,
    method: HydroMethod,
    particles: &[Particle],
    m: &dyn Fn(usize, usize) -> f64,
    l: f64,
) -> (f64, f64) {
    let s = slab(comm, n);
    let opts = HydroOptions {
        method,
        rtol: 1e-10,
        ..Default::default()
    };
    let mut solver = HydroSolver::new(&s, &fluid(FluidModel::Stokes), opts).unwrap();
    let (mut et, mut er) = (0.0f64, 0.0f64);
    for col in 0..3 * particles.len() {
        let sol = solver
            .solve(comm, particles, &load(col, particles.len(), l))
            .unwrap();
        assert!(sol.converged, "column {col}: residual {}", sol.residual);
        let y: Vec<f64> = (0..particles.len())
            .flat_map(|k| {
                let u = sol.velocities[k];
                [u[0], u[1], sol.angular_velocities[k]]
            })
            .collect();
        let (t, r) = errors(&y, m, col, l);
        et = et.max(t);
        er = er.max(r);
    }
    (et, er)
}

/// One test, as MPI is initialised once per process.
#[test]
fn mobilities_match_body_fitted_references() {
    let env = Environment::init().unwrap();
    let comm = env.comm();
    body_fitted_references(comm);
    small_bodies(comm);
}

fn body_fitted_references(comm: &Comm) {
    let lone = [body(Arc::new(Circle::new(9e-6)), [75.0, 75.0], 0.0)];
    let lm = |r: usize, c: usize| LONE[r][c];
    // Measured at 256²: 5.0e-6 (x), 3.0e-6 (y), 2.5e-5 (rotation).
    let (t, r) = worst(comm, 256, HydroMethod::Interface, &lone, &lm, 9e-6);
    println!("lone circle, 256²: translation {t:.2e}, rotation {r:.2e}");
    assert!(t < 1e-4 && r < 1e-4, "lone circle: {t}, {r}");
    let (tm, rm) = worst(comm, 256, HydroMethod::Multiblob, &lone, &lm, 9e-6);
    println!("lone circle, 256², multiblob: translation {tm:.2e}, rotation {rm:.2e}");
    assert!(
        rm > 1e-3,
        "the check no longer sees the multiblob's floor: {rm}"
    );

    // Pairs at 256² (issue 14's targets 5e-3 and 1e-2; measured translation 7.9e-5 and
    // rotation 4.8e-4 for the circles, 3.8e-4 and 6.7e-4 for the ellipses).
    let pair = [
        body(
            Arc::new(Circle::new(9e-6)),
            [67.22182540694797, 67.22182540694797],
            0.0,
        ),
        body(
            Arc::new(Circle::new(4.5e-6)),
            [82.77817459305203, 82.77817459305203],
            0.0,
        ),
    ];
    let pm = |r: usize, c: usize| PAIR[r][c];
    let (t, r) = worst(comm, 256, HydroMethod::Interface, &pair, &pm, 9e-6);
    println!("case 2c pair, 256²: translation {t:.2e}, rotation {r:.2e}");
    assert!(t < 5e-4 && r < 1.5e-3, "pair: {t}, {r}");
    let e = |c: [f64; 2]| body(Arc::new(Ellipse::new(9e-6, 4.5e-6)), c, 30.0);
    let ellipses = [
        e([67.48699044989293, 67.48699044989293]),
        e([82.51300955010707, 82.51300955010707]),
    ];
    let em = |r: usize, c: usize| ELLIPSES[r][c];
    let (t, r) = worst(comm, 256, HydroMethod::Interface, &ellipses, &em, 9e-6);
    println!("ellipse pair, 256²: translation {t:.2e}, rotation {r:.2e}");
    assert!(t < 1.5e-3 && r < 2e-3, "ellipses: {t}, {r}");

    // Navier–Stokes mode, steps of 1e6 viscous times (ρa²/μ = 8.1e-5 s): the steady mobility.
    let s = slab(comm, 256);
    let fl = fluid(FluidModel::NavierStokes);
    let mut hydro = HydroSolver::new(&s, &fl, HydroOptions::default()).unwrap();
    let mut flow = InertialFlow::new(&s, &fl);
    let rest = hydro.zeros();
    flow.seed(0.0, &rest.u, &rest.v);
    let f = [([1e-9, 0.0], 0.0)];
    let mut u = 0.0;
    for k in 1..=3 {
        let t = k as f64 * 81.0;
        u = flow
            .solve(comm, &mut hydro, t, &lone, &f)
            .unwrap()
            .velocities[0][0];
        flow.commit(t);
    }
    let err = (u / 1e-9 - LONE[0][0]).abs() / LONE[0][0];
    println!("Navier–Stokes, long steps, 256²: U_x error {err:.2e}");
    assert!(err < 1e-4, "Navier–Stokes mobility error {err}");
}

/// Bodies of 3.4–3.8 cells radius, where rounding the control count up to a multiple of 4
/// (at least 16, before `sharp::control_count`) put the points 1.3–1.5 cells apart.
///
/// The lone circle at 64² (3.84 cells): 12 control points 2.0 cells apart, largest errors
/// 7.7e-4 (translation) and 3.05e-3 (rotation), measured here; the bounds are 1.5 times
/// these. 16 points 1.5 cells apart gave 1.45e-3 and 2.0e-3.
///
/// The far scene of `scripts/performance.sh` (16 circles of 4 µm, 300 µm box, 256²: 3.41
/// cells) with alternating loads: 15 constraint iterations with 12 points 1.78 cells apart;
/// 16 points 1.34 cells apart took 98 here and stalled at a residual of 8.6e-7 after 500 on
/// the scene's DEP loads (docs/hydrodynamics.md §11).
fn small_bodies(comm: &Comm) {
    let lone = [body(Arc::new(Circle::new(9e-6)), [75.0, 75.0], 0.0)];
    let lm = |r: usize, c: usize| LONE[r][c];
    let (t, r) = worst(comm, 64, HydroMethod::Interface, &lone, &lm, 9e-6);
    println!("lone circle, 64²: translation {t:.2e}, rotation {r:.2e}");
    assert!(t < 1.2e-3 && r < 4.5e-3, "lone circle at 64²: {t}, {r}");

    let s = SlabGrid::new(Grid::new(300e-6, 300e-6, 256, 256), comm, 5).unwrap();
    let sp = 300.0 / 5.0;
    let mut particles = vec![];
    let mut loads = vec![];
    for i in 1..=4 {
        for j in 1..=4 {
            let x = sp * i as f64;
            let y = sp * j as f64 + 0.37 * (x % 7.0);
            particles.push(body(Arc::new(Circle::new(4e-6)), [x, y], 0.0));
            let sign = if (i + j) % 2 == 0 { 1.0 } else { -1.0 };
            loads.push(([1e-9 * sign, 0.3e-9], 0.5e-9 * 4e-6 * sign));
        }
    }
    let mut solver =
        HydroSolver::new(&s, &fluid(FluidModel::Stokes), HydroOptions::default()).unwrap();
    let sol = solver.solve(comm, &particles, &loads).unwrap();
    println!(
        "16 circles of 3.41 cells: {} constraint iterations, residual {:.1e}",
        sol.iterations, sol.residual
    );
    assert!(
        sol.converged && sol.iterations <= 30,
        "16 circles of 3.41 cells: {} iterations",
        sol.iterations
    );
}

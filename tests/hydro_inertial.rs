//! Rigid particles in Navier–Stokes flow ([`InertialFlow`]): a cylinder towed by a constant
//! force from rest in a wide periodic channel.
//!
//! - Momentum: with no pressure gradient along the periodic channel (`net_flux = "free"`), the
//!   fluid's x-momentum (the fluid inside the marker ring carries the particle's) grows as
//!   `P(t) = F t` until the flow reaches the walls; the discrete sum obeys the same balance
//!   (spreading conserves force, `Σ G p = 0` on the periodic grid), so this checks the BDF2
//!   weights, the drive and the shift together.
//! - Time: the velocity at `t = τ = ρa²/μ` converges at second order in Δt (BDF2).
//! - Stiff limit: with `Δt ≫ τ` the step is the steady Stokes solve (L-stable scheme).

use decomposition::{Comm, Environment, Field};
use depsim::geometry::{Circle, Pose};
use depsim::grid::{Grid, SlabGrid};
use depsim::physics::hydrodynamics::inertial::InertialFlow;
use depsim::physics::hydrodynamics::{HydroOptions, HydroSolver};
use depsim::physics::{FluidModel, FluidParams, Particle};
use std::sync::Arc;

const MU: f64 = 1e-3;
const RHO: f64 = 1000.0;
const RADIUS: f64 = 8e-6;
const FORCE: f64 = 1e-9;
/// Cells per radius and radii per box side.
const A_CELLS: usize = 8;
const BOX_RADII: usize = 16;

fn tau() -> f64 {
    RHO * RADIUS * RADIUS / MU
}

fn setup(comm: &Comm) -> (SlabGrid, FluidParams, Particle) {
    let n = A_CELLS * BOX_RADII;
    let h = RADIUS / A_CELLS as f64;
    let grid = Grid::new(n as f64 * h, n as f64 * h, n, n);
    let slab = SlabGrid::new(grid, comm, 2).unwrap();
    let fluid = FluidParams::new(1e-4, 80.0, MU, RHO).with_model(FluidModel::NavierStokes);
    // Off the grid's symmetry lines on purpose.
    let p = Particle::new(
        Arc::new(Circle::new(RADIUS)),
        Pose::new(
            [0.5 * n as f64 * h + 0.3 * h, 0.5 * n as f64 * h - 0.2 * h],
            0.0,
        ),
        1e-5,
    );
    (slab, fluid, p)
}

/// x-momentum per unit depth of a u-face field, kg/s.
fn momentum(comm: &Comm, u: &Field, h: f64) -> f64 {
    let parts = u.column_sums(|x, _, _| x);
    RHO * h * h * comm.ordered_sum(&parts)
}

/// Tows the cylinder from rest (markers held in place: it moves 1e-7 radii) for `steps` of
/// `dt`; returns the velocity and fluid momentum after each step.
fn tow(comm: &Comm, steps: usize, dt: f64) -> Vec<(f64, f64)> {
    let (slab, fluid, p) = setup(comm);
    let mut hydro = HydroSolver::new(&slab, &fluid, HydroOptions::default()).unwrap();
    let mut flow = InertialFlow::new(&slab, &fluid);
    let rest = hydro.zeros();
    flow.seed(0.0, &rest.u, &rest.v);
    let ps = std::slice::from_ref(&p);
    (1..=steps)
        .map(|k| {
            let t = k as f64 * dt;
            let s = flow
                .solve(comm, &mut hydro, t, ps, &[([FORCE, 0.0], 0.0)])
                .unwrap();
            assert!(s.converged && s.rigidity_error < 1e-6, "step {k}: {s:?}");
            flow.commit(t);
            (s.velocities[0][0], momentum(comm, &s.u, slab.grid.h))
        })
        .collect()
}

/// MPI starts once per process: one test runs the three checks.
#[test]
fn towed_cylinder_in_navier_stokes_flow() {
    let env = Environment::init().unwrap();
    let comm = env.comm();
    towed_cylinder_gains_the_momentum_of_the_force(comm);
    start_up_velocity_converges_at_second_order_in_time(comm);
    long_steps_give_the_steady_stokes_velocity(comm);
}

fn towed_cylinder_gains_the_momentum_of_the_force(comm: &Comm) {
    let dt = tau() / 20.0;
    let out = tow(comm, 10, dt);
    for (k, (u, p)) in out.iter().enumerate() {
        let t = (k + 1) as f64 * dt;
        let ratio = p / (FORCE * t);
        println!(
            "t/τ = {:.3}: U = {u:.4e} m/s, P/(F t) − 1 = {:.2e}",
            t / tau(),
            ratio - 1.0
        );
        // Only the wall shear takes momentum: the walls are 8 radii away and by t = τ/2 the
        // vorticity has diffused 0.7 radii (measured: |P/(F t) − 1| ≤ 6e-11, growing with t).
        // A wrong BDF weight, drive sign or shift would be an O(1) error.
        assert!((ratio - 1.0).abs() < 1e-8, "t = {t}: P/(F t) = {ratio}");
    }
    // Accelerating, and far below the Stokes speed still.
    assert!(out.windows(2).all(|w| w[1].0 > w[0].0));
}

fn start_up_velocity_converges_at_second_order_in_time(comm: &Comm) {
    let u: Vec<f64> = [8usize, 16, 32]
        .iter()
        .map(|&n| tow(comm, n, tau() / n as f64).last().unwrap().0)
        .collect();
    let (d1, d2) = ((u[0] - u[1]).abs(), (u[1] - u[2]).abs());
    println!(
        "U(τ) = {u:?}, differences {d1:.3e}, {d2:.3e}, ratio {:.2}",
        d1 / d2
    );
    assert!(d2 < 1e-2 * u[2].abs(), "not converging: {u:?}");
    assert!(
        (3.0..5.5).contains(&(d1 / d2)),
        "ratio {} (second order: 4)",
        d1 / d2
    );
}

fn long_steps_give_the_steady_stokes_velocity(comm: &Comm) {
    let (slab, fluid, p) = setup(comm);
    let ps = std::slice::from_ref(&p);
    let loads = [([FORCE, 0.0], 0.0)];
    let mut hydro = HydroSolver::new(&slab, &fluid, HydroOptions::default()).unwrap();
    let stokes = hydro.solve(comm, ps, &loads).unwrap().velocities[0][0];
    let out = tow(comm, 4, 1e6 * tau());
    let last = out.last().unwrap().0;
    println!("Stokes U = {stokes:.6e}, after 4 steps of 1e6 τ: {last:.6e}");
    assert!(
        ((last - stokes) / stokes).abs() < 1e-5,
        "{last} vs {stokes}"
    );
}

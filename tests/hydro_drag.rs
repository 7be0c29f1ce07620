//! Drag on a cylinder translating midway between two plane walls, zero net flux, against
//! Faxén's series; torque on a rotating cylinder between the walls, converging. Both
//! couplings (interface and multiblob).
//!
//! Reference (drag): Faxén (1946), as quoted by Happel & Brenner, *Low Reynolds Number
//! Hydrodynamics* (1965), §7-4, and by Ben Richou, Ambari & Naciri, Chem. Eng. Sci. 59 (2004):
//! `F / (μ U) = 4π / (ln(1/k) − 0.9157 + 1.7244 k² − 1.7302 k⁴ + 2.4056 k⁶ − 4.5913 k⁸)`,
//! `k = a / l`, `2l` the wall gap.

use decomposition::{Comm, Environment};
use depsim::grid::{Grid, SlabGrid};
use depsim::physics::hydrodynamics::{HydroMethod, HydroOptions, HydroSolver};
use depsim::physics::{FluidParams, NetFlux, Particle};
use std::f64::consts::PI;

const MU: f64 = 1e-3;
const HEIGHT: f64 = 100e-6;

fn faxen(k: f64) -> f64 {
    let k2 = k * k;
    4.0 * PI
        / ((1.0 / k).ln() - 0.9157 + 1.7244 * k2 - 1.7302 * k2.powi(2) + 2.4056 * k2.powi(3)
            - 4.5913 * k2.powi(4))
}

/// Drag coefficient F/(μU) and torque coefficient τ/(μ Ω a²) on a channel `1.5 H x H` with
/// `ny` cells across.
fn coefficients(comm: &Comm, method: HydroMethod, ny: usize, k: f64) -> (f64, f64) {
    let grid = Grid::new(1.5 * HEIGHT, HEIGHT, 3 * ny / 2, ny);
    let slab = SlabGrid::new(grid, comm, 2).unwrap();
    let fluid = FluidParams::new(1e-4, 80.0, MU, 1000.0).with_net_flux(NetFlux::Zero);
    let a = k * HEIGHT / 2.0;
    let p = Particle::circle(a, [0.75 * HEIGHT, HEIGHT / 2.0], 1e-5);
    let opts = HydroOptions {
        method,
        ..Default::default()
    };
    let mut solver = HydroSolver::new(&slab, &fluid, opts).unwrap();
    let ps = std::slice::from_ref(&p);
    let f = 2e-9;
    let s = solver.solve(comm, ps, &[([f, 0.0], 0.0)]).unwrap();
    assert!(
        s.converged && s.rigidity_error < 1e-6,
        "{}",
        s.rigidity_error
    );
    // By symmetry about the mid-plane the cylinder neither drifts across nor spins.
    assert!(s.velocities[0][1].abs() < 1e-6 * s.velocities[0][0].abs());
    let drag = f / (MU * s.velocities[0][0]);
    let t = 1e-20;
    let s = solver.solve(comm, ps, &[([0.0, 0.0], t)]).unwrap();
    assert!(s.converged && s.rigidity_error < 1e-6);
    let torque = t / (MU * s.angular_velocities[0] * a * a);
    println!(
        "{method:?} ny {ny} k {k}: a = {:.1} cells, drag {drag:.4} (Faxén {:.4}, error {:+.3}%), torque {torque:.4}, {} iterations",
        a / slab.grid.h,
        faxen(k),
        100.0 * (drag / faxen(k) - 1.0),
        s.iterations
    );
    (drag, torque)
}

#[test]
fn cylinder_between_walls_matches_faxen_and_converges() {
    let env = Environment::init().unwrap();
    let comm = env.comm();
    for method in [HydroMethod::Interface, HydroMethod::Multiblob] {
        check(comm, method);
    }
    // The interface coupling at 12.8 cells per radius, k = 0.2: Faxén's four-decimal series
    // is itself good to ~2e-5 there (the body-fitted check in benchmarks/fem/validate.txt);
    // measured −7e-5.
    let d = coefficients(comm, HydroMethod::Interface, 128, 0.2).0;
    let err = d / faxen(0.2) - 1.0;
    assert!(
        err.abs() < 2e-4,
        "interface coupling: drag error {err} at a = 12.8 cells"
    );
}

fn check(comm: &Comm, method: HydroMethod) {
    // a/(H/2) from 0.05 to 0.4, at least 6.4 cells per radius: within 2% of Faxén.
    let (d128, t128) = coefficients(comm, method, 128, 0.2);
    for (ny, k, drag) in [
        (256, 0.05, None),
        (128, 0.1, None),
        (128, 0.2, Some(d128)),
        (64, 0.4, None),
    ] {
        let drag = drag.unwrap_or_else(|| coefficients(comm, method, ny, k).0);
        let err = drag / faxen(k) - 1.0;
        assert!(err.abs() < 0.02, "k = {k}, ny = {ny}: drag error {err}");
    }
    // Refinement: the drag error and the torque both converge.
    let (d32, t32) = coefficients(comm, method, 32, 0.2);
    let (d64, t64) = coefficients(comm, method, 64, 0.2);
    let e: Vec<f64> = [d32, d64, d128]
        .iter()
        .map(|d| (d / faxen(0.2) - 1.0).abs())
        .collect();
    assert!(e[2] < e[1] && e[1] < e[0], "drag errors {e:?}");
    let (dt1, dt2) = ((t64 - t32).abs(), (t128 - t64).abs());
    assert!(dt2 < 0.5 * dt1, "torque changes {dt1} then {dt2}");
    // The k → 0 limit is the unbounded 4π; the walls add a few per cent at k = 0.2.
    assert!(
        t128 > 4.0 * PI && t128 < 1.1 * 4.0 * PI,
        "torque coefficient {t128}"
    );
}

//! Two particles: the 6x6 mobility matrix (velocities per unit load) is symmetric and positive
//! definite (Lorentz reciprocity: to the solver tolerance for the multiblob coupling, whose
//! spreading is the transpose of its interpolation; converging at second order for the
//! interface coupling, whose discrete operator is not symmetric), markers move rigidly, and a
//! warm start from the previous solution cuts the constraint iterations.

use decomposition::Environment;
use depsim::geometry::{Ellipse, Pose};
use depsim::grid::{Grid, SlabGrid};
use depsim::physics::hydrodynamics::{HydroError, HydroMethod, HydroOptions, HydroSolver};
use depsim::physics::{FluidParams, Particle};
use nalgebra::{DMatrix, SymmetricEigen};
use std::sync::Arc;

#[test]
fn two_particle_mobility_is_symmetric_positive_definite_and_rigid() {
    let env = Environment::init().unwrap();
    let comm = env.comm();
    let a = check(comm, HydroMethod::Multiblob, 1);
    assert!(a < 1e-7, "multiblob mobility asymmetry {a}");
    // The interface coupling's asymmetry is a discretisation error: measured 1.4e-3 at 1 µm
    // cells (the ellipse's tip radius is 2.25 cells) and 2.8e-4 at 0.5 µm.
    let coarse = check(comm, HydroMethod::Interface, 1);
    let fine = check(comm, HydroMethod::Interface, 2);
    assert!(
        coarse < 3e-3 && fine < 6e-4,
        "asymmetry {coarse} then {fine}"
    );
    assert!(
        fine < coarse / 3.0,
        "asymmetry does not converge: {coarse} then {fine}"
    );
}

/// The checks on a 128 µm × 64 µm channel with `refine` × (128 × 64) cells; returns the
/// mobility's relative asymmetry.
fn check(comm: &decomposition::Comm, method: HydroMethod, refine: usize) -> f64 {
    let grid = Grid::new(128e-6, 64e-6, 128 * refine, 64 * refine);
    let slab = SlabGrid::new(grid, comm, 2).unwrap();
    let fluid = FluidParams::water();
    let particles = vec![
        Particle::circle(8e-6, [50e-6, 30e-6], 1e-5),
        Particle::new(
            Arc::new(Ellipse::new(9e-6, 4.5e-6)),
            Pose::new([72e-6, 38e-6], 0.7),
            1e-5,
        ),
    ];
    let opts = HydroOptions {
        method,
        rtol: 1e-10,
        stokes_rtol: 1e-12,
        ..Default::default()
    };
    let mut solver = HydroSolver::new(&slab, &fluid, opts).unwrap();
    // Generalised coordinates scaled by a length L so all entries share units (m/s per N/m).
    let (f0, len) = (1e-9, 8e-6);
    let mut m = DMatrix::<f64>::zeros(6, 6);
    for col in 0..6 {
        let mut loads = [([0.0, 0.0], 0.0); 2];
        let (k, c) = (col / 3, col % 3);
        if c < 2 {
            loads[k].0[c] = f0;
        } else {
            loads[k].1 = f0 * len;
        }
        let s = solver.solve(comm, &particles, &loads).unwrap();
        assert!(s.converged, "column {col}: residual {}", s.residual);
        assert!(
            s.rigidity_error < 1e-8,
            "column {col}: markers not rigid, {}",
            s.rigidity_error
        );
        for kk in 0..2 {
            m[(3 * kk, col)] = s.velocities[kk][0] / f0;
            m[(3 * kk + 1, col)] = s.velocities[kk][1] / f0;
            m[(3 * kk + 2, col)] = s.angular_velocities[kk] * len / f0;
        }
    }
    let asym = (&m - m.transpose()).abs().max() / m.abs().max();
    println!("{method:?}, {refine} × (128 × 64): mobility asymmetry {asym:.2e}");
    let eig = SymmetricEigen::new(0.5 * (&m + m.transpose())).eigenvalues;
    let (lo, hi) = (eig.min(), eig.max());
    println!("mobility eigenvalues in [{lo:.3e}, {hi:.3e}]");
    assert!(lo > 1e-6 * hi, "not positive definite: {eig}");

    // Warm start: the same loads again converge at once.
    let loads = [([f0, 0.0], 0.0), ([0.0, -f0], 0.0)];
    let cold = solver.solve(comm, &particles, &loads).unwrap();
    let warm = solver.solve(comm, &particles, &loads).unwrap();
    println!(
        "iterations cold {} warm {}",
        cold.iterations, warm.iterations
    );
    assert!(warm.iterations < cold.iterations);
    // A saved warm start restored into a fresh solver reproduces the warm solve bitwise.
    // One rank: its runs cover every marker.
    let saved = solver.warm_start(comm).expect("a warm start after a solve");
    let (markers, bodies) = (saved.lambda(), saved.bodies.clone());
    assert_eq!(markers.len(), 2 * saved.markers);
    assert_eq!(bodies.len(), 3 * particles.len());
    let again = solver.solve(comm, &particles, &loads).unwrap();
    let mut fresh = HydroSolver::new(&slab, &fluid, opts).unwrap();
    fresh.set_warm_start(&markers, &bodies);
    let restored = fresh.solve(comm, &particles, &loads).unwrap();
    assert_eq!(again.velocities, restored.velocities);
    assert_eq!(again.angular_velocities, restored.angular_velocities);

    // No load: no motion, no iterations.
    let rest = solver
        .solve(comm, &particles, &[([0.0, 0.0], 0.0); 2])
        .unwrap();
    assert_eq!(rest.iterations, 0);
    assert!(rest.velocities.iter().all(|v| v == &[0.0, 0.0]));

    // Bad input is an error naming the problem, not a panic.
    let err = solver.solve(comm, &particles, &loads[..1]).unwrap_err();
    assert!(
        matches!(
            err,
            HydroError::LoadCount {
                got: 1,
                particles: 2
            }
        ),
        "{err}"
    );
    let err = solver
        .solve(
            comm,
            &particles,
            &[([f64::NAN, 0.0], 0.0), ([0.0, 0.0], 0.0)],
        )
        .unwrap_err();
    assert!(matches!(err, HydroError::Load { particle: 0, .. }), "{err}");
    let mut outside = particles.clone();
    outside[0].body.pose.center[1] = 3e-6;
    let err = solver.solve(comm, &outside, &loads).unwrap_err();
    assert!(err.to_string().contains("particle 0"), "{err}");
    asym
}

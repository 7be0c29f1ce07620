//! Drag on a cylinder translating perpendicular to one plane wall, against Jeffrey & Onishi,
//! "The slow motion of a cylinder next to a plane wall", Q. J. Mech. Appl. Math. 34 (1981)
//! 129–137 (bipolar coordinates): `F / (μ U) = 4π / (α − tanh α)`, `cosh α = d/a`, d the
//! height of the centre above the wall, a the radius.
//!
//! Set-up: the bottom wall of a channel H = 40 a high, periodic length W = H (far wall and
//! periodic images change the drag by < 0.1%, measured here and in docs/hydrodynamics.md),
//! free net flux (zero anyway by the mirror symmetry about the vertical through the centre).
//! The 1 vs 2 rank comparison runs `examples/hydro_wall.rs` under mpirun.

use decomposition::{Comm, Environment};
use depsim::grid::{Grid, SlabGrid};
use depsim::physics::hydrodynamics::{HydroMethod, HydroOptions, HydroSolver};
use depsim::physics::{FluidParams, Particle};
use std::f64::consts::PI;

const MU: f64 = 1e-3;
const RADIUS: f64 = 10e-6;

fn jeffrey_onishi(d_over_a: f64) -> f64 {
    let alpha = d_over_a.acosh();
    4.0 * PI / (alpha - alpha.tanh())
}

/// Drag coefficient F/(μU) and the normal velocity (m/s, under a force of −1e-9 N/m) for a radius of `a_cells` cells, centre at `d_over_a` radii above
/// the wall, a channel `box_radii` radii high and long.
fn solve(
    comm: &Comm,
    method: HydroMethod,
    a_cells: usize,
    d_over_a: f64,
    box_radii: usize,
) -> (f64, f64) {
    let n = a_cells * box_radii;
    let h = RADIUS / a_cells as f64;
    let grid = Grid::new(n as f64 * h, n as f64 * h, n, n);
    let slab = SlabGrid::new(grid, comm, 2).unwrap();
    let fluid = FluidParams::new(1e-4, 80.0, MU, 1000.0);
    let p = Particle::circle(RADIUS, [0.5 * n as f64 * h, d_over_a * RADIUS], 1e-5);
    let opts = HydroOptions {
        method,
        ..Default::default()
    };
    let mut solver = HydroSolver::new(&slab, &fluid, opts).unwrap();
    let f = -1e-9;
    let s = solver
        .solve(comm, std::slice::from_ref(&p), &[([0.0, f], 0.0)])
        .unwrap();
    assert!(
        s.converged && s.rigidity_error < 1e-6,
        "residual {}, rigidity {}",
        s.residual,
        s.rigidity_error
    );
    let v = s.velocities[0][1];
    // Mirror symmetry: no drift along the wall, no spin.
    assert!(
        s.velocities[0][0].abs() < 1e-9 * v.abs(),
        "{:?}",
        s.velocities
    );
    assert!(s.angular_velocities[0].abs() * RADIUS < 1e-9 * v.abs());
    let drag = f / (MU * v);
    println!(
        "{method:?} d/a {d_over_a}, a = {a_cells} cells, {n}² cells: F/(μU) = {drag:.4} (Jeffrey–Onishi {:.4}, error {:+.3}%), {} iterations",
        jeffrey_onishi(d_over_a),
        100.0 * (drag / jeffrey_onishi(d_over_a) - 1.0),
        s.iterations
    );
    (drag, v)
}

fn drag(comm: &Comm, m: HydroMethod, a_cells: usize, d_over_a: f64, box_radii: usize) -> f64 {
    solve(comm, m, a_cells, d_over_a, box_radii).0
}

fn error(drag: f64, d_over_a: f64) -> f64 {
    drag / jeffrey_onishi(d_over_a) - 1.0
}

#[test]
fn reference_has_the_lubrication_and_far_field_limits() {
    // Gap ε → 0: α² ≈ 2ε/a, F → 3√2 π μU (a/ε)^{3/2} (2D squeeze film); next term O(ε/a).
    for eps in [1e-3f64, 1e-4] {
        let lub = 3.0 * 2f64.sqrt() * PI * eps.powf(-1.5);
        let r = jeffrey_onishi(1.0 + eps) / lub - 1.0;
        assert!(r.abs() < 2.0 * eps, "ε/a = {eps}: {r}");
    }
    // d ≫ a: α ≈ ln(2d/a), F → 4πμU / (ln(2d/a) − 1) (wall image system of a point force).
    for d in [1e2f64, 1e3] {
        let far = 4.0 * PI / ((2.0 * d).ln() - 1.0);
        let r = jeffrey_onishi(d) / far - 1.0;
        assert!(r.abs() < 10.0 / (d * d), "d/a = {d}: {r}");
    }
}

#[test]
fn cylinder_moving_normal_to_a_wall_matches_jeffrey_onishi_and_converges() {
    // The 2-rank run first: a process that has initialised MPI hands its MPI environment to
    // its children, and mpirun then fails.
    let two_ranks = velocity_on(2);
    let env = Environment::init().unwrap();
    let comm = env.comm();
    // Refinement at d/a = 2 (gap a): a = 4, 8, 16 cells.
    let (d8, v8) = solve(comm, HydroOptions::default().method, 8, 2.0, 40);
    // Same case on 1 rank (here) and 2 ranks (the example): bitwise equal.
    assert_eq!(two_ranks, format!("{v8:e}"), "2 ranks differ from 1 rank");
    for m in [HydroMethod::Interface, HydroMethod::Multiblob] {
        let d = [
            drag(comm, m, 4, 2.0, 40),
            drag(comm, m, 8, 2.0, 40),
            drag(comm, m, 16, 2.0, 40),
        ];
        let e: Vec<f64> = d.iter().map(|&x| error(x, 2.0).abs()).collect();
        assert!(e[2] < e[1] && e[1] < e[0], "{m:?}: errors {e:?}");
        assert!(e[1] < 0.02 && e[2] < 0.02, "{m:?}: errors {e:?}");
        // At least first order: each halving of h at least halves the change.
        let (c1, c2) = ((d[0] - d[1]).abs(), (d[1] - d[2]).abs());
        assert!(c2 < 0.5 * c1, "{m:?}: changes {c1} then {c2}");
        if m == HydroMethod::Interface {
            // Second order (measured: errors −0.91%, −0.25%, −0.061%; changes shrink by 3.4).
            assert!(e[1] < 5e-3 && e[2] < 1e-3, "errors {e:?}");
            assert!(c2 < 0.4 * c1, "changes {c1} then {c2}");
        }
        // Closer (gap a/2) and farther (gap 2a): within 2% at the stated resolutions.
        for (a, dd) in [(12, 1.5), (8, 3.0)] {
            let err = error(drag(comm, m, a, dd, 40), dd);
            assert!(
                err.abs() < 0.02,
                "{m:?}: d/a = {dd}, a = {a} cells: error {err}"
            );
        }
        // The box: doubling H and W changes the drag by much less than the 2% tolerance.
        let big = drag(comm, m, 4, 3.0, 80);
        let small = drag(comm, m, 4, 3.0, 40);
        let change = (small / big - 1.0).abs();
        assert!(
            change < 1e-3,
            "{m:?}: box 40 a → 80 a changes the drag by {change}"
        );
    }
    let _ = d8;
}

/// The normal velocity printed by `hydro_wall 8 2` on `ranks` ranks (the cylinder straddles
/// the slab boundary at x = W/2 on 2 ranks).
fn velocity_on(ranks: usize) -> String {
    let mut cmd = testing::mpirun(ranks, &testing::example("hydro_wall"));
    cmd.args(["8", "2"]);
    let text = testing::stdout_of(&mut cmd, &format!("{ranks} ranks"));
    // The printed shortest round-trip form: equal strings are equal f64 bits.
    let key = "\"velocity_y\":";
    let start = text
        .find(key)
        .unwrap_or_else(|| panic!("{ranks} ranks printed {text:?}"))
        + key.len();
    let len = text[start..].find(',').expect("more fields follow");
    text[start..start + len].to_string()
}

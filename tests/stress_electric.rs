//! Stress tests of the electric solve: conductivity contrasts from 1e-6 to 1e6 on both sides of
//! the fluid (including a pair of a near-perfect conductor and a near-perfect insulator) against
//! the independent multipole solution, and a 10:1 ellipse just resolved by the grid (2 cells
//! across its semi-minor axis at 256²) against the closed-form torque.

mod electric_common;

use decomposition::{Comm, Environment};
use depsim::geometry::Ellipse;
use depsim::geometry::Pose;
use depsim::grid::{Grid, SlabGrid};
use depsim::physics::electrostatics::{solve_forces, ElectricOptions};
use depsim::physics::multipole::{Cylinder, MultipoleSolution};
use depsim::physics::Particle;
use electric_common::*;
use std::f64::consts::PI;
use std::sync::Arc;

fn norm(v: [f64; 2]) -> f64 {
    v[0].hypot(v[1])
}

/// The 2c-like pair (unit box, radii 0.06 and 0.03, d = 0.1417 at 45°) with particle
/// conductivities `sp` in a unit-conductivity fluid, the multipole solution imposed on the
/// box sides: the largest relative error of the contour forces and the interface iterations.
fn pair_error(comm: &Comm, n: usize, sp: [f64; 2]) -> (f64, usize) {
    let (d, th) = (2.125 / 15.0, PI / 4.0);
    let c = [0.5013, 0.4987];
    let centres = [
        [c[0] - 0.5 * d * th.cos(), c[1] - 0.5 * d * th.sin()],
        [c[0] + 0.5 * d * th.cos(), c[1] + 0.5 * d * th.sin()],
    ];
    let radii = [0.9 / 15.0, 0.45 / 15.0];
    let cylinders: Vec<Cylinder> = (0..2)
        .map(|i| Cylinder {
            center: centres[i],
            radius: radii[i],
            conductivity: sp[i],
        })
        .collect();
    let mp = Arc::new(MultipoleSolution::solve(&cylinders, 1.0, [1.0, 0.0], 30));
    let fl = fluid(1.0, 1.0);
    let eps = fl.permittivity();
    let ps: Vec<Particle> = (0..2)
        .map(|i| circle(centres[i], radii[i], sp[i]))
        .collect();
    let grid = Grid::new(1.0, 1.0, n, n);
    let slab = SlabGrid::new(grid, comm, 5).unwrap();
    let m2 = mp.clone();
    let opts = ElectricOptions {
        exact_boundary: Some(Arc::new(move |x| m2.potential(x))),
        ..Default::default()
    };
    let sol = solve_forces(&slab, comm, &electrodes(0.0, 0.0), &fl, &ps, opts).unwrap();
    let mut err = 0.0f64;
    for k in 0..2 {
        let r = mp.force_torque(k, eps, 512).0;
        let f = sol.forces[k].contour_force;
        assert!(f[0].is_finite() && f[1].is_finite(), "{sp:?}: force {f:?}");
        err = err.max(norm([f[0] - r[0], f[1] - r[1]]) / norm(r));
    }
    (err, sol.iterations)
}

/// MPI is initialised once per process: one test runs both checks.
#[test]
fn electric_stress() {
    let env = Environment::init().unwrap();
    let comm = env.comm();
    extreme_contrasts_match_the_multipole_reference(comm);
    thin_ellipse_converges(comm);
}

fn extreme_contrasts_match_the_multipole_reference(comm: &Comm) {
    for sp in [
        [1e-6, 1e-6],
        [1e6, 1e6],
        [1e6, 1e-6],
        [1e-6, 1e6],
        [1e-3, 1e3],
    ] {
        let (err, its) = pair_error(comm, 256, sp);
        println!("contrast {sp:?}: contour force error {err:.2e}, {its} interface iterations");
        // Measured 0.16–0.52% (6 iterations) against 0.15–0.33% for σp/σf = 0.1
        // (tests/electric_forces.rs): the extreme contrasts (|K| → 1) stay within 1%, and the
        // interface solve converges without iteration growth.
        assert!(err < 0.01, "{sp:?}: error {err}");
        assert!(its <= 12, "{sp:?}: {its} interface iterations");
    }
}

/// Torque on an isolated ellipse (semi-axes `a`, `b`, major axis at `alpha` to the field `E0 x̂`)
/// in the unbounded DC problem: uniform interior field `E_i = E0_i / (1 + L_i (s − 1))` with
/// depolarisation factors `L_a = b/(a+b)`, `L_b = a/(a+b)`, `s = σp/σf`, dipole
/// `p_i = ε π a b (s − 1) E_i`, torque `p × E0`.
fn ellipse_torque(eps: f64, a: f64, b: f64, alpha: f64, s: f64) -> f64 {
    let (ea, eb) = (alpha.cos(), -alpha.sin());
    let area = PI * a * b;
    let pa = eps * area * (s - 1.0) * ea / (1.0 + b / (a + b) * (s - 1.0));
    let pb = eps * area * (s - 1.0) * eb / (1.0 + a / (a + b) * (s - 1.0));
    pa * eb - pb * ea
}

/// A 10:1 ellipse (semi-axes 20 and 2 cells at 256²) at 30° to a uniform field, less conductive
/// than the fluid by 1e3: the electro-orientation torque converges at second order to the
/// closed-form torque of the unbounded problem (the box's images account for ≲ 1%).
fn thin_ellipse_converges(comm: &Comm) {
    let fl = fluid(1.0, 1.0);
    let (a, b, alpha, s) = (20.0 / 256.0, 2.0 / 256.0, 30f64.to_radians(), 1e-3);
    let exact = ellipse_torque(fl.permittivity(), a, b, alpha, s);
    let cells = [256, 512, 1024];
    let mut torques = vec![];
    for n in cells {
        let grid = Grid::new(1.0, 1.0, n, n);
        let slab = SlabGrid::new(grid, comm, 5).unwrap();
        let p = Particle::new(
            Arc::new(Ellipse::new(a, b)),
            Pose::new([0.5031, 0.4977], alpha),
            s,
        );
        let opts = ElectricOptions {
            exact_boundary: Some(Arc::new(|x: [f64; 2]| -x[0])),
            ..Default::default()
        };
        let sol = solve_forces(&slab, comm, &electrodes(0.0, 0.0), &fl, &[p], opts).unwrap();
        let f = &sol.forces[0];
        assert!(f.torque.is_finite() && norm(f.contour_force).is_finite());
        println!(
            "10:1 ellipse n = {n}: torque {:.5e} (closed form {exact:.5e}, error {:.2e}), {} iterations",
            f.torque,
            (f.torque - exact).abs() / exact.abs(),
            sol.iterations
        );
        torques.push(f.torque);
    }
    let order = ((torques[1] - torques[0]) / (torques[2] - torques[1]))
        .abs()
        .log2();
    let err = (torques[2] - exact).abs() / exact.abs();
    // Measured: torques −1.1858, −1.2807, −1.3079 ε E0² a² against −1.3306 (order 1.8; 1.7% at
    // 1024²).
    println!("10:1 ellipse: observed order {order:.2}, error at 1024² {err:.2e}");
    assert!(
        order > 1.5,
        "torque not converging at second order: {torques:?}"
    );
    assert!(
        err < 0.03,
        "torque {:.5e} vs closed form {exact:.5e}",
        torques[2]
    );
}

//! A mixed pair's time-averaged AC forces and torques against the complex multipole solution
//! (src/physics/multipole.rs), imposed on the box sides as exact data for both parts of the
//! amplitude (`exact_boundary`, `exact_boundary_im`), so that it is the exact solution in the
//! box: case 2c's geometry with a bead and a less conductive particle below, near and above
//! the bead's crossover.

mod electric_common;

use decomposition::{Comm, Environment};
use depsim::grid::{Grid, SlabGrid};
use depsim::physics::ac::clausius_mossotti;
use depsim::physics::ac::reference::{BEAD, FLUID, LESS_CONDUCTIVE};
use depsim::physics::electrostatics::{solve_forces, ElectricOptions};
use depsim::physics::multipole::{AcCylinder, MultipoleSolution};
use depsim::physics::Particle;
use electric_common::{circle, electrodes, fluid, observed_order};
use std::sync::Arc;
use std::time::Instant;

const W: f64 = 150e-6;
/// Case 2c: r = 9 and 4.5 µm, centres 22 µm apart at 45° about the box centre.
const CENTRES: [[f64; 2]; 2] = [[67.221825e-6, 67.221825e-6], [82.778175e-6, 82.778175e-6]];
const RADII: [f64; 2] = [9e-6, 4.5e-6];
const GRIDS: [usize; 3] = [128, 256, 512];

/// Errors of one solve against the reference: per load kind (contour force, surface force,
/// surface torque, contour torque) the worst over both particles, forces relative to the
/// reference force's magnitude and torques relative to it times the particle's radius.
fn errors(got: &[[f64; 6]], reference: &[([f64; 2], f64)]) -> [f64; 4] {
    let mut e = [0.0f64; 4];
    for (k, (g, (f, t))) in got.iter().zip(reference).enumerate() {
        let fn_ = f[0].hypot(f[1]);
        e[0] = e[0].max((g[0] - f[0]).hypot(g[1] - f[1]) / fn_);
        e[1] = e[1].max((g[2] - f[0]).hypot(g[3] - f[1]) / fn_);
        e[2] = e[2].max((g[4] - t).abs() / (fn_ * RADII[k]));
        e[3] = e[3].max((g[5] - t).abs() / (fn_ * RADII[k]));
    }
    e
}

/// Solver loads `[contour F, surface F, surface T, contour T]` per particle at `n`² with the
/// multipole amplitude imposed on the box.
fn solver_loads(
    comm: &Comm,
    n: usize,
    f: f64,
    mp: &Arc<MultipoleSolution>,
    ps: &[Particle],
) -> Vec<[f64; 6]> {
    let slab = SlabGrid::new(Grid::new(W, W, n, n), comm, 5).unwrap();
    let (re, im) = (mp.clone(), mp.clone());
    // Poisson tolerance above the round-off floor 1e-16 N² at 512² (docs/electric.md §1).
    let opts = ElectricOptions {
        rtol: 1e-9,
        poisson_rtol: 1e-10,
        exact_boundary: Some(Arc::new(move |x| re.potential(x))),
        exact_boundary_im: Some(Arc::new(move |x| im.potential_im(x))),
        ..ElectricOptions::default()
    };
    let fl = fluid(FLUID.conductivity, FLUID.relative_permittivity);
    let el = electrodes(0.0, 0.0).at_frequency(f);
    solve_forces(&slab, comm, &el, &fl, ps, opts)
        .unwrap()
        .forces
        .iter()
        .map(|p| {
            let (c, s) = (p.contour_force, p.force);
            [c[0], c[1], s[0], s[1], p.torque, p.contour_torque]
        })
        .collect()
}

/// `exact_boundary_im` is rejected in DC, where there is no imaginary part to impose it on.
fn imaginary_data_need_an_ac_field(comm: &Comm) {
    let slab = SlabGrid::new(Grid::new(W, W, 32, 32), comm, 5).unwrap();
    let opts = ElectricOptions {
        exact_boundary: Some(Arc::new(|x: [f64; 2]| x[0])),
        exact_boundary_im: Some(Arc::new(|x: [f64; 2]| x[1])),
        ..ElectricOptions::default()
    };
    let fl = fluid(FLUID.conductivity, FLUID.relative_permittivity);
    let err = solve_forces(&slab, comm, &electrodes(0.0, 0.0), &fl, &[], opts)
        .err()
        .expect("DC with exact_boundary_im must fail");
    assert!(err.to_string().contains("exact_boundary_im"), "{err}");
}

#[test]
fn mixed_pair_matches_the_complex_multipole_solution() {
    let env = Environment::init().unwrap();
    let comm = env.comm();
    imaginary_data_need_an_ac_field(comm);
    let materials = [BEAD, LESS_CONDUCTIVE];
    let eps = fluid(FLUID.conductivity, FLUID.relative_permittivity).permittivity();
    // The electrodes' field, φ = x/W + const: E0 = −1/W along x.
    let e0 = [-1.0 / W, 0.0];
    for f in [1e4, 2.24e5, 1e6] {
        let cylinders: Vec<AcCylinder> = (0..2)
            .map(|k| AcCylinder {
                center: CENTRES[k],
                radius: RADII[k],
                factor: clausius_mossotti(materials[k].admittivity(f), FLUID.admittivity(f)),
            })
            .collect();
        let mp = Arc::new(MultipoleSolution::solve_ac(&cylinders, e0, 30));
        let reference: Vec<([f64; 2], f64)> =
            (0..2).map(|k| mp.mean_force_torque(k, eps, 512)).collect();
        println!(
            "{f:.3e} Hz: K = {:.4}, {:.4}; multipole residual {:.1e} after {} sweeps",
            cylinders[0].factor, cylinders[1].factor, mp.residual, mp.sweeps
        );
        for (k, (fr, t)) in reference.iter().enumerate() {
            println!(
                "  reference {k}: F = ({:.5e}, {:.5e}) N/m, T = {t:.5e} N m/m",
                fr[0], fr[1]
            );
        }
        let ps: Vec<Particle> = (0..2)
            .map(|k| {
                circle(CENTRES[k], RADII[k], materials[k].conductivity)
                    .with_permittivity(materials[k].relative_permittivity)
            })
            .collect();
        let mut errs = vec![];
        for n in GRIDS {
            let t0 = Instant::now();
            let got = solver_loads(comm, n, f, &mp, &ps);
            let e = errors(&got, &reference);
            println!(
                "  {n}²: contour F {:.2e}, surface F {:.2e}, surface T {:.2e}, contour T {:.2e} ({:.1} s)",
                e[0],
                e[1],
                e[2],
                e[3],
                t0.elapsed().as_secs_f64()
            );
            errs.push(e);
        }
        let orders: Vec<f64> = (0..4)
            .map(|i| observed_order(&GRIDS, &errs.iter().map(|e| e[i]).collect::<Vec<_>>()))
            .collect();
        println!("  observed orders {orders:.2?}");
        for (i, name) in NAMES.iter().enumerate() {
            let e: Vec<f64> = errs.iter().map(|e| e[i]).collect();
            assert!(
                e.windows(2).all(|w| w[1] < w[0]) && orders[i] > MIN_ORDER[i],
                "{f} Hz {name}: not converging, errors {e:?}, order {:.2}",
                orders[i]
            );
            assert!(
                e[2] < FINEST[i],
                "{f} Hz {name}: {:.2e} at 512² (bound {:.0e})",
                e[2],
                FINEST[i]
            );
        }
    }
}

const NAMES: [&str; 4] = ["contour F", "surface F", "surface T", "contour T"];
/// Measured least-squares orders over 128², 256², 512², lowest of the three frequencies:
/// contour F 1.50 (10 kHz; 1.86 and 2.39 at 224 kHz and 1 MHz), surface F 2.44, surface T
/// 2.44, contour T 2.49.
const MIN_ORDER: [f64; 4] = [1.2, 2.0, 2.0, 2.0];
/// Measured at 512², worst of the three frequencies (all at 224 kHz, where the force is
/// smallest: |F| = 4.2e-9 N/m against 2.1e-8 and 2.5e-8): contour F 1.64e-3, surface F
/// 1.65e-2, surface T 1.08e-3, contour T 3.46e-3 (torques relative to |F| a); about twice that.
const FINEST: [f64; 4] = [3e-3, 3e-2, 2e-3, 6e-3];

//! AC electrostatics through the complex path: the low- and high-frequency limits against
//! the DC solver, and a lone cylinder's induced dipole and crossover against the analytic 2D
//! Clausius–Mossotti factor (src/physics/ac.rs).

mod electric_common;

use decomposition::{Comm, Environment};
use depsim::grid::{Grid, SlabGrid};
use depsim::physics::ac::reference::{BEAD, FLUID as WATER};
use depsim::physics::ac::{clausius_mossotti, crossover};
use depsim::physics::electrostatics::{
    solve_forces, ElectricOptions, ElectricSolver, PotentialSolution,
};
use depsim::physics::{ElectricParams, FluidParams, Particle};
use electric_common::{circle, electrodes, fluid};
use num_complex::Complex64;

const W: f64 = 150e-6;

/// Tight solves, so that the limits compare the discretisations, not the iterations.
fn tight() -> ElectricOptions {
    ElectricOptions {
        rtol: 1e-10,
        poisson_rtol: 1e-11,
        ..ElectricOptions::default()
    }
}

/// The pair of case 2c's geometry, with permittivities.
fn pair(s1: f64, s2: f64, e1: f64, e2: f64) -> Vec<Particle> {
    vec![
        circle([70e-6, 72e-6], 9e-6, s1).with_permittivity(e1),
        circle([86e-6, 84e-6], 4.5e-6, s2).with_permittivity(e2),
    ]
}

fn loads(
    comm: &Comm,
    n: usize,
    el: &ElectricParams,
    fl: &FluidParams,
    ps: &[Particle],
) -> Vec<[f64; 3]> {
    let slab = SlabGrid::new(Grid::new(W, W, n, n), comm, 5).unwrap();
    solve_forces(&slab, comm, el, fl, ps, tight())
        .unwrap()
        .forces
        .iter()
        .map(|f| [f.contour_force[0], f.contour_force[1], f.torque])
        .collect()
}

/// Largest difference of the force components relative to the largest force, and of the
/// torques relative to the largest force times the larger radius.
fn deviation(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    let fmax = b.iter().map(|f| f[0].hypot(f[1])).fold(0.0, f64::max);
    a.iter()
        .zip(b)
        .map(|(x, y)| {
            let df = (x[0] - y[0]).abs().max((x[1] - y[1]).abs()) / fmax;
            df.max((x[2] - y[2]).abs() / (fmax * 9e-6))
        })
        .fold(0.0, f64::max)
}

fn half(a: &[[f64; 3]]) -> Vec<[f64; 3]> {
    a.iter().map(|f| f.map(|v| 0.5 * v)).collect()
}

/// ω → 0: the time-averaged loads are half the DC loads with the same conductivities. At
/// 1 mHz the admittivities' imaginary parts are 1e-11 of the real ones, so the difference is
/// the solver tolerance's.
fn low_frequency_limit(comm: &Comm) {
    let fl = fluid(1e-4, 80.0);
    let ps = pair(1e-3, 1e-5, 2.5, 2.5);
    let dc = loads(comm, 96, &electrodes(-0.5, 0.5), &fl, &ps);
    let ac = loads(
        comm,
        96,
        &electrodes(-0.5, 0.5).at_frequency(1e-3),
        &fl,
        &ps,
    );
    let d = deviation(&ac, &half(&dc));
    println!("low-frequency limit: {d:e}");
    assert!(d < 1e-8, "ω → 0: {d:e} from half the DC loads");
}

/// ω → ∞: half the DC loads with the conductivities replaced by the permittivities. The
/// conductivities' share of the admittivities is σ/(ωε) ≤ 7.2e-7 at 1 GHz here, below 1e-6 as
/// required of the limit.
fn high_frequency_limit(comm: &Comm) {
    let f = 1e9;
    let fl = fluid(1e-8, 80.0);
    let ps = pair(1e-7, 1e-9, 2.5, 10.0);
    let ratio = 1e-7 / (std::f64::consts::TAU * f * 2.5 * depsim::physics::EPSILON_0);
    assert!(ratio < 1e-6, "{ratio:e}");
    let ac = loads(comm, 96, &electrodes(-0.5, 0.5).at_frequency(f), &fl, &ps);
    let eps = pair(2.5, 10.0, 2.5, 10.0);
    let dc = loads(comm, 96, &electrodes(-0.5, 0.5), &fluid(80.0, 80.0), &eps);
    let d = deviation(&ac, &half(&dc));
    println!("high-frequency limit: {d:e} (σ/ωε ≤ {ratio:e})");
    assert!(
        d < 1e-6,
        "ω → ∞: {d:e} from half the DC loads with the permittivities"
    );
}

/// The lone cylinder's dipole factor from the jumps: outside, `φ̂ = −E₀ x (1 − K a²/r²)`
/// gives `q̂ = [∂_n φ̂] = −2 K E₀ cos θ`, so `K = −∮ q̂ (x − c) ds / (2π E₀ a²)`.
fn dipole_factor(sol: &PotentialSolution, c: f64, a: f64, e0: f64) -> Complex64 {
    let geo = &sol.geometry;
    let im = sol.imaginary.as_ref().expect("an AC solve");
    let mut sum = Complex64::new(0.0, 0.0);
    for (i, f) in geo.fits.iter().enumerate() {
        let mk = &geo.control(f.particle).markers.markers[f.index];
        sum += Complex64::new(sol.q[i], im.q[i]) * mk.weight * (mk.x[0] - c);
    }
    -sum / (std::f64::consts::TAU * e0 * a * a)
}

/// A lone r = 4.5 µm bead (σ 1e-3, ε 2.5) in fluid of 1e-4 S/m, ε 80, at the centre of a
/// 300 µm box, where the electrodes' images change its dipole by a few times (a/W)² ≈ 2e-4:
/// `K(ω)` across its crossover at 224 kHz, converging at second order, and `Re K` ≈ 0 at the
/// analytic crossover.
fn lone_cylinder_dipole(comm: &Comm) {
    let (w, a) = (300e-6, 4.5e-6);
    let (fluid_m, bead) = (WATER, BEAD);
    let fc = crossover(bead, fluid_m, 0.5).unwrap();
    let fl = fluid(fluid_m.conductivity, fluid_m.relative_permittivity);
    let e0 = 1.0 / w;
    let freqs = [1e4, 0.3 * fc, fc, 3.0 * fc, 1e8];
    let mut errors = vec![];
    for n in [128, 256] {
        let slab = SlabGrid::new(Grid::new(w, w, n, n), comm, 5).unwrap();
        let mut worst: f64 = 0.0;
        for &f in &freqs {
            let el = ElectricParams::dc(-0.5, 0.5).at_frequency(f);
            let p = circle([0.5 * w, 0.5 * w], a, bead.conductivity)
                .with_permittivity(bead.relative_permittivity);
            let mut s = ElectricSolver::new(&slab, comm, &el, &fl, tight()).unwrap();
            let sol = s.solve_potential(comm, &[p]).unwrap();
            // The applied field is −(φ_R − φ_L)/W along x: E₀ = −1/W, so −E₀ x = x/W.
            let k = dipole_factor(&sol, 0.5 * w, a, -e0);
            let exact = clausius_mossotti(bead.admittivity(f), fluid_m.admittivity(f));
            let err = (k - exact).norm() / exact.norm();
            println!("{n}² f = {f:.4e} Hz: K = {k:.6} exact {exact:.6}, error {err:.2e}");
            worst = worst.max(err);
            if f == fc {
                // At the crossover Re K is zero; its computed value is bounded by the error.
                assert!(k.re.abs() < 2.0 * err * exact.norm() + 1e-3, "{k}");
            }
        }
        errors.push(worst);
    }
    println!("dipole factor error {errors:?}");
    // Measured: 1.06e-2 and 2.85e-3 at 128² and 256² (a = 1.9 and 3.8 cells), order 1.9;
    // at 512² 1.1e-3, where the box's share (≈ 4e-4) shows (docs/electric.md, "AC fields").
    assert!(errors[0] < 1.5e-2 && errors[1] < 4e-3, "{errors:?}");
    assert!(errors[1] < 0.3 * errors[0], "not second order: {errors:?}");
}

/// The crossover of a lone cylinder found from the solver's `Re K` sign change (a secant step
/// in log f between 0.95 and 1.05 of it; the step's own error is 2e-4) against
/// `ω_c = √((σ_p² − σ_f²)/(ε_f² − ε_p²))`, at 256² in the 300 µm box (a = 3.8 cells). In the
/// 150 µm box, a = 9 µm, the electrodes' images move it by 1.0% (measured 221.3 kHz).
fn lone_cylinder_crossover(comm: &Comm) {
    let (w, a) = (300e-6, 4.5e-6);
    let (fluid_m, bead) = (WATER, BEAD);
    let fc = crossover(bead, fluid_m, 0.5).unwrap();
    let fl = fluid(fluid_m.conductivity, fluid_m.relative_permittivity);
    let slab = SlabGrid::new(Grid::new(w, w, 256, 256), comm, 5).unwrap();
    let re_k = |f: f64| {
        let el = ElectricParams::dc(-0.5, 0.5).at_frequency(f);
        let p = circle([0.5 * w, 0.5 * w], a, bead.conductivity)
            .with_permittivity(bead.relative_permittivity);
        let mut s = ElectricSolver::new(&slab, comm, &el, &fl, tight()).unwrap();
        let sol = s.solve_potential(comm, &[p]).unwrap();
        dipole_factor(&sol, 0.5 * w, a, -1.0 / w).re
    };
    let (f0, f1) = (0.95 * fc, 1.05 * fc);
    let (r0, r1) = (re_k(f0), re_k(f1));
    assert!(r0 > 0.0 && r1 < 0.0, "Re K must change sign: {r0} {r1}");
    // Re K is smooth in log f: one secant step in log f.
    let lf = f0.ln() + (f1.ln() - f0.ln()) * r0 / (r0 - r1);
    let found = lf.exp();
    println!("crossover {found:.1} Hz, analytic {fc:.1} Hz");
    assert!((found / fc - 1.0).abs() < 0.01, "{found} vs {fc}");
}

#[test]
fn ac_limits_dipole_and_crossover() {
    let env = Environment::init().unwrap();
    let comm = env.comm();
    low_frequency_limit(comm);
    high_frequency_limit(comm);
    lone_cylinder_dipole(comm);
    lone_cylinder_crossover(comm);
}

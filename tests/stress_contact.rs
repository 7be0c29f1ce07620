//! Near contact. (a) Two circles along the field with surface gaps from 8 cells down to a tenth
//! of a cell, and a circle as close to a wall, through the library API: the electric solve
//! against the unbounded multipole solution (imposed on the box sides) where it accepts the
//! gap, a clear refusal below its stated limit (2 cells between particles, 3 to the box sides);
//! the rigid-body Stokes solve, squeezing the pair (and the circle against the wall): by the
//! multiblob coupling at every gap, by the interface coupling down to its limits (1 cell
//! between boundaries, 2 to a wall) and a clear refusal below: converged, rigid, finite, the
//! approach slowing as the gap closes. (b) `depsim run` on
//! a strongly attracting pair (a 10x field) started at the least gap the scene checker
//! allows: a raised repulsion keeps them apart; the default one loses, and the run stops at
//! the solver's 2-cell limit naming the pair. (c) A chain of four circles 2.05 cells apart
//! along the field: forces against the multipole solution; `depsim velocities` on such a
//! chain: converged, finite, the repulsion pushing the chain apart symmetrically.

use testing::Bounded;
mod electric_common;

use decomposition::{Comm, Environment};
use depsim::grid::{Grid, SlabGrid};
use depsim::physics::electrostatics::{solve_forces, ElectricError, ElectricOptions};
use depsim::physics::hydrodynamics::{HydroError, HydroMethod, HydroOptions, HydroSolver};
use depsim::physics::multipole::{Cylinder, MultipoleSolution};
use depsim::physics::Particle;
use electric_common::*;
use std::sync::Arc;

fn norm(v: [f64; 2]) -> f64 {
    v[0].hypot(v[1])
}

/// Unit box, 128² cells (h = 1/128); circles of radius 0.06 (7.7 cells) in a
/// unit-conductivity fluid, unit field along x.
const N: usize = 128;
const RADIUS: f64 = 0.06;

/// Contour forces on `circles` (centre, conductivity) with the multipole solution imposed on
/// the box sides; `Err` as the solver refuses. Returns the largest force error relative to
/// the largest reference force, the interface iterations and the reference forces.
fn electric_vs_multipole(
    comm: &Comm,
    n: usize,
    circles: &[([f64; 2], f64)],
) -> Result<(f64, usize, Vec<[f64; 2]>), ElectricError> {
    let cyl: Vec<Cylinder> = circles
        .iter()
        .map(|&(center, conductivity)| Cylinder {
            center,
            radius: RADIUS,
            conductivity,
        })
        .collect();
    // Close gaps need many multipoles: 120 orders reach round-off at a 2-cell gap.
    let mp = Arc::new(MultipoleSolution::solve(&cyl, 1.0, [1.0, 0.0], 120));
    let fl = fluid(1.0, 1.0);
    let ps: Vec<Particle> = circles.iter().map(|&(c, s)| circle(c, RADIUS, s)).collect();
    let slab = SlabGrid::new(Grid::new(1.0, 1.0, n, n), comm, 5).unwrap();
    let m2 = mp.clone();
    let opts = ElectricOptions {
        exact_boundary: Some(Arc::new(move |x| m2.potential(x))),
        ..Default::default()
    };
    let sol = solve_forces(&slab, comm, &electrodes(0.0, 0.0), &fl, &ps, opts)?;
    let refs: Vec<[f64; 2]> = (0..ps.len())
        .map(|k| mp.force_torque(k, fl.permittivity(), 1024).0)
        .collect();
    let scale = refs.iter().map(|&r| norm(r)).fold(0.0, f64::max);
    let mut err = 0.0f64;
    for (k, r) in refs.iter().enumerate() {
        let f = sol.forces[k].contour_force;
        assert!(norm(f).is_finite(), "force {k} not finite: {f:?}");
        err = err.max(norm([f[0] - r[0], f[1] - r[1]]) / scale);
    }
    Ok((err, sol.iterations, refs))
}

/// Two circles along the field, surface gap `gap` cells, centred off the grid lines.
fn pair(gap: f64, sigma: f64) -> Vec<([f64; 2], f64)> {
    let d = 2.0 * RADIUS + gap / N as f64;
    let c = [0.5013, 0.4987];
    vec![
        ([c[0] - 0.5 * d, c[1]], sigma),
        ([c[0] + 0.5 * d, c[1]], sigma),
    ]
}

fn electric_near_contact(comm: &Comm) {
    for sigma in [1e-3, 1e3] {
        for gap in [8.0, 4.0, 3.0, 2.05] {
            let (err, its, refs) = electric_vs_multipole(comm, N, &pair(gap, sigma)).unwrap();
            println!(
                "electric pair σp/σf = {sigma:e}, gap {gap} cells: force error {err:.2e} of \
                 |F| = {:.4e}, {its} interface iterations",
                norm(refs[0])
            );
            // Measured (with the discrete-charge interface row, docs/electric.md §1): ≤ 0.6%
            // from 4 cells up except the conducting pair at 4 cells, 1.3% (0.65% with the
            // earlier flux row); at 3 cells 0.9% (insulating) and 3.5% (conducting); at 2.05
            // cells 2.6% and 14%. The conducting pair concentrates the field in the gap, which
            // 2 cells resolve poorly.
            let tol = match gap {
                g if g >= 8.0 => 0.01,
                g if g >= 4.0 && sigma < 1.0 => 0.01,
                g if g >= 4.0 => 0.02,
                g if g >= 3.0 => 0.05,
                _ if sigma < 1.0 => 0.05,
                _ => 0.2,
            };
            assert!(err < tol, "σ {sigma}, gap {gap}: error {err}");
            // Measured 5–8 iterations.
            assert!(its <= 16, "σ {sigma}, gap {gap}: {its} iterations");
        }
        for gap in [1.9, 1.0, 0.5, 0.25, 0.1] {
            match electric_vs_multipole(comm, N, &pair(gap, sigma)) {
                Err(ElectricError::Input(m)) => {
                    assert!(m.contains("closer than 2 grid cells"), "{m}")
                }
                Err(e) => panic!("gap {gap}: unexpected error {e}"),
                Ok(_) => panic!("gap {gap} cells: the solver accepted an unresolvable gap"),
            }
        }
    }
    // The 13% at a 2-cell gap is resolution: the same pair on twice the grid (a 4.1-cell gap).
    let (err, its, _) = electric_vs_multipole(comm, 2 * N, &pair(2.05, 1e3)).unwrap();
    println!("electric conducting pair, the 2.05-cell gap at 256²: force error {err:.2e}, {its} iterations");
    assert!(err < 0.02, "refined conducting pair: error {err}");
    // A circle near the insulating bottom side: the image across it is the second cylinder
    // of the multipole reference (repelled along y, as two cylinders side by side across the
    // field are).
    for gap in [4.0, 3.05, 2.9, 2.0, 1.0, 0.5, 0.25, 0.1] {
        let y = RADIUS + gap / N as f64;
        let circles = [([0.5013, y], 1e-3), ([0.5013, -y], 1e-3)];
        let cyl: Vec<Cylinder> = circles
            .iter()
            .map(|&(center, conductivity)| Cylinder {
                center,
                radius: RADIUS,
                conductivity,
            })
            .collect();
        let mp = Arc::new(MultipoleSolution::solve(&cyl, 1.0, [1.0, 0.0], 120));
        let fl = fluid(1.0, 1.0);
        let slab = SlabGrid::new(Grid::new(1.0, 1.0, N, N), comm, 5).unwrap();
        let m2 = mp.clone();
        let opts = ElectricOptions {
            exact_boundary: Some(Arc::new(move |x| m2.potential(x))),
            ..Default::default()
        };
        let p = [circle(circles[0].0, RADIUS, 1e-3)];
        match solve_forces(&slab, comm, &electrodes(0.0, 0.0), &fl, &p, opts) {
            Ok(sol) => {
                let r = mp.force_torque(0, fl.permittivity(), 1024).0;
                let f = sol.forces[0].contour_force;
                let err = norm([f[0] - r[0], f[1] - r[1]]) / norm(r);
                println!(
                    "electric wall gap {gap} cells: force {f:?} vs {r:?} (error {err:.2e}), {} \
                     iterations",
                    sol.iterations
                );
                assert!(gap >= 3.0, "gap {gap} to the wall accepted");
                assert!(r[1] > 0.0 && err < 0.08, "wall gap {gap}: error {err}");
            }
            Err(ElectricError::Input(m)) => {
                assert!(gap < 3.0, "gap {gap} refused: {m}");
                assert!(m.contains("3 grid cells"), "{m}");
            }
            Err(e) => panic!("wall gap {gap}: {e}"),
        }
    }
}

/// Converged, iterations, rigidity error, velocities.
type Solved = (bool, usize, f64, Vec<[f64; 2]>);

/// Rigid solve on a 64² box of 64 µm (h = 1 µm), periodic in x, walls at y = 0, 64 µm.
fn rigid(
    comm: &Comm,
    method: HydroMethod,
    particles: &[Particle],
    loads: &[([f64; 2], f64)],
) -> Result<Solved, HydroError> {
    let slab = SlabGrid::new(Grid::new(64e-6, 64e-6, 64, 64), comm, 5).unwrap();
    let opts = HydroOptions {
        method,
        ..Default::default()
    };
    let mut solver = HydroSolver::new(&slab, &fluid(1e-4, 80.0), opts).unwrap();
    let s = solver.solve(comm, particles, loads)?;
    for v in &s.velocities {
        assert!(norm(*v).is_finite(), "velocity {v:?}");
    }
    Ok((s.converged, s.iterations, s.rigidity_error, s.velocities))
}

/// Both couplings. The multiblob one solves at every gap; the interface one down to its
/// stated limits (1 cell between boundaries, 2 to a wall) and refuses below them, naming
/// the limit.
fn stokes_near_contact(comm: &Comm) {
    for method in [HydroMethod::Multiblob, HydroMethod::Interface] {
        squeeze(comm, method);
    }
}

fn squeeze(comm: &Comm, method: HydroMethod) {
    let (a, f0) = (6e-6, 1e-9);
    let mut last = f64::INFINITY;
    for gap in [4.0, 2.0, 1.0, 0.5, 0.25, 0.1] {
        let d = 2.0 * a + gap * 1e-6;
        let c = [32.3e-6, 31.8e-6];
        let ps = [
            circle([c[0] - 0.5 * d, c[1]], a, 1e-5),
            circle([c[0] + 0.5 * d, c[1]], a, 1e-5),
        ];
        // Squeezed together along the line of centres.
        let (ok, its, rigid_err, v) =
            match rigid(comm, method, &ps, &[([f0, 0.0], 0.0), ([-f0, 0.0], 0.0)]) {
                Ok(r) => r,
                Err(e @ HydroError::TooClose { .. }) if method == HydroMethod::Interface => {
                    assert!(gap < 1.0, "gap {gap} refused: {e}");
                    assert!(e.to_string().contains("1 grid cell"), "{e}");
                    continue;
                }
                Err(e) => panic!("{method:?}, gap {gap}: {e}"),
            };
        assert!(
            method == HydroMethod::Multiblob || gap >= 1.0,
            "gap {gap} accepted"
        );
        let approach = v[0][0] - v[1][0];
        println!(
            "{method:?} stokes pair gap {gap} cells: approach velocity {approach:.4e} m/s, {its} \
             iterations, rigidity error {rigid_err:.1e}"
        );
        assert!(
            ok && its <= 60,
            "gap {gap}: constraint solve not converged ({its})"
        );
        // Measured ≤ 6e-6 (relative to the marker speed).
        assert!(rigid_err < 1e-4, "gap {gap}: rigidity {rigid_err}");
        // Measured 4.4e-8 m/s at 4 cells down to 4.2e-10 at 0.1: the approach slows as the
        // gap closes (≈ g^1.5 from 2 to 1 cell, lubrication's law; sub-cell gaps saturate).
        assert!(
            approach > 0.0 && approach < last,
            "gap {gap}: approach velocity {approach} (previous gap {last})"
        );
        last = approach;
    }
    let mut last = f64::INFINITY;
    for gap in [4.0, 2.0, 1.0, 0.5, 0.25, 0.1] {
        let ps = [circle([32.3e-6, a + gap * 1e-6], a, 1e-5)];
        let (ok, its, rigid_err, v) = match rigid(comm, method, &ps, &[([0.0, -f0], 0.0)]) {
            Ok(r) => r,
            Err(e @ HydroError::WallClearance { .. }) if method == HydroMethod::Interface => {
                assert!(gap < 2.0, "wall gap {gap} refused: {e}");
                assert!(e.to_string().contains("2 grid cells"), "{e}");
                continue;
            }
            Err(e) => panic!("{method:?}, wall gap {gap}: {e}"),
        };
        assert!(
            method == HydroMethod::Multiblob || gap >= 2.0,
            "wall gap {gap} accepted"
        );
        let approach = -v[0][1];
        println!(
            "{method:?} stokes wall gap {gap} cells: approach velocity {approach:.4e} m/s, {its} \
             iterations, rigidity error {rigid_err:.1e}"
        );
        assert!(ok && its <= 60, "wall gap {gap}: not converged ({its})");
        assert!(rigid_err < 1e-4, "wall gap {gap}: rigidity {rigid_err}");
        assert!(
            approach > 0.0 && approach < last,
            "wall gap {gap}: approach velocity {approach} (previous gap {last})"
        );
        last = approach;
    }
}

/// Four circles 2.05 cells apart along the field, both contrasts: the forces against the
/// multipole solution.
fn chain(comm: &Comm) {
    for sigma in [1e-3, 1e3] {
        let d = 2.0 * RADIUS + 2.05 / N as f64;
        let c = [0.5013, 0.4987];
        let circles: Vec<([f64; 2], f64)> = (0..4)
            .map(|i| ([c[0] + (i as f64 - 1.5) * d, c[1]], sigma))
            .collect();
        let (err, its, refs) = electric_vs_multipole(comm, N, &circles).unwrap();
        println!(
            "electric chain of 4, σp/σf = {sigma:e}: force error {err:.2e}, {its} iterations, \
             end forces {:?} / {:?}",
            refs[0], refs[3]
        );
        // Measured 2.0% (insulating) and 14% (conducting): as the pair at the same gap.
        let tol = if sigma < 1.0 { 0.05 } else { 0.2 };
        assert!(err < tol, "chain σ {sigma}: error {err}");
        // The chain attracts: the end particles are pulled inwards.
        assert!(refs[0][0] > 0.0 && refs[3][0] < 0.0);
    }
}

#[test]
fn near_contact_solves() {
    let env = Environment::init().unwrap();
    let comm = env.comm();
    electric_near_contact(comm);
    stokes_near_contact(comm);
    chain(comm);
}

/// Two less conductive circles (9 and 7 µm) along a field 10 times the paper's (±5 V), 96²
/// cells (h = 1.5625 µm), starting 2.05 cells apart (the scene checker's least gap is 2).
fn attracting_pair(repulsion: &str) -> String {
    format!(
        r#"
[domain]
cells = [96, 96]
[electric]
left_potential = -5.0
right_potential = 5.0
[[particles]]
shape = "circle"
radius = 9.0
center = [65.4, 75.3]
conductivity = 1e-5
[[particles]]
shape = "circle"
radius = 7.0
center = [84.61, 75.3]
conductivity = 1e-5
{repulsion}
[time]
end = 0.05
max_step = 0.05
[output]
directory = "out"
every = 0.005
fields = false
png = false
"#
    )
}

/// Surface gap of the pair at each output time, in cells.
fn gaps(dir: &std::path::Path) -> Vec<f64> {
    let h = 150e-6 / 96.0;
    testing::trajectory_rows(dir)
        .chunks(2)
        .map(|r| {
            assert!(r.iter().flatten().all(|v| v.is_finite()), "{r:?}");
            ((r[0][2] - r[1][2]).hypot(r[0][3] - r[1][3]) - 16e-6) / h
        })
        .collect()
}

#[test]
fn strongly_attracting_pair_at_the_least_gap() {
    // Repulsion strong enough (F0 = 1e-4 N/m: 2.4e-5 N/m at 2.05 cells against a DEP
    // attraction of 1.5e-5): the pair is pushed out to where the two balance and stays there.
    let dir = testing::scratch(
        "stress-contact-held",
        &attracting_pair("[repulsion]\nstrength = 1e-4"),
    );
    let o = testing::depsim(1, &dir, &["run", "scene.toml"])
        .bounded_output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let g = gaps(&dir);
    let least = g.iter().copied().fold(f64::INFINITY, f64::min);
    println!("held pair: gaps {g:.3?} cells, least {least:.3}");
    // Every evaluated state keeps 2 cells (the electric solver refuses less); the outputs
    // show the pair pushed apart, to 2.85 cells (measured) at t = 0.05 s.
    assert!(least >= 2.0, "least gap {least} cells");
    assert!(g[g.len() - 1] > 2.5, "pair not pushed apart: {g:?}");
    std::fs::remove_dir_all(dir).unwrap();
    // The default repulsion (1e-5 N/m: 2.4e-6 at 2.05 cells) loses to that attraction: the
    // pair closes to the 2 cells the electric solver resolves, and the run stops there with
    // the reason, not with a blow-up.
    let dir = testing::scratch("stress-contact-default", &attracting_pair(""));
    let o = testing::depsim(1, &dir, &["run", "scene.toml"])
        .bounded_output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    println!("default repulsion: {}", err.lines().last().unwrap_or(""));
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("particles 0 and 1 overlap or are closer than 2 grid cells"),
        "{err}"
    );
    let g = gaps(&dir);
    assert!(g.iter().all(|&v| v >= 2.0), "{g:?}");
    std::fs::remove_dir_all(dir).unwrap();
}

/// Four 7 µm circles 2.05 cells apart along the field at the paper's field, 96² cells: one
/// coupled evaluation. At that gap the repulsion (1e-5 (1 − 2.05/4)² = 2.4e-6 N/m) outweighs
/// the DEP attraction (8e-8 N/m on the end particles): the chain is pushed apart.
#[test]
fn chain_in_near_contact_velocities() {
    let h = 150.0 / 96.0;
    let d = 14.0 + 2.05 * h;
    let mut text = String::from("[domain]\ncells = [96, 96]\n");
    for i in 0..4 {
        text.push_str(&format!(
            "[[particles]]\nshape = \"circle\"\nradius = 7.0\ncenter = [{}, 75.3]\nconductivity = 1e-5\n",
            75.3 + (i as f64 - 1.5) * d
        ));
    }
    let dir = testing::scratch("stress-contact-chain", &text);
    let o = testing::depsim(1, &dir, &["velocities", "scene.toml", "--json"])
        .bounded_output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let vx: Vec<f64> = (0..4)
        .map(|k| r["particles"][k]["velocity"][0].as_f64().unwrap())
        .collect();
    println!(
        "chain velocities (m/s): {vx:?}; {} electric and {} constraint iterations, residual {}",
        r["electric_interface_iterations"], r["constraint_iterations"], r["constraint_residual"]
    );
    assert!(r["constraint_residual"].as_f64().unwrap() < 1e-6);
    assert!(vx.iter().all(|v| v.is_finite()));
    // Outward at both ends and between the middle two (measured −7.3e-5, −2.4e-5, 2.2e-5,
    // 7.1e-5 m/s); mirror-symmetric to the grid's asymmetry (centre 75.3 µm on 96 cells).
    assert!(
        vx[0] < vx[1] && vx[1] < 0.0 && 0.0 < vx[2] && vx[2] < vx[3],
        "{vx:?}"
    );
    assert!((vx[0] + vx[3]).abs() < 0.05 * vx[3], "{vx:?}");
    std::fs::remove_dir_all(dir).unwrap();
}

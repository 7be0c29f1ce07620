//! `depsim bench electric`: the electric solve on the paper's case 2c-like pair (radii 9 and
//! 4.5 µm, d = 21.25 µm at 45°, 150 µm box): per grid, the iterations, seconds (minimum of three
//! runs), forces (surface and contour) and their change per refinement, and the ratio of the
//! electric solve to one plain constant-coefficient multigrid Poisson solve on the same grid,
//! cold and warm-started after a quarter-cell move of both particles.

use super::{Error, ParetoPoint};
use crate::grid::{Grid, SlabGrid};
use crate::physics::electrostatics::{ElectricOptions, ElectricSolver};
use crate::physics::{ElectricParams, FluidParams, Particle};
use decomposition::{Comm, Field};
use std::fmt::Write;
use std::time::Instant;

macro_rules! w {
    ($($t:tt)*) => { writeln!($($t)*).expect("writing to a String") };
}

/// The benchmark tables (markdown) for grids of `cells`² cells.
pub fn electric(comm: &Comm, cells: &[usize]) -> Result<(String, Vec<ParetoPoint>), Error> {
    let mut out = String::new();
    let um = 1e-6;
    let (w, d, th) = (150.0 * um, 21.25 * um, std::f64::consts::FRAC_PI_4);
    let c = [0.5 * w, 0.5 * w];
    let place = |shift: f64| {
        let c1 = [c[0] - 0.5 * d * th.cos() + shift, c[1] - 0.5 * d * th.sin()];
        let c2 = [c[0] + 0.5 * d * th.cos(), c[1] + 0.5 * d * th.sin() + shift];
        let p = |r: f64, x| Particle::circle(r, x, 1e-5);
        vec![p(9.0 * um, c1), p(4.5 * um, c2)]
    };
    let fluid = FluidParams::water();
    let electric = ElectricParams::dc(-0.5, 0.5);
    let mut rows = vec![];
    for &n in cells {
        let grid = Grid::new(w, w, n, n);
        let slab = SlabGrid::new(grid.clone(), comm, 5)?;
        let opts = ElectricOptions::default();
        let t0 = Instant::now();
        let mut solver = ElectricSolver::new(&slab, comm, &electric, &fluid, opts.clone())?;
        let t_setup = t0.elapsed().as_secs_f64();
        // One plain Poisson solve: a smooth right-hand side, from zero, same tolerance as
        // the solves inside the electric solve.
        let f = Field::from_fn(solver.layout.clone(), |i, j| {
            let [x, y] = grid.cell_center(i as isize, j as isize);
            (x / w * 3.0).sin() * (y / w * 2.0).cos()
        });
        // Seconds are the minimum over repetitions (the machine may be shared): three at 512²
        // and up, more on smaller grids, whose millisecond solves a single descheduling spoils.
        let reps = (3 * (512 * 512) / (n * n)).clamp(3, 200);
        let mut t_poisson = f64::INFINITY;
        let mut prep = None;
        for _ in 0..reps {
            let mut u = Field::zeros(solver.layout.clone());
            let t1 = Instant::now();
            prep = Some(solver.plain_poisson(comm, &f, &mut u));
            t_poisson = t_poisson.min(t1.elapsed().as_secs_f64());
        }
        let prep = prep.unwrap();
        let t2 = Instant::now();
        solver.reset();
        let cold = solver.solve(comm, &fluid, &electric, &place(0.0))?;
        let t_cold = t2.elapsed().as_secs_f64();
        let (mut t_cold_pot, mut t_warm_pot) = (f64::INFINITY, f64::INFINITY);
        let (mut pot_cold, mut warm) = (None, None);
        for _ in 0..reps {
            solver.reset();
            let t3 = Instant::now();
            pot_cold = Some(solver.solve_potential(comm, &place(0.0))?);
            t_cold_pot = t_cold_pot.min(t3.elapsed().as_secs_f64());
            // Warm: both particles moved by a quarter cell.
            let t4 = Instant::now();
            warm = Some(solver.solve_potential(comm, &place(0.25 * grid.h))?);
            t_warm_pot = t_warm_pot.min(t4.elapsed().as_secs_f64());
        }
        let (pot_cold, warm) = (pot_cold.unwrap(), warm.unwrap());
        rows.push((
            n,
            cold.forces.clone(),
            cold.iterations,
            cold.poisson_iterations,
            prep.iterations,
            t_setup,
            t_poisson,
            t_cold,
            t_cold_pot,
            t_warm_pot,
            warm.iterations,
            warm.poisson_iterations,
            pot_cold.iterations,
        ));
    }
    w!(out, "## timing");
    w!(
        out,
        "| cells | interface its (cold/warm) | MG-FGMRES its cold / warm | plain Poisson its | setup s | plain Poisson s | cold potential s | cold total s | warm potential s | cold/Poisson | warm/Poisson |");
    w!(out, "|---|---|---|---|---|---|---|---|---|---|---|");
    for r in &rows {
        w!(
        out,
        "| {} | {} / {} | {} / {} | {} | {:.3} | {:.4} | {:.3} | {:.3} | {:.3} | {:.1} | {:.1} |",
            r.0, r.12, r.10, r.3, r.11, r.4, r.5, r.6, r.8, r.7, r.9, r.8 / r.6, r.9 / r.6
        );
    }
    for (label, pick) in [("surface", 0usize), ("contour", 1)] {
        w!(
            out,
            "## forces, {label} integral (N/m); rel. change = |F_n − F_n/2| / |F_n|"
        );
        w!(
            out,
            "| cells | F1x | F1y | F2x | F2y | rel. change 1 | rel. change 2 |"
        );
        w!(out, "|---|---|---|---|---|---|---|");
        let get = |f: &crate::physics::electrostatics::ParticleForce| {
            if pick == 0 {
                f.force
            } else {
                f.contour_force
            }
        };
        for (i, r) in rows.iter().enumerate() {
            let f1 = get(&r.1[0]);
            let f2 = get(&r.1[1]);
            let ch = |k: usize| {
                if i == 0 {
                    "".to_string()
                } else {
                    let a = get(&rows[i - 1].1[k]);
                    let b = get(&r.1[k]);
                    format!(
                        "{:.2e}",
                        (a[0] - b[0]).hypot(a[1] - b[1]) / b[0].hypot(b[1])
                    )
                }
            };
            w!(
                out,
                "| {} | {:.5e} | {:.5e} | {:.5e} | {:.5e} | {} | {} |",
                r.0,
                f1[0],
                f1[1],
                f2[0],
                f2[1],
                ch(0),
                ch(1)
            );
        }
    }
    w!(out, "## torques (N m/m)");
    for r in &rows {
        w!(
            out,
            "| {} | {:.2e} | {:.2e} |",
            r.0,
            r.1[0].torque,
            r.1[1].torque
        );
    }
    // Cold electric solve + force against the contour force's error relative to the finest grid.
    let points = match rows.split_last() {
        Some((fine, coarse)) => coarse
            .iter()
            .map(|r| {
                let error =
                    r.1.iter()
                        .zip(&fine.1)
                        .map(|(a, b)| {
                            let (a, b) = (a.contour_force, b.contour_force);
                            (a[0] - b[0]).hypot(a[1] - b[1]) / b[0].hypot(b[1])
                        })
                        .fold(0.0, f64::max);
                ParetoPoint {
                    family: "cold electric solve + force, grid refinement",
                    label: format!("{}²", r.0),
                    seconds: r.7,
                    error,
                }
            })
            .collect(),
        None => Vec::new(),
    };
    Ok((out, points))
}

//! `depsim bench hydro`: one rigid-body velocity solve (cylinder of radius a = 0.2 H/2
//! translating midway between the walls, zero net flux, square periodic box W = H) against one
//! Poisson solve on the same grid, by the line multigrid of the Stokes solver and by the
//! electric problem's multigrid-preconditioned FGMRES; the drag error against Faxén's series.

use super::{Error, ParetoPoint};
use crate::grid::{Grid, SlabGrid};
use crate::physics::hydrodynamics::{HydroOptions, HydroSolver};
use crate::physics::{FluidParams, NetFlux, Particle};
use crate::solvers::krylov::KrylovParams;
use crate::solvers::multigrid::{Multigrid, YBoundary};
use crate::solvers::stokes::{PlainPoisson, GHOST};
use decomposition::{Comm, Field, Stagger};
use std::fmt::Write;
use std::time::Instant;

macro_rules! w {
    ($($t:tt)*) => { writeln!($($t)*).expect("writing to a String") };
}

/// Faxén's drag coefficient `F/(μU)` of a cylinder midway between walls, `k = a/(H/2)`.
fn faxen(k: f64) -> f64 {
    let k2 = k * k;
    4.0 * std::f64::consts::PI
        / ((1.0 / k).ln() - 0.9157 + 1.7244 * k2 - 1.7302 * k2.powi(2) + 2.4056 * k2.powi(3)
            - 4.5913 * k2.powi(4))
}

/// The benchmark table (markdown) for grids of `cells`² cells, and (velocity-solve seconds,
/// |drag error|) per grid.
pub fn hydro(comm: &Comm, cells: &[usize]) -> Result<(String, Vec<ParetoPoint>), Error> {
    let mut out = String::new();
    let mut points = Vec::new();
    let (height, k, mu) = (100e-6, 0.2, 1e-3);
    w!(
        out,
        "| grid | markers | constraint its | Stokes solves | velocity solve s | drag error | line-MG Poisson V-cycles | s | ratio | electric MG Poisson its | s | ratio |"
    );
    w!(out, "|---|---|---|---|---|---|---|---|---|---|---|---|");
    for &n in cells {
        let grid = Grid::new(height, height, n, n);
        let slab = SlabGrid::new(grid, comm, GHOST)?;
        let fluid = FluidParams::new(1e-4, 80.0, mu, 1000.0).with_net_flux(NetFlux::Zero);
        let a = k * height / 2.0;
        let p = Particle::circle(a, [height / 2.0, height / 2.0], 1e-5);
        let mut solver = HydroSolver::new(&slab, &fluid, HydroOptions::default())?;
        let f = 1e-9;
        let sol = solver.solve(comm, &[p], &[([f, 0.0], 0.0)])?;
        let err = f / (mu * sol.velocities[0][0]) / faxen(k) - 1.0;
        // Plain Poisson solve: cell-centred, Dirichlet walls, to the same 1e-10.
        let mut mg = PlainPoisson::new(&slab)?;
        let b = Field::from_fn(mg.layout().clone(), |i, j| {
            ((i * 7 + j * 13) % 11) as f64 - 5.0
        });
        let mut x = Field::zeros(mg.layout().clone());
        comm.barrier();
        let t0 = Instant::now();
        let cycles = mg.solve(comm, &b, &mut x, 1e-10, 100);
        let tp = comm.max(t0.elapsed().as_secs_f64());
        let tv = comm.max(sol.wall_time);
        let lay = slab.layout(Stagger::Cell, 1, false)?;
        let emg = Multigrid::new(lay.clone(), slab.grid.h, YBoundary::Neumann)?;
        let b = Field::from_fn(lay.clone(), |i, j| ((i * 7 + j * 13) % 11) as f64 - 5.0);
        let mut x = Field::zeros(lay);
        let params = KrylovParams {
            rtol: 1e-10,
            ..Default::default()
        };
        comm.barrier();
        let t0 = Instant::now();
        let rep = emg.solve(comm, &b, &mut x, &params);
        let te = comm.max(t0.elapsed().as_secs_f64());
        w!(
                out,
                "| {n}² | {} | {} | {} | {tv:.2} | {:+.2}% | {cycles} | {tp:.3} | {:.0} | {} | {te:.3} | {:.0} |",
                sol.markers,
                sol.iterations,
                sol.stokes_iterations,
                100.0 * err,
                tv / tp,
                rep.iterations,
                tv / te
            );
        points.push(ParetoPoint {
            family: "velocity solve, grid refinement",
            label: format!("{n}²"),
            seconds: tv,
            error: err.abs(),
        });
    }
    Ok((out, points))
}

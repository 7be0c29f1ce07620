//! Convergence of the IIM potential and interface field against the analytic circle in a
//! uniform field, with the exact exterior solution imposed on all four box sides.
//!
//! `cargo run --release --example electric_convergence [-- RATIO...] [--cells N,N,..]`
//! prints, per conductivity ratio σ_p/σ_f, the max-norm errors of φ and of the fluid- and
//! particle-side E at the boundary markers, their observed orders, and iteration counts.

use decomposition::Environment;
use depsim::geometry::{Circle, Pose};
use depsim::grid::{Grid, SlabGrid};
use depsim::physics::electrostatics::{ElectricOptions, ElectricSolver};
use depsim::physics::{ElectricParams, FluidParams, Particle};
use std::sync::Arc;

struct Exact {
    c: [f64; 2],
    a: f64,
    k: f64,
    e0: f64,
}

impl Exact {
    fn phi(&self, x: [f64; 2]) -> f64 {
        let (dx, dy) = (x[0] - self.c[0], x[1] - self.c[1]);
        let r = dx.hypot(dy);
        let ct = if r > 0.0 { dx / r } else { 0.0 };
        if r >= self.a {
            -self.e0 * (r - self.k * self.a * self.a / r) * ct
        } else {
            -self.e0 * (1.0 - self.k) * r * ct
        }
    }
    /// Fluid-side E at a boundary point.
    fn e_fluid(&self, x: [f64; 2]) -> [f64; 2] {
        let (dx, dy) = (x[0] - self.c[0], x[1] - self.c[1]);
        let r2 = dx * dx + dy * dy;
        let a2k = self.k * self.a * self.a;
        // φ = −E0 (x − K a² x / r²): ∂x, ∂y.
        let gx = -self.e0 * (1.0 - a2k * (r2 - 2.0 * dx * dx) / (r2 * r2));
        let gy = -self.e0 * (a2k * 2.0 * dx * dy / (r2 * r2));
        [-gx, -gy]
    }
    fn e_inside(&self) -> [f64; 2] {
        [self.e0 * (1.0 - self.k), 0.0]
    }
}

pub struct Row {
    pub cells: usize,
    pub phi_err: f64,
    pub ef_err: f64,
    pub ep_err: f64,
    pub iterations: usize,
    pub poisson_iterations: usize,
    pub seconds: f64,
}

fn main() {
    let env = Environment::init().expect("MPI");
    let comm = env.comm();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut ratios = vec![];
    let mut cells = vec![32, 64, 128, 256];
    let mut it = args.iter();
    while let Some(a) = it.next() {
        if a == "--cells" {
            cells = it
                .next()
                .expect("--cells N,N")
                .split(',')
                .map(|s| s.parse().expect("cells"))
                .collect();
        } else {
            ratios.push(a.parse::<f64>().expect("ratio"));
        }
    }
    if ratios.is_empty() {
        ratios = vec![1e-3, 0.1, 10.0, 1e3];
    }
    let sf = 1.0;
    let fluid = FluidParams::new(sf, 1.0, 1.0, 1.0);
    let electric = ElectricParams::dc(0.0, 0.0);
    for &ratio in &ratios {
        let sp = ratio * sf;
        let ex = Arc::new(Exact {
            c: [0.503, 0.4985],
            a: 0.25,
            k: (sp - sf) / (sp + sf),
            e0: 1.0,
        });
        let mut rows: Vec<Row> = vec![];
        for &n in &cells {
            let grid = Grid::new(1.0, 1.0, n, n);
            let slab = SlabGrid::new(grid.clone(), comm, 5).expect("slab");
            let e2 = ex.clone();
            let opts = ElectricOptions {
                exact_boundary: Some(Arc::new(move |x| e2.phi(x))),
                contour: false,
                ..Default::default()
            };
            let t0 = std::time::Instant::now();
            let mut solver =
                ElectricSolver::new(&slab, comm, &electric, &fluid, opts).expect("solver");
            let particles = vec![Particle::new(
                Arc::new(Circle::new(ex.a)),
                Pose::new(ex.c, 0.3),
                sp,
            )];
            let sol = solver
                .solve(comm, &fluid, &electric, &particles)
                .expect("solve");
            let seconds = t0.elapsed().as_secs_f64();
            let mut local = 0.0f64;
            for i in sol.potential.owned_x() {
                for j in 0..n {
                    let x = grid.cell_center(i as isize, j as isize);
                    local = local.max((sol.potential[(i as isize, j as isize)] - ex.phi(x)).abs());
                }
            }
            let phi_err = comm.max(local);
            let (mut ef, mut ep) = (0.0f64, 0.0f64);
            for m in &sol.markers {
                let e = ex.e_fluid(m.position);
                ef = ef.max((m.field_fluid[0] - e[0]).hypot(m.field_fluid[1] - e[1]));
                let e = ex.e_inside();
                ep = ep.max((m.field_particle[0] - e[0]).hypot(m.field_particle[1] - e[1]));
            }
            // Each rank holds the records of its own markers.
            let (ef, ep) = (comm.max(ef), comm.max(ep));
            rows.push(Row {
                cells: n,
                phi_err,
                ef_err: ef,
                ep_err: ep,
                iterations: sol.iterations,
                poisson_iterations: sol.poisson_iterations,
                seconds,
            });
        }
        if comm.is_root() {
            println!("sigma_p/sigma_f = {ratio:e}");
            println!(
                "{:>6} {:>11} {:>6} {:>11} {:>6} {:>11} {:>6} {:>5} {:>7} {:>8}",
                "cells",
                "phi_max",
                "order",
                "E_fluid",
                "order",
                "E_part",
                "order",
                "its",
                "mg_its",
                "seconds"
            );
            for (i, r) in rows.iter().enumerate() {
                let ord = |f: fn(&Row) -> f64| {
                    if i == 0 {
                        f64::NAN
                    } else {
                        (f(&rows[i - 1]) / f(r)).ln()
                            / (r.cells as f64 / rows[i - 1].cells as f64).ln()
                    }
                };
                println!(
                    "{:>6} {:>11.3e} {:>6.2} {:>11.3e} {:>6.2} {:>11.3e} {:>6.2} {:>5} {:>7} {:>8.3}",
                    r.cells, r.phi_err, ord(|r| r.phi_err), r.ef_err, ord(|r| r.ef_err),
                    r.ep_err, ord(|r| r.ep_err), r.iterations, r.poisson_iterations, r.seconds
                );
            }
        }
    }
}

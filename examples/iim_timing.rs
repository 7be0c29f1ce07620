//! Where one interface-coupling velocity solve spends its time: geometry, one Stokes
//! response (corrections, Fourier solve, fits) against one plain Fourier solve, for the
//! case 2c pair at given grids. `cargo run --release --example iim_timing -- N...`

use decomposition::Environment;
use depsim::grid::{Grid, SlabGrid};
use depsim::physics::hydrodynamics::sharp::{SharpFlow, SharpGeometry};
use depsim::physics::hydrodynamics::{HydroOptions, HydroSolver};
use depsim::physics::{FluidParams, NetFlux, Particle};
use depsim::solvers::stokes::StokesSolver;
use std::time::Instant;

fn main() {
    let env = Environment::init().unwrap();
    let comm = env.comm();
    let fluid = FluidParams::water();
    let circle = |r: f64, c: [f64; 2]| Particle::circle(r, c, 1e-5);
    let particles = vec![
        circle(9e-6, [67.22e-6, 67.22e-6]),
        circle(4.5e-6, [82.78e-6, 82.78e-6]),
    ];
    let loads = [([1e-9, 2e-10], 1e-15), ([-1e-9, -3e-10], 0.0)];
    let best = |f: &mut dyn FnMut()| {
        (0..5)
            .map(|_| {
                let t = Instant::now();
                f();
                t.elapsed().as_secs_f64()
            })
            .fold(f64::INFINITY, f64::min)
    };
    for n in std::env::args()
        .skip(1)
        .map(|a| a.parse::<usize>().unwrap())
    {
        let slab = SlabGrid::new(Grid::new(150e-6, 150e-6, n, n), comm, 5).unwrap();
        let opts = HydroOptions::default();
        let t_geo = best(&mut || {
            SharpGeometry::new(comm, &slab, &particles, opts.control_spacing).unwrap();
        });
        let geo = SharpGeometry::new(comm, &slab, &particles, opts.control_spacing).unwrap();
        let mut stokes = StokesSolver::new(&slab, NetFlux::Free).unwrap();
        let z = stokes.zeros();
        let mut x = stokes.zeros();
        let t_plain = best(&mut || {
            stokes.solve(comm, &z.u, &z.v, &mut x);
        });
        let t_source = best(&mut || {
            stokes.solve_with_source(comm, &z.u, &z.v, Some(&z.p), &mut x);
        });
        let lam: Vec<f64> = (0..2 * geo.len())
            .map(|i| ((i * 7) % 5) as f64 - 2.0)
            .collect();
        let mut flow = SharpFlow::new(&geo, &mut stokes);
        let t_resp = best(&mut || {
            flow.response_global(comm, &lam, None, None);
        });
        let t_corr = best(&mut || {
            flow.corrections(comm, &lam);
        });
        let t_new = best(&mut || {
            HydroSolver::new(&slab, &fluid, opts).unwrap();
        });
        let mut solver = HydroSolver::new(&slab, &fluid, opts).unwrap();
        let mut its = 0;
        let t_solve = best(&mut || {
            solver.set_warm_start(&[], &[]);
            its = solver
                .solve(comm, &particles, &loads)
                .unwrap()
                .stokes_iterations;
        });
        println!(
            "{n}²: solver set-up {:.1} ms, geometry {:.1} ms, Fourier solve {:.1} ms (with mass source {:.1}), response {:.1} ms (corrections {:.2}), velocity solve {:.1} ms = {its} responses",
            1e3 * t_new,
            1e3 * t_geo,
            1e3 * t_plain,
            1e3 * t_source,
            1e3 * t_resp,
            1e3 * t_corr,
            1e3 * t_solve
        );
    }
}

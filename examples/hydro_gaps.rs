//! Constraint-solve iterations for close pairs and for an ellipse near a wall (paper sizes,
//! 150 µm box, 256² cells): `cargo run --release --example hydro_gaps`.

use decomposition::Environment;
use depsim::geometry::{Circle, Ellipse, Pose, Shape};
use depsim::grid::{Grid, SlabGrid};
use depsim::physics::hydrodynamics::{HydroOptions, HydroSolver};
use depsim::physics::{FluidParams, Particle};
use std::sync::Arc;

fn particle(shape: Arc<dyn Shape>, center: [f64; 2]) -> Particle {
    Particle::new(shape, Pose::new(center, 0.0), 1e-5)
}

fn main() {
    let env = Environment::init().unwrap();
    let comm = env.comm();
    let grid = Grid::new(150e-6, 150e-6, 256, 256);
    let h = grid.h;
    let slab = SlabGrid::new(grid, comm, 2).unwrap();
    let fluid = FluidParams::water();
    let loads = [([1e-12, 0.0], 0.0), ([-1e-12, 0.5e-12], 1e-18)];
    for gap in [8.0, 4.0, 2.0, 1.0] {
        let d = (13.5e-6 + gap * h) / 2f64.sqrt();
        let mut ps = vec![
            particle(Arc::new(Circle::new(9e-6)), [67.22e-6, 67.22e-6]),
            particle(Arc::new(Circle::new(4.5e-6)), [67.22e-6 + d, 67.22e-6 + d]),
        ];
        let mut s = HydroSolver::new(&slab, &fluid, HydroOptions::default()).unwrap();
        let a = s.solve(comm, &ps, &loads).unwrap();
        ps[1].body.pose.center[0] += 0.1 * h;
        let b = s.solve(comm, &ps, &loads).unwrap();
        if comm.is_root() {
            println!(
                "| pair, gap {gap} h | {} | {} | {:.1e} | {:.1e} | {} |",
                a.iterations, a.stokes_iterations, a.residual, a.rigidity_error, b.iterations
            );
        }
    }
    for gap in [4.0, 2.0, 1.0] {
        let mut ps = vec![particle(
            Arc::new(Ellipse::new(9e-6, 4.5e-6)),
            [75e-6, 4.5e-6 + gap * h],
        )];
        let mut s = HydroSolver::new(&slab, &fluid, HydroOptions::default()).unwrap();
        let a = s.solve(comm, &ps, &loads[1..]).unwrap();
        ps[0].body.pose.center[0] += 0.1 * h;
        let b = s.solve(comm, &ps, &loads[1..]).unwrap();
        if comm.is_root() {
            println!(
                "| ellipse, wall gap {gap} h | {} | {} | {:.1e} | {:.1e} | {} |",
                a.iterations, a.stokes_iterations, a.residual, a.rigidity_error, b.iterations
            );
        }
    }
}

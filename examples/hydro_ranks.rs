//! One coupled rigid-body velocity solve by each coupling (interface and multiblob; a circle
//! and an ellipse under external loads, free net flux) and five Navier–Stokes steps of the same
//! particles from its flow, printed bit for bit, for the rank-count comparison in
//! `tests/hydro_ranks.rs`: `mpirun -n P target/release/examples/hydro_ranks`.

use decomposition::Environment;
use depsim::geometry::{Ellipse, Pose};
use depsim::grid::{Grid, SlabGrid};
use depsim::physics::hydrodynamics::inertial::InertialFlow;
use depsim::physics::hydrodynamics::{HydroMethod, HydroOptions, HydroSolver, RigidReport};
use depsim::physics::{FluidParams, Particle};
use std::sync::Arc;

fn main() {
    let env = Environment::init().unwrap();
    let comm = env.comm();
    let grid = Grid::new(150e-6, 100e-6, 96, 64);
    let slab = SlabGrid::new(grid, comm, 2).unwrap();
    let fluid = FluidParams::water();
    // The circle straddles the periodic seam; the ellipse sits across slab boundaries.
    let particles = vec![
        Particle::circle(12e-6, [4e-6, 40e-6], 1e-5),
        Particle::new(
            Arc::new(Ellipse::new(14e-6, 7e-6)),
            Pose::new([75e-6, 62e-6], 0.4),
            1e-5,
        ),
    ];
    let loads = [([3e-9, -1e-9], 2e-14), ([-1e-9, 2e-9], -1e-14)];
    let mut bits = Vec::new();
    let mut fold = 0u64;
    let mut reports = Vec::new();
    for method in [HydroMethod::Interface, HydroMethod::Multiblob] {
        let options = HydroOptions {
            method,
            ..Default::default()
        };
        let mut solver = HydroSolver::new(&slab, &fluid, options).unwrap();
        let sol = solver.solve(comm, &particles, &loads).unwrap();
        for k in 0..particles.len() {
            bits.push(sol.velocities[k][0].to_bits());
            bits.push(sol.velocities[k][1].to_bits());
            bits.push(sol.angular_velocities[k].to_bits());
        }
        // Field checksums: the gathered owned values, bit patterns folded in global order.
        for f in [&sol.u, &sol.v, &sol.p] {
            for v in f.gather_global(comm) {
                fold = fold.rotate_left(7) ^ v.to_bits();
            }
        }
        // Five Navier–Stokes steps (variable-step BDF2) of the rigid particles from that flow.
        let mut flow = InertialFlow::new(&slab, &fluid);
        flow.seed(0.0, &sol.u, &sol.v);
        let mut ns = sol.clone();
        for k in 1..=5 {
            let t = 1e-4 * (k * k) as f64;
            ns = flow
                .solve(comm, &mut solver, t, &particles, &loads)
                .unwrap();
            flow.commit(t);
            for v in ns.velocities.iter().flatten() {
                fold = fold.rotate_left(7) ^ v.to_bits();
            }
        }
        for f in [&ns.u, &ns.v, &ns.p] {
            for v in f.gather_global(comm) {
                fold = fold.rotate_left(7) ^ v.to_bits();
            }
        }
        reports.push((RigidReport::new(&sol, &loads), sol.iterations));
    }
    if comm.is_root() {
        for (report, _) in &reports {
            println!("{}", serde_json::to_string(report).unwrap());
        }
        println!(
            "bits {} fields {fold:016x} iterations {}",
            bits.iter()
                .map(|b| format!("{b:016x}"))
                .collect::<Vec<_>>()
                .join(" "),
            reports
                .iter()
                .map(|(_, i)| i.to_string())
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
}

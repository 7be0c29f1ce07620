//! Bytes each rank sends in one rigid-body solve, split into the grid's share (the Stokes
//! solves with their spreading and interpolation halos, or with the interface coupling's
//! velocity-copy halos, measured here on their own) and the particles' share (everything
//! else: the constraint solve's inner products, the owner exchanges, per-body results), for
//! `tests/hydro_traffic.rs`: `mpirun -n P target/release/examples/hydro_traffic
//! [multiblob|interface]`.
//!
//! The scene: 64 circles of 5 µm radius (32 markers each) on a 256 x 64 grid of 1 µm, four per
//! 64-column slab in x and four in y, none of whose marker rings (nor any cell the interface
//! coupling corrects for it) crosses a boundary of the slabs of 2 or 4 ranks. Printed per rank:
//! `rank r bytes T grid_per_solve G solves S iterations I markers M bodies B halo H`, then
//! `bits ...`.

use decomposition::Environment;
use depsim::grid::{Grid, SlabGrid};
use depsim::operators::ib::MarkerCloud;
use depsim::physics::hydrodynamics::sharp::{SharpFlow, SharpGeometry};
use depsim::physics::hydrodynamics::{HydroMethod, HydroOptions, HydroSolver};
use depsim::physics::{FluidParams, Particle};
use depsim::solvers::stokes::StokesSolver;

fn main() {
    let env = Environment::init().unwrap();
    let comm = env.comm();
    let h = 1e-6;
    let grid = Grid::new(256.0 * h, 64.0 * h, 256, 64);
    let slab = SlabGrid::new(grid, comm, 2).unwrap();
    let fluid = FluidParams::water();
    let mut particles = Vec::new();
    let mut loads = Vec::new();
    for s in 0..4 {
        for (i, x) in [10.0, 24.0, 38.0, 52.0].into_iter().enumerate() {
            for (j, y) in [12.0, 26.0, 40.0, 54.0].into_iter().enumerate() {
                let k = particles.len() as f64;
                particles.push(Particle::circle(
                    5.0 * h,
                    [(64.0 * s as f64 + x) * h, y * h],
                    1e-5,
                ));
                let f = 1e-9 * (1.0 + 0.1 * ((i + 2 * j + s) % 5) as f64);
                loads.push(([f * (0.3 * k).cos(), f * (0.7 * k).sin()], 1e-15 * k.sin()));
            }
        }
    }
    let method = match std::env::args().nth(1).as_deref() {
        None | Some("multiblob") => HydroMethod::Multiblob,
        Some("interface") => HydroMethod::Interface,
        Some(other) => panic!("unknown coupling {other}"),
    };
    let options = HydroOptions {
        method,
        marker_spacing: 1.0,
        ..Default::default()
    };
    let mut stokes = StokesSolver::new(&slab, fluid.net_flux).unwrap();
    // The interface coupling reads the last product's flow again when it was of the converged
    // forces: the velocity copies' halos without a solve.
    let mut halo = 0;
    let grid_per_solve = if method == HydroMethod::Multiblob {
        // The grid's bytes per product, alone: spread (no markers) → Stokes solve →
        // interpolate.
        let mut state = stokes.zeros();
        let (mut fu, mut fv) = (state.u.clone(), state.v.clone());
        let empty = MarkerCloud::from_owned(&slab, Vec::new());
        let before = comm.times();
        empty.spread(comm, &[], &mut fu, &mut fv);
        stokes.solve(comm, &fu, &fv, &mut state);
        empty.interpolate(comm, &mut state.u, &mut state.v);
        comm.times().since(&before).bytes_sent
    } else {
        // The same for the interface coupling: corrections (none) → Stokes solve with a mass
        // source → the velocity copies the fits read.
        let geo = SharpGeometry::new(comm, &slab, &[], options.control_spacing).unwrap();
        let mut flow = SharpFlow::new(&geo, &mut stokes);
        let before = comm.times();
        flow.response(comm, &[], None);
        let solve = comm.times().since(&before).bytes_sent;
        let before = comm.times();
        flow.boundary_velocities(comm);
        halo = comm.times().since(&before).bytes_sent;
        solve
    };

    let mut solver = HydroSolver::new(&slab, &fluid, options).unwrap();
    let before = comm.times();
    let sol = solver.solve(comm, &particles, &loads).unwrap();
    let total = comm.times().since(&before).bytes_sent;
    assert!(sol.converged, "the constraint solve converges");
    let bits: Vec<String> = sol
        .velocities
        .iter()
        .flatten()
        .chain(&sol.angular_velocities)
        .map(|v| format!("{:016x}", v.to_bits()))
        .collect();
    let lines = comm.all_gather_f64(&[
        total as f64,
        grid_per_solve as f64,
        sol.stokes_iterations as f64,
        sol.iterations as f64,
        halo as f64,
    ]);
    if comm.is_root() {
        for (r, l) in lines.chunks_exact(5).enumerate() {
            println!(
                "rank {r} bytes {} grid_per_solve {} solves {} iterations {} markers {} bodies {} halo {}",
                l[0],
                l[1],
                l[2],
                l[3],
                sol.markers,
                particles.len(),
                l[4]
            );
        }
        println!("bits {}", bits.join(" "));
    }
}

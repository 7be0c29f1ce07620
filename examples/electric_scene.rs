//! DEP forces for the paper's case 2c-like scene (a large circle r = 9 µm and a small one
//! r = 4.5 µm, both σ = 1e-5 S/m, fluid 1e-4 S/m, 150 µm box, −0.5/+0.5 V, centres 21.25 µm
//! apart along 45° about the box centre), or a dissimilar ellipse + circle pair.
//!
//! `electric_scene [CELLS] [2c|ellipse|halves|row]` prints the JSON force report and, per
//! particle, the bit patterns of force and torque (for the 1 vs N ranks comparison), per rank
//! the particles whose curve data it holds, `held RANK FIRST_COLUMN END_COLUMN PARTICLES
//! CONTROL_POINTS` (its slab's columns, [`InterfaceGeometry::held`]), and per rank the bytes
//! it sent: `traffic RANK RESIDUAL_BYTES RESIDUALS EXPAND_BYTES EXPANSIONS FORCE_BYTES
//! SOLVE_BYTES` (the particles' part,
//! [`depsim::physics::electrostatics::InterfaceTraffic`]: interface residuals and jump
//! expansions with how often each ran; the force sums; everything the solve sent).
//! `ELECTRIC_RADII=a,b` (µm) changes the two radii; `ELECTRIC_MOVE=dx` (µm) reports instead a
//! second, warm-started solve after every particle moved by dx along x. The `row` scene is
//! `ELECTRIC_ROW` (default 8) particles of radius a (alternately σ 1e-5 and 1e-3 S/m) evenly
//! spaced along the horizontal centre line.

use decomposition::Environment;
use decomposition::Stagger;
use depsim::geometry::{Circle, Ellipse, Pose, Shape};
use depsim::grid::{Grid, SlabGrid};
use depsim::physics::electrostatics::geometry::InterfaceGeometry;
use depsim::physics::electrostatics::{
    solve_forces, ElectricOptions, ElectricSolver, ForcesReport, GHOST,
};
use depsim::physics::{ElectricParams, FluidParams, Particle};
use std::sync::Arc;

fn main() {
    let env = Environment::init().expect("MPI");
    let comm = env.comm();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let cells: usize = args
        .first()
        .map(|s| s.parse().expect("cells"))
        .unwrap_or(128);
    let scene = args.get(1).map(String::as_str).unwrap_or("2c");
    let um = 1e-6;
    let (w, d, th) = (150.0 * um, 21.25 * um, std::f64::consts::FRAC_PI_4);
    let c = [0.5 * w, 0.5 * w];
    let c1 = [c[0] - 0.5 * d * th.cos(), c[1] - 0.5 * d * th.sin()];
    let c2 = [c[0] + 0.5 * d * th.cos(), c[1] + 0.5 * d * th.sin()];
    let part = |shape: Arc<dyn Shape>, center, angle, sigma| {
        Particle::new(shape, Pose::new(center, angle), sigma)
    };
    let radii: Vec<f64> = std::env::var("ELECTRIC_RADII")
        .map(|v| {
            v.split(',')
                .map(|r| r.parse().expect("ELECTRIC_RADII"))
                .collect()
        })
        .unwrap_or_else(|_| vec![9.0, 4.5]);
    let particles = match scene {
        "2c" => vec![
            part(Arc::new(Circle::new(radii[0] * um)), c1, 0.0, 1e-5),
            part(Arc::new(Circle::new(radii[1] * um)), c2, 0.0, 1e-5),
        ],
        // One particle in the middle of each half and a small one on the centre line
        // (cut by the slab edge on 2 ranks).
        "halves" => vec![
            part(
                Arc::new(Circle::new(radii[0] * um)),
                [0.25 * w, 0.3 * w],
                0.0,
                1e-5,
            ),
            part(
                Arc::new(Circle::new(radii[0] * um)),
                [0.75 * w, 0.7 * w],
                0.0,
                1e-3,
            ),
            part(Arc::new(Circle::new(radii[1] * um)), c, 0.0, 1e-5),
        ],
        "row" => {
            let n: usize = std::env::var("ELECTRIC_ROW")
                .map(|v| v.parse().expect("ELECTRIC_ROW"))
                .unwrap_or(8);
            (0..n)
                .map(|k| {
                    let x = (k as f64 + 0.5) * w / n as f64;
                    let sigma = if k % 2 == 0 { 1e-5 } else { 1e-3 };
                    part(Arc::new(Circle::new(radii[0] * um)), [x, c[1]], 0.0, sigma)
                })
                .collect()
        }
        "ellipse" => vec![
            part(Arc::new(Ellipse::new(9.0 * um, 4.5 * um)), c1, 0.3, 1e-3),
            part(Arc::new(Circle::new(4.5 * um)), c2, 0.0, 1e-5),
        ],
        other => panic!("unknown scene {other}"),
    };
    let fluid = FluidParams::water();
    // ELECTRIC_FREQUENCY (Hz): the same scene in an AC field, the particles at ε_r = 2.5.
    let frequency: f64 = std::env::var("ELECTRIC_FREQUENCY")
        .map(|v| v.parse().expect("ELECTRIC_FREQUENCY"))
        .unwrap_or(0.0);
    let electric = ElectricParams::dc(-0.5, 0.5).at_frequency(frequency);
    let particles: Vec<_> = if frequency > 0.0 {
        particles
            .into_iter()
            .map(|p| p.with_permittivity(2.5))
            .collect()
    } else {
        particles
    };
    let grid = Grid::new(w, w, cells, cells);
    let slab = SlabGrid::new(grid.clone(), comm, 5).expect("slab");
    let mut opts = ElectricOptions::default();
    if let Ok(v) = std::env::var("ELECTRIC_CONTROL_SPACING") {
        opts.control_spacing = v.parse().expect("ELECTRIC_CONTROL_SPACING");
    }
    // The particles whose curve data this rank holds in the (first) solve's geometry.
    let layout = slab
        .layout(Stagger::Cell, GHOST, false)
        .expect("electric layout");
    let geo = InterfaceGeometry::new(comm, &slab, &layout, &particles, opts.control_spacing)
        .expect("interface geometry");
    let own = layout.owned_x();
    let (held_particles, held_controls) = geo.held();
    let held = comm.gather_u64_to(
        0,
        &[
            own.start as u64,
            own.end as u64,
            held_particles as u64,
            held_controls as u64,
        ],
    );
    drop(geo);
    comm.reset_times();
    let sol = match std::env::var("ELECTRIC_MOVE") {
        // A warm-started second solve after every particle moved by dx (µm) along x.
        Ok(dx) => {
            let dx: f64 = dx.parse().expect("ELECTRIC_MOVE");
            let mut solver =
                ElectricSolver::new(&slab, comm, &electric, &fluid, opts).expect("electric solver");
            solver
                .solve(comm, &fluid, &electric, &particles)
                .expect("electric solve");
            let mut moved = particles.clone();
            for p in &mut moved {
                p.body.pose.center[0] += dx * um;
            }
            comm.reset_times();
            solver
                .solve(comm, &fluid, &electric, &moved)
                .expect("warm electric solve")
        }
        Err(_) => {
            solve_forces(&slab, comm, &electric, &fluid, &particles, opts).expect("electric solve")
        }
    };
    let t = sol.interface_traffic;
    let traffic = comm.gather_u64_to(
        0,
        &[
            t.residual_bytes,
            t.residuals,
            t.expand_bytes,
            t.expansions,
            sol.force_bytes,
            comm.times().bytes_sent,
        ],
    );
    let markers = depsim::physics::electrostatics::mst::gather_records(comm, &sol.markers);
    let mut report = ForcesReport::new(&grid, frequency, &sol);
    report.wall_time_seconds = 0.0;
    let phi_sum = comm.ordered_sum(&sol.potential.column_sums(|v, _, _| v));
    if comm.is_root() {
        println!("{}", serde_json::to_string(&report).unwrap());
        for (k, f) in sol.forces.iter().enumerate() {
            println!(
                "bits {k} {:016x} {:016x} {:016x} {:016x} {:016x}",
                f.force[0].to_bits(),
                f.force[1].to_bits(),
                f.torque.to_bits(),
                f.contour_force[0].to_bits(),
                f.contour_force[1].to_bits()
            );
        }
        println!("bits phi {:016x}", phi_sum.to_bits());
        for (r, h) in held.chunks_exact(4).enumerate() {
            println!("held {r} {} {} {} {}", h[0], h[1], h[2], h[3]);
        }
        for (r, t) in traffic.chunks_exact(6).enumerate() {
            let t: Vec<String> = t.iter().map(|v| v.to_string()).collect();
            println!("traffic {r} {}", t.join(" "));
        }
        if std::env::var("ELECTRIC_MARKERS").is_ok() {
            for m in &markers {
                println!(
                    "marker {} {} {:e} {:e} {:e} {:e}",
                    m.particle,
                    m.index,
                    m.field_fluid[0],
                    m.field_fluid[1],
                    m.traction[0],
                    m.traction[1]
                );
            }
        }
    }
}

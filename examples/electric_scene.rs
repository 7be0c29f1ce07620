//! DEP forces for the paper's case 2c-like scene (a large circle r = 9 µm and a small one
//! r = 4.5 µm, both σ = 1e-5 S/m, fluid 1e-4 S/m, 150 µm box, −0.5/+0.5 V, centres 21.25 µm
//! apart along 45° about the box centre), or a dissimilar ellipse + circle pair.
//!
//! `electric_scene [CELLS] [2c|ellipse]` prints the JSON force report and, per particle,
//! the bit patterns of force and torque (for the 1 vs N ranks comparison).

use decomposition::Environment;
use depsim::geometry::{Circle, Ellipse, Pose, Shape};
use depsim::grid::{Grid, SlabGrid};
use depsim::physics::electrostatics::{solve_forces, ElectricOptions, ForcesReport};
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
    let particles = match scene {
        "2c" => vec![
            part(Arc::new(Circle::new(9.0 * um)), c1, 0.0, 1e-5),
            part(Arc::new(Circle::new(4.5 * um)), c2, 0.0, 1e-5),
        ],
        "ellipse" => vec![
            part(Arc::new(Ellipse::new(9.0 * um, 4.5 * um)), c1, 0.3, 1e-3),
            part(Arc::new(Circle::new(4.5 * um)), c2, 0.0, 1e-5),
        ],
        other => panic!("unknown scene {other}"),
    };
    let fluid = FluidParams::water();
    let electric = ElectricParams {
        left_potential: -0.5,
        right_potential: 0.5,
    };
    let grid = Grid::new(w, w, cells, cells);
    let slab = SlabGrid::new(grid.clone(), comm, 5).expect("slab");
    let mut opts = ElectricOptions::default();
    if let Ok(v) = std::env::var("ELECTRIC_CONTROL_SPACING") {
        opts.control_spacing = v.parse().expect("ELECTRIC_CONTROL_SPACING");
    }
    let sol =
        solve_forces(&slab, comm, &electric, &fluid, &particles, opts).expect("electric solve");
    let mut report = ForcesReport::new(&grid, &sol);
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
        if std::env::var("ELECTRIC_MARKERS").is_ok() {
            for m in &sol.markers {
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

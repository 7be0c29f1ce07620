//! Drag on a cylinder translating midway between two walls (zero net flux) against Faxén's
//! series, and the cost of the solve.
//!
//! `cargo run --release --example hydro_drag -- NY K [SPACING [INSET [ASPECT2]]]`: channel height H = NY cells,
//! length ASPECT2 H / 2 (periodic, default 2H), radius a = K H/2. Prints one JSON line.

use decomposition::Environment;
use depsim::grid::{Grid, SlabGrid};
use depsim::physics::hydrodynamics::{HydroOptions, HydroSolver};
use depsim::physics::{FluidParams, NetFlux, Particle};

/// Faxén's drag coefficient `F / (μ U)` for a cylinder midway between plates a distance 2l
/// apart, `k = a / l` (Faxén 1946; quoted by Happel & Brenner, *Low Reynolds Number
/// Hydrodynamics*, 1965, §7-4, and Ben Richou, Ambari & Naciri, Chem. Eng. Sci. 59, 2004).
fn faxen(k: f64) -> f64 {
    let k2 = k * k;
    4.0 * std::f64::consts::PI
        / ((1.0 / k).ln() - 0.9157 + 1.7244 * k2 - 1.7302 * k2 * k2 + 2.4056 * k2 * k2 * k2
            - 4.5913 * k2 * k2 * k2 * k2)
}

fn main() {
    let env = Environment::init().unwrap();
    let comm = env.comm();
    let args: Vec<String> = std::env::args().collect();
    let ny: usize = args.get(1).map_or(64, |s| s.parse().unwrap());
    let k: f64 = args.get(2).map_or(0.2, |s| s.parse().unwrap());
    let spacing: f64 = args.get(3).map_or(2.0, |s| s.parse().unwrap());
    let aspect: usize = args.get(5).map_or(4, |s| s.parse().unwrap());
    let height = 100e-6;
    let grid = Grid::new(aspect as f64 * 0.5 * height, height, aspect * ny / 2, ny);
    let slab = SlabGrid::new(grid, comm, 2).unwrap();
    let fluid = FluidParams::water().with_net_flux(NetFlux::Zero);
    let a = k * height / 2.0;
    let particle = Particle::circle(a, [aspect as f64 * 0.25 * height, height / 2.0], 1e-5);
    let mut opts = HydroOptions {
        marker_spacing: spacing,
        ..Default::default()
    };
    if let Some(d) = args.get(4) {
        opts.marker_inset = d.parse().unwrap();
    }
    let mut solver = HydroSolver::new(&slab, &fluid, opts).unwrap();
    let force = 1e-9;
    let sol = solver
        .solve(
            comm,
            std::slice::from_ref(&particle),
            &[([force, 0.0], 0.0)],
        )
        .unwrap();
    let coeff = force / (fluid.viscosity * sol.velocities[0][0]);
    let sol_t = solver
        .solve(
            comm,
            std::slice::from_ref(&particle),
            &[([0.0, 0.0], 1e-14)],
        )
        .unwrap();
    let torque_coeff = 1e-14 / (fluid.viscosity * sol_t.angular_velocities[0] * a * a);
    if comm.is_root() {
        println!(
            "{{\"ny\":{ny},\"k\":{k},\"a_cells\":{:.2},\"markers\":{},\"drag\":{coeff:.6},\"faxen\":{:.6},\"drag_error\":{:.5},\"torque_coeff\":{torque_coeff:.6},\"iterations\":{},\"stokes_iterations\":{},\"residual\":{:.2e},\"rigidity\":{:.2e},\"seconds\":{:.3},\"torque_iterations\":{}}}",
            a / slab.grid.h,
            sol.markers,
            faxen(k),
            coeff / faxen(k) - 1.0,
            sol.iterations,
            sol.stokes_iterations,
            sol.residual,
            sol.rigidity_error,
            sol.wall_time,
            sol_t.iterations
        );
    }
}

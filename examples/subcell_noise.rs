//! Sub-cell smoothness of the coupled pieces: moves the small particle of a scene (default
//! case 2c) by δ in x and prints the DEP force, and the velocities under a fixed load, for
//! each δ. `cargo run --release --example subcell_noise -- [SCENE] [CELLS]`.

use decomposition::Environment;
use depsim::app::commands::{electric_options, hydro_options, slab_grid};
use depsim::physics::electrostatics::ElectricSolver;
use depsim::physics::hydrodynamics::HydroSolver;
use depsim::scene::{Limits, Scene};

fn main() {
    let env = Environment::init().unwrap();
    let comm = env.comm();
    let args: Vec<String> = std::env::args().collect();
    let path = args
        .get(1)
        .cloned()
        .unwrap_or("inputs/paper/2c.toml".into());
    let mut scene = Scene::load(std::path::Path::new(&path), &Limits::serial()).unwrap();
    if let Some(n) = args.get(2) {
        let n: usize = n.parse().unwrap();
        scene.grid = depsim::grid::Grid::new(scene.grid.width, scene.grid.height, n, n);
    }
    let h = scene.grid.h;
    let slab = slab_grid(&scene, comm).unwrap();
    let mut el = ElectricSolver::new(
        &slab,
        comm,
        &scene.electric,
        &scene.fluid,
        electric_options(&scene),
    )
    .unwrap();
    let mut hy = HydroSolver::new(&slab, &scene.fluid, hydro_options(&scene)).unwrap();
    let loads = [([0.0, 0.0], 0.0), ([1e-12, 0.0], 0.0)];
    let base = scene.particles.clone();
    for frac in [0.0, 0.02, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0] {
        let mut ps = base.clone();
        ps[1].body.pose.center[0] += frac * h;
        let e = el.solve(comm, &scene.fluid, &scene.electric, &ps).unwrap();
        let f0 = e.forces[0].dep_force();
        let f1 = e.forces[1].dep_force();
        let s1 = e.forces[1].force;
        let v = hy.solve(comm, &ps, &loads).unwrap();
        let dep: Vec<_> = e.forces.iter().map(|f| (f.dep_force(), f.torque)).collect();
        let w = hy.solve(comm, &ps, &dep).unwrap();
        if comm.is_root() {
            println!(
                "δ={frac:.2}h coupled U0=({:.5e},{:.5e}) U1=({:.5e},{:.5e}) w0={:.5e} w1={:.5e}",
                w.velocities[0][0],
                w.velocities[0][1],
                w.velocities[1][0],
                w.velocities[1][1],
                w.angular_velocities[0],
                w.angular_velocities[1]
            );
        }
        if comm.is_root() {
            println!(
                "δ={frac:.2}h F0=({:.5e},{:.5e}) F1=({:.5e},{:.5e}) F1s=({:.5e},{:.5e}) U0=({:.5e},{:.5e}) U1=({:.5e},{:.5e}) w1={:.4e} t_el={:.3} t_hy={:.3} its={}/{}",
                f0[0], f0[1], f1[0], f1[1], s1[0], s1[1],
                v.velocities[0][0], v.velocities[0][1], v.velocities[1][0], v.velocities[1][1], v.angular_velocities[1], e.wall_time, v.wall_time, e.iterations, v.iterations
            );
        }
    }
}

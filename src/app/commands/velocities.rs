//! `depsim velocities SCENE [--json]`: one coupled evaluation with the particles where the
//! scene puts them — the electric solve and Maxwell-stress forces, the short-range repulsion
//! and external loads, and the rigid-body Stokes solve for the velocities they drive.

use super::{coupled_model, reynolds_number, slab_grid, Error};
use crate::dynamics::mobility::FluidChoice;
use crate::dynamics::stepper::{BodyState, RateModel};
use crate::scene::Scene;
use decomposition::Comm;
use serde::Serialize;

#[derive(Debug, Clone, Serialize)]
pub struct ParticleVelocity {
    pub index: usize,
    /// Total load driving the particle (DEP + repulsion + external), N/m and N m/m.
    pub force: [f64; 2],
    pub torque: f64,
    /// The DEP part alone.
    pub dep_force: [f64; 2],
    pub dep_torque: f64,
    /// m/s and rad/s.
    pub velocity: [f64; 2],
    pub angular_velocity: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct VelocitiesReport {
    pub cells: [usize; 2],
    pub spacing: f64,
    pub fluid_model: String,
    pub reynolds_number: f64,
    pub particles: Vec<ParticleVelocity>,
    pub electric_interface_iterations: usize,
    pub constraint_iterations: usize,
    pub stokes_iterations: usize,
    pub constraint_residual: f64,
    pub rigidity_error: f64,
    pub mean_pressure_gradient: f64,
    pub wall_time_seconds: f64,
    /// Bytes each rank sent during the evaluation (set-up excluded), by rank: halo
    /// exchanges, transposes, owner exchanges and reductions (decomposition's counters).
    pub evaluation_bytes_sent: Vec<u64>,
}

/// The table `depsim velocities` prints without `--json`: the grid and solves, then a row
/// per particle (SI).
impl std::fmt::Display for VelocitiesReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "grid {} x {}; {}; {} constraint / {} Stokes iterations, residual {:.1e}, {:.3} s",
            self.cells[0],
            self.cells[1],
            self.fluid_model,
            self.constraint_iterations,
            self.stokes_iterations,
            self.constraint_residual,
            self.wall_time_seconds
        )?;
        writeln!(
            f,
            "particle  force_x (N/m)  force_y (N/m)  torque (N m/m)  vx (m/s)       vy (m/s)       omega (rad/s)"
        )?;
        for p in &self.particles {
            writeln!(
                f,
                "{:8}  {:+.6e}  {:+.6e}  {:+.6e}   {:+.6e}  {:+.6e}  {:+.6e}",
                p.index,
                p.force[0],
                p.force[1],
                p.torque,
                p.velocity[0],
                p.velocity[1],
                p.angular_velocity
            )?;
        }
        Ok(())
    }
}

pub fn velocities(scene: &Scene, comm: &Comm) -> Result<VelocitiesReport, Error> {
    let t0 = std::time::Instant::now();
    let slab = slab_grid(scene, comm)?;
    let mut model = coupled_model(scene, comm, &slab)?;
    let states: Vec<BodyState> = model.states();
    let before = comm.times();
    let evals = model.evaluate(0.0, &states)?;
    let sent = comm.times().since(&before).bytes_sent;
    let evaluation_bytes_sent = comm.all_gather_u64(&[sent]);
    let re = reynolds_number(scene, &evals);
    let (choice, mut fluid_model) = FluidChoice::decide(scene.fluid.model, re);
    if choice == FluidChoice::NavierStokes {
        fluid_model += "; these are the velocities of the steady Stokes flow it starts from";
    }
    let el = model.forces.last.as_ref().expect("evaluated");
    let hy = model.mobility.last.as_ref().expect("evaluated");
    let particles = evals
        .iter()
        .enumerate()
        .map(|(index, e)| ParticleVelocity {
            index,
            force: e.force,
            torque: e.torque,
            dep_force: el.forces[index].dep_force(),
            dep_torque: el.forces[index].torque,
            velocity: e.velocity,
            angular_velocity: e.angular_velocity,
        })
        .collect();
    Ok(VelocitiesReport {
        cells: [scene.grid.nx, scene.grid.ny],
        spacing: scene.grid.h,
        fluid_model,
        reynolds_number: re,
        particles,
        electric_interface_iterations: el.iterations,
        constraint_iterations: hy.iterations,
        stokes_iterations: hy.stokes_iterations,
        constraint_residual: hy.residual,
        rigidity_error: hy.rigidity_error,
        mean_pressure_gradient: hy.mean_pressure_gradient,
        wall_time_seconds: t0.elapsed().as_secs_f64(),
        evaluation_bytes_sent,
    })
}

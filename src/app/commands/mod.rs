//! What the subcommands compute, below the command-line parsing: each takes a validated
//! scene and the communicator and does its work collectively; rank 0 prints.

pub mod arrows;
pub mod check;
pub mod forces;
pub mod restart;
pub mod simulate;
pub mod spectrum;
pub mod velocities;

use crate::dynamics::coupled::CoupledModel;
use crate::dynamics::electric_forces::ElectricForces;
use crate::dynamics::mobility::FluidMobility;
use crate::dynamics::stepper::Evaluation;
use crate::grid::SlabGrid;
use crate::io::{plot_cell_field, FieldPlot, Outline};
use crate::physics::electrostatics::{ElectricOptions, ElectricSolution};
use crate::physics::hydrodynamics::HydroOptions;
use crate::physics::repulsion::Repulsion;
use crate::scene::{Scene, MIN_COLUMNS_PER_RANK};
use decomposition::{Comm, DecompositionError};

/// The scene's grid cut into slabs over the ranks of `comm`.
pub fn slab_grid(scene: &Scene, comm: &Comm) -> Result<SlabGrid, DecompositionError> {
    SlabGrid::new(scene.grid.clone(), comm, MIN_COLUMNS_PER_RANK)
}

/// Electric solver options from the scene's `[solver]` table.
pub fn electric_options(scene: &Scene) -> ElectricOptions {
    ElectricOptions {
        rtol: scene.solver.electric_tolerance,
        poisson_rtol: scene.solver.electric_tolerance * 1e-2,
        max_iters: scene.solver.max_iterations,
        restart: scene.solver.electric_restart,
        ..ElectricOptions::default()
    }
}

/// Rigid-body solver options from the scene's `[solver]` table.
pub fn hydro_options(scene: &Scene) -> HydroOptions {
    HydroOptions {
        method: scene.coupling,
        rtol: scene.solver.fluid_tolerance,
        stokes_rtol: scene.solver.fluid_tolerance * 1e-2,
        max_iterations: scene.solver.max_iterations,
        restart: scene.solver.fluid_restart,
        ..HydroOptions::default()
    }
}

/// The scene's repulsion, `None` when switched off (`strength = 0`).
pub fn repulsion(scene: &Scene) -> Option<Repulsion> {
    (scene.repulsion.strength > 0.0).then_some(Repulsion {
        strength: scene.repulsion.strength,
        range: scene.repulsion.range,
    })
}

pub type Error = Box<dyn std::error::Error + Send + Sync>;

/// The coupled electric + Stokes model of a scene, particles at their scene positions.
pub fn coupled_model<'c>(
    scene: &Scene,
    comm: &'c Comm,
    slab: &SlabGrid,
) -> Result<CoupledModel<ElectricForces<'c>, FluidMobility<'c>>, Error> {
    let electric = ElectricForces::new(
        comm,
        slab,
        scene.electric,
        scene.fluid,
        electric_options(scene),
    )?;
    let mobility = FluidMobility::new(
        comm,
        slab,
        &scene.fluid,
        hydro_options(scene),
        scene.time.cfl,
    )?;
    let g = &scene.grid;
    Ok(CoupledModel::new(
        scene.particles.clone(),
        electric,
        mobility,
        repulsion(scene),
        g.width,
        g.height,
    ))
}

/// Largest particle Reynolds number `ρ |U| (2 a) / μ` of an evaluation (`a` the reach).
pub fn reynolds_number(scene: &Scene, evals: &[Evaluation]) -> f64 {
    let f = &scene.fluid;
    scene
        .particles
        .iter()
        .zip(evals)
        .map(|(p, e)| {
            f.density * e.velocity[0].hypot(e.velocity[1]) * 2.0 * p.body.shape.bounding_radius()
                / f.viscosity
        })
        .fold(0.0, f64::max)
}

/// Equipotentials drawn over |E|: lines of φ at this many equal steps between its extremes,
/// as in the paper's field figures (one per 4% of the electrode voltage).
pub const EQUIPOTENTIALS: usize = 24;

/// |E| with equipotentials, the particle outlines and every fourth marker's Maxwell-stress
/// traction outside its particle (collective; rank 0 draws). `view`: the part of the domain
/// shown, metres.
pub fn draw_field(
    comm: &Comm,
    path: &std::path::Path,
    grid: &crate::grid::Grid,
    particles: &[crate::physics::Particle],
    sol: &ElectricSolution,
    title: &str,
    view: Option<[f64; 4]>,
) -> Result<(), Error> {
    let outlines: Vec<Outline> = particles.iter().map(Outline::of_particle).collect();
    // The markers come to rank 0, which draws, only for the picture.
    let markers = crate::physics::electrostatics::mst::gather_records(comm, &sol.markers);
    let (arrows, arrow_length) = if comm.is_root() {
        arrows::traction_arrows(particles, &markers, 4)
    } else {
        (Vec::new(), 0.0)
    };
    let style = FieldPlot {
        title,
        label: "|E| (V/m)",
        outlines: &outlines,
        arrow_length,
        contour_levels: EQUIPOTENTIALS,
        view,
        ..FieldPlot::default()
    };
    plot_cell_field(
        comm,
        path,
        grid,
        &sol.field_magnitude,
        Some(&sol.potential),
        &arrows,
        &style,
    )?;
    Ok(())
}

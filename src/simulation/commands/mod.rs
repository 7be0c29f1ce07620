//! What the subcommands compute, below the command-line parsing: each takes a validated
//! scene and the communicator and does its work collectively; rank 0 prints.

pub mod forces;

use crate::grid::SlabGrid;
use crate::physics::electrostatics::ElectricOptions;
use crate::simulation::scene::{Scene, MIN_COLUMNS_PER_RANK};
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
        ..ElectricOptions::default()
    }
}

//! The JSON report of `depsim forces` (SI units, keys spelled out).

use super::ElectricSolution;
use crate::grid::Grid;

#[derive(Debug, Clone, serde::Serialize)]
pub struct GridReport {
    pub cells: [usize; 2],
    /// Cell size, m.
    pub spacing: f64,
    /// Domain width and height, m.
    pub size: [f64; 2],
}

#[derive(Debug, Clone, serde::Serialize)]
pub struct ParticleReport {
    pub index: usize,
    /// N/m.
    pub force: [f64; 2],
    /// N m/m.
    pub torque: f64,
    /// Cross-check by a fluid contour integral, N/m and N m/m.
    pub contour_force: [f64; 2],
    pub contour_torque: f64,
    /// m.
    pub contour_offset: f64,
}

#[derive(Debug, Clone, serde::Serialize)]
pub struct ForcesReport {
    pub grid: GridReport,
    pub particles: Vec<ParticleReport>,
    pub interface_iterations: usize,
    pub poisson_iterations: usize,
    pub relative_residual: f64,
    pub wall_time_seconds: f64,
}

impl ForcesReport {
    pub fn new(grid: &Grid, sol: &ElectricSolution) -> Self {
        Self {
            grid: GridReport {
                cells: [grid.nx, grid.ny],
                spacing: grid.h,
                size: [grid.width, grid.height],
            },
            particles: sol
                .forces
                .iter()
                .enumerate()
                .map(|(index, f)| ParticleReport {
                    index,
                    force: f.force,
                    torque: f.torque,
                    contour_force: f.contour_force,
                    contour_torque: f.contour_torque,
                    contour_offset: f.contour_offset,
                })
                .collect(),
            interface_iterations: sol.iterations,
            poisson_iterations: sol.poisson_iterations,
            relative_residual: sol.residual,
            wall_time_seconds: sol.wall_time,
        }
    }
}

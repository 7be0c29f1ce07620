//! The report of `depsim forces`: JSON (SI units, keys spelled out) through serde, and a
//! table through `Display`.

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
    /// DEP force, N/m: the fluid-contour integral (the more accurate, docs/electric.md).
    pub force: [f64; 2],
    /// DEP torque, N m/m: the surface integral.
    pub torque: f64,
    /// The force by the surface integral on the boundary markers, N/m.
    pub surface_force: [f64; 2],
    /// Cross-check by a fluid contour integral, N/m and N m/m.
    pub contour_force: [f64; 2],
    pub contour_torque: f64,
    /// m.
    pub contour_offset: f64,
}

#[derive(Debug, Clone, serde::Serialize)]
pub struct ForcesReport {
    pub grid: GridReport,
    /// Field frequency, Hz (0: DC). In AC the forces and torques are averages over a period
    /// of the field, for electrode potentials given as amplitudes.
    pub frequency_hz: f64,
    pub particles: Vec<ParticleReport>,
    pub interface_iterations: usize,
    pub poisson_iterations: usize,
    pub relative_residual: f64,
    pub wall_time_seconds: f64,
}

/// The table `depsim forces` prints without `--json`: the grid and solve, then a row per
/// particle (N/m, N m/m).
impl std::fmt::Display for ForcesReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let g = &self.grid;
        writeln!(
            f,
            "grid {} x {}, h = {:.4} µm; {} interface / {} Poisson iterations, residual {:.1e}, {:.3} s",
            g.cells[0],
            g.cells[1],
            g.spacing * 1e6,
            self.interface_iterations,
            self.poisson_iterations,
            self.relative_residual,
            self.wall_time_seconds
        )?;
        if self.frequency_hz > 0.0 {
            writeln!(
                f,
                "AC at {:e} Hz: time-averaged forces and torques (as f -> 0, half the DC force at \
                 the same peak potentials)",
                self.frequency_hz
            )?;
        }
        writeln!(
            f,
            "particle  force_x (N/m)  force_y (N/m)  torque (N m/m)  surface_x      surface_y"
        )?;
        for p in &self.particles {
            writeln!(
                f,
                "{:8}  {:+.6e}  {:+.6e}  {:+.6e}   {:+.6e}  {:+.6e}",
                p.index, p.force[0], p.force[1], p.torque, p.surface_force[0], p.surface_force[1]
            )?;
        }
        Ok(())
    }
}

impl ForcesReport {
    pub fn new(grid: &Grid, frequency_hz: f64, sol: &ElectricSolution) -> Self {
        Self {
            frequency_hz,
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
                    force: f.dep_force(),
                    torque: f.torque,
                    surface_force: f.force,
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

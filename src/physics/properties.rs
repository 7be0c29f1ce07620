//! Material and boundary parameters, SI units.

/// Vacuum permittivity, F/m (CODATA 2018).
pub const EPSILON_0: f64 = 8.854_187_812_8e-12;

/// Electrode potentials: `φ(0, y) = left`, `φ(W, y) = right`; insulated walls at y = 0, H.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElectricParams {
    pub left_potential: f64,
    pub right_potential: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FluidModel {
    Stokes,
    NavierStokes,
    /// Stokes when the particle Reynolds number is below 1e-2, else Navier–Stokes.
    Auto,
}

/// The flux condition of the fluid is the Stokes solver's own type.
pub use crate::solvers::stokes::NetFlux;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FluidParams {
    /// σ_f, S/m.
    pub conductivity: f64,
    /// ε_r, dimensionless.
    pub relative_permittivity: f64,
    /// μ, Pa s.
    pub viscosity: f64,
    /// ρ, kg/m³.
    pub density: f64,
    pub model: FluidModel,
    pub net_flux: NetFlux,
}

impl FluidParams {
    /// Absolute permittivity ε_f = ε_r ε_0, F/m.
    pub fn permittivity(&self) -> f64 {
        self.relative_permittivity * EPSILON_0
    }
}

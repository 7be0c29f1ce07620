//! Material and boundary parameters, SI units.

/// Vacuum permittivity, F/m (CODATA 2018).
pub const EPSILON_0: f64 = 8.854_187_812_8e-12;

/// A conductivity σ (S/m) that fails [`check_conductivity`].
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("must be positive and finite, got {0} S/m")]
pub struct ConductivityError(pub f64);

/// The one rule for every conductivity, the fluid's and each particle's: positive and finite
/// (σ = 0 makes the interface condition `σ_f ∂_n φ⁺ = σ_k ∂_n φ⁻` degenerate). Scene
/// validation and the electric solver both apply it.
pub fn check_conductivity(sigma: f64) -> Result<f64, ConductivityError> {
    if sigma > 0.0 && sigma.is_finite() {
        Ok(sigma)
    } else {
        Err(ConductivityError(sigma))
    }
}

/// The rule for a particle's conductivity in an AC field: non-negative and finite (a pure
/// dielectric, σ = 0, is allowed: its admittivity iωε_0ε_r is then non-zero).
pub fn check_ac_conductivity(sigma: f64) -> Result<f64, AcConductivityError> {
    if sigma >= 0.0 && sigma.is_finite() {
        Ok(sigma)
    } else {
        Err(AcConductivityError(sigma))
    }
}

/// A particle conductivity that fails [`check_ac_conductivity`].
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("must be non-negative and finite, got {0} S/m")]
pub struct AcConductivityError(pub f64);

/// Complex admittivity `σ* = σ + iωε_0ε_r` (S/m) of a material of conductivity σ (S/m) and
/// relative permittivity ε_r at angular frequency ω (rad/s).
pub fn admittivity(sigma: f64, eps_r: f64, omega: f64) -> num_complex::Complex64 {
    num_complex::Complex64::new(sigma, omega * EPSILON_0 * eps_r)
}

/// Electrode potentials: `φ(0, y) = left`, `φ(W, y) = right`; insulated walls at y = 0, H.
/// In AC (`frequency > 0`) the potentials are the amplitudes of `Re(φ̂ e^{iωt})`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElectricParams {
    pub left_potential: f64,
    pub right_potential: f64,
    /// Field frequency f, Hz; 0 for DC.
    pub frequency: f64,
}

impl ElectricParams {
    /// A DC field between the electrodes.
    pub fn dc(left_potential: f64, right_potential: f64) -> Self {
        Self {
            left_potential,
            right_potential,
            frequency: 0.0,
        }
    }

    /// The same electrodes driven at `frequency` (Hz).
    pub fn at_frequency(self, frequency: f64) -> Self {
        Self { frequency, ..self }
    }

    /// Angular frequency ω = 2π f, rad/s.
    pub fn angular_frequency(&self) -> f64 {
        std::f64::consts::TAU * self.frequency
    }

    /// True for an AC field (`frequency > 0`).
    pub fn is_ac(&self) -> bool {
        self.frequency > 0.0
    }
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
    /// A fluid of conductivity σ_f (S/m), relative permittivity ε_r, viscosity μ (Pa s) and
    /// density ρ (kg/m³); Stokes model, free net flux.
    pub fn new(
        conductivity: f64,
        relative_permittivity: f64,
        viscosity: f64,
        density: f64,
    ) -> Self {
        Self {
            conductivity,
            relative_permittivity,
            viscosity,
            density,
            model: FluidModel::Stokes,
            net_flux: NetFlux::Free,
        }
    }

    /// The electrolyte of the paper's scenes and the scene-file defaults: σ_f = 1e-4 S/m,
    /// ε_r = 80 (water), μ = 1e-3 Pa s, ρ = 1000 kg/m³.
    pub fn water() -> Self {
        Self::new(1e-4, 80.0, 1e-3, 1000.0)
    }

    /// The same fluid with another model.
    pub fn with_model(self, model: FluidModel) -> Self {
        Self { model, ..self }
    }

    /// The same fluid with another net-flux condition.
    pub fn with_net_flux(self, net_flux: NetFlux) -> Self {
        Self { net_flux, ..self }
    }

    /// Absolute permittivity ε_f = ε_r ε_0, F/m.
    pub fn permittivity(&self) -> f64 {
        self.relative_permittivity * EPSILON_0
    }
}

//! The scene file as written: serde structs mirroring the TOML, lengths still in µm.
//!
//! Every struct rejects unknown keys (`deny_unknown_fields`) and every leaf is an `Option`,
//! so that serde decides only names and types; whether a key is required, and every range
//! check, is the business of [`super::validate`], which can then report all problems at once
//! instead of stopping at the first missing key. Pairs are `Vec`s, not arrays, so that a
//! wrong length is reported in words (serde's `[T; 2]` ignores surplus entries).

use serde::Deserialize;

/// The whole file: one table per section plus the `[[particles]]` array.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawScene {
    pub domain: Option<RawDomain>,
    pub electric: Option<RawElectric>,
    pub fluid: Option<RawFluid>,
    pub particles: Option<Vec<RawParticle>>,
    pub time: Option<RawTime>,
    pub output: Option<RawOutput>,
    pub repulsion: Option<RawRepulsion>,
    pub solver: Option<RawSolver>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawDomain {
    /// µm.
    pub width: Option<f64>,
    /// µm.
    pub height: Option<f64>,
    /// Cells in x and y; signed so that a negative count gets a range message, not a type one.
    pub cells: Option<Vec<i64>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawElectric {
    /// V.
    pub left_potential: Option<f64>,
    /// V.
    pub right_potential: Option<f64>,
    /// Hz; absent or 0 for DC.
    pub frequency: Option<f64>,
    /// What the electrode potentials are in AC: amplitudes (the default) or rms values.
    pub potentials: Option<RawPotentials>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RawPotentials {
    Amplitude,
    Rms,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RawModel {
    Stokes,
    NavierStokes,
    Auto,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RawNetFlux {
    Free,
    Zero,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RawCoupling {
    Interface,
    Multiblob,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawFluid {
    /// S/m.
    pub conductivity: Option<f64>,
    pub relative_permittivity: Option<f64>,
    /// Pa s.
    pub viscosity: Option<f64>,
    /// kg/m³.
    pub density: Option<f64>,
    pub model: Option<RawModel>,
    pub net_flux: Option<RawNetFlux>,
    /// How rigid particles enter the flow.
    pub coupling: Option<RawCoupling>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RawShape {
    Circle,
    Ellipse,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawParticle {
    pub shape: Option<RawShape>,
    /// µm, circles only.
    pub radius: Option<f64>,
    /// µm, ellipses only: along the body x axis, then body y.
    pub semi_axes: Option<Vec<f64>>,
    /// Degrees, counter-clockwise from +x.
    pub angle: Option<f64>,
    /// µm.
    pub center: Option<Vec<f64>>,
    /// S/m.
    pub conductivity: Option<f64>,
    /// Relative permittivity; required in AC.
    pub relative_permittivity: Option<f64>,
    /// N/m.
    pub external_force: Option<Vec<f64>>,
    /// N m/m.
    pub external_torque: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTime {
    /// s.
    pub end: Option<f64>,
    /// s.
    pub max_step: Option<f64>,
    /// Largest particle displacement per step, in grid cells.
    pub max_displacement: Option<f64>,
    /// Largest particle rotation per step, degrees.
    pub max_rotation: Option<f64>,
    /// Local error tolerance per step, µm.
    pub tolerance: Option<f64>,
    /// Advective Courant number bound of Navier–Stokes mode.
    pub cfl: Option<f64>,
    /// Time-stepping scheme.
    pub scheme: Option<RawScheme>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RawScheme {
    Adams,
    Heun,
    BogackiShampine,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawOutput {
    pub directory: Option<String>,
    /// s.
    pub every: Option<f64>,
    /// s.
    pub checkpoint_every: Option<f64>,
    pub fields: Option<bool>,
    pub png: Option<bool>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRepulsion {
    /// N/m.
    pub strength: Option<f64>,
    /// µm.
    pub range: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSolver {
    pub electric_tolerance: Option<f64>,
    pub fluid_tolerance: Option<f64>,
    pub max_iterations: Option<i64>,
    /// GMRES restart lengths (basis vectors kept) of the electric interface and the
    /// rigid-body constraint systems.
    pub electric_restart: Option<i64>,
    pub fluid_restart: Option<i64>,
}

//! Physics: material properties, particles, electrostatics, Maxwell stress, hydrodynamics.

pub mod ac;
pub mod electrostatics;
pub mod hydrodynamics;
pub mod motion;
pub mod multipole;
mod particle;
mod properties;
pub mod repulsion;

pub use particle::Particle;
pub use properties::{
    admittivity, check_ac_conductivity, check_conductivity, AcConductivityError, ConductivityError,
    ElectricParams, FluidModel, FluidParams, NetFlux, EPSILON_0,
};

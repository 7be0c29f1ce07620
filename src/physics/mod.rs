//! Physics: material properties, particles, electrostatics, Maxwell stress, hydrodynamics.

pub mod hydrodynamics;
mod particle;
mod properties;

pub use particle::Particle;
pub use properties::{ElectricParams, FluidModel, FluidParams, NetFlux, EPSILON_0};

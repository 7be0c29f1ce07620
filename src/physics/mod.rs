//! Physics: material properties, particles, electrostatics, Maxwell stress, hydrodynamics.

pub mod electrostatics;
pub mod hydrodynamics;
pub mod motion;
pub mod multipole;
mod particle;
mod properties;
pub mod repulsion;

pub use particle::Particle;
pub use properties::{
    check_conductivity, ConductivityError, ElectricParams, FluidModel, FluidParams, NetFlux,
    EPSILON_0,
};

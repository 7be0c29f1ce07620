//! Dynamics: the coupled particle problem in time.
//!
//! [`coupled::CoupledModel`] turns particle states into rates (electric forces →
//! [`electric_forces`], loads, rigid velocities → [`mobility`]); [`stepper::Heun`] advances
//! them with an adaptive step; [`time_loop::march`] steps from output time to output time,
//! writes the trajectory rows and checkpoints ([`crate::io`]) and restarts from a checkpoint.

pub mod coupled;
pub mod electric_forces;
pub mod error;
pub mod mobility;
pub mod stepper;
pub mod time_loop;

pub use error::{ModelError, RunError, SolverError};

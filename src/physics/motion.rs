//! The state of a rigid particle and its rates: what the time stepper advances, the
//! trajectories record and the checkpoints keep.
//!
//! ```text
//!   state  (c_k, α_k)                      BodyState
//!   rates  (U_k, Ω_k) = (dc_k/dt, dα_k/dt)   with the load (F_k, τ_k) that drives them: Evaluation
//! ```

use crate::geometry::Vec2;

/// Position and orientation of one particle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyState {
    pub center: Vec2,
    pub angle: f64,
}

/// What one evaluation of the coupled problem gives for one particle.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Evaluation {
    pub velocity: Vec2,
    pub angular_velocity: f64,
    pub force: Vec2,
    pub torque: f64,
}

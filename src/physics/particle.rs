//! A rigid particle: its shape, where it is, what it conducts, and any external load.

use crate::geometry::{Pose, Shape, Vec2};
use std::sync::Arc;

#[derive(Debug, Clone)]
pub struct Particle {
    pub shape: Arc<dyn Shape>,
    pub pose: Pose,
    /// Electric conductivity σ_k, S/m.
    pub conductivity: f64,
    /// External force added to the DEP force, N/m.
    pub external_force: Vec2,
    /// External torque added to the DEP torque, N m/m.
    pub external_torque: f64,
}

impl Particle {
    /// Level set in domain coordinates: negative inside.
    pub fn level_set(&self, x: Vec2) -> f64 {
        self.shape.level_set(self.pose.to_body(x))
    }
}

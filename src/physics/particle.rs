//! A rigid particle: its body (shape and pose), what it conducts, and any external load.

use crate::geometry::{Body, Circle, Pose, Shape, Vec2};
use std::sync::Arc;

#[derive(Debug, Clone)]
pub struct Particle {
    /// Shape and where it is.
    pub body: Body,
    /// Electric conductivity σ_k, S/m.
    pub conductivity: f64,
    /// Relative permittivity ε_k; enters only in AC, through σ*_k = σ_k + iωε_0ε_k.
    pub relative_permittivity: f64,
    /// External force added to the DEP force, N/m.
    pub external_force: Vec2,
    /// External torque added to the DEP torque, N m/m.
    pub external_torque: f64,
}

impl Particle {
    /// `shape` placed at `pose`, conductivity σ (S/m), no external load.
    pub fn new(shape: Arc<dyn Shape>, pose: Pose, conductivity: f64) -> Self {
        Self {
            body: Body::new(shape, pose),
            conductivity,
            relative_permittivity: 0.0,
            external_force: [0.0; 2],
            external_torque: 0.0,
        }
    }

    /// A circle of `radius` (m) centred at `center`, at angle 0.
    pub fn circle(radius: f64, center: Vec2, conductivity: f64) -> Self {
        Self::new(
            Arc::new(Circle::new(radius)),
            Pose::new(center, 0.0),
            conductivity,
        )
    }

    /// The same particle with relative permittivity `eps_r` (for AC fields).
    pub fn with_permittivity(self, eps_r: f64) -> Self {
        Self {
            relative_permittivity: eps_r,
            ..self
        }
    }

    /// The same particle with the external force (N/m) and torque (N m/m) added to its loads.
    pub fn with_external_load(self, force: Vec2, torque: f64) -> Self {
        Self {
            external_force: force,
            external_torque: torque,
            ..self
        }
    }
}

impl AsRef<Body> for Particle {
    fn as_ref(&self) -> &Body {
        &self.body
    }
}

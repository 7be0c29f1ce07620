//! A placed shape: the geometry of one rigid particle, `x = c + R(α) X` for the body-frame
//! curve `X(t)` of its [`Shape`].
//!
//! Everything the grid operators need of a particle is here; what it is made of (its
//! conductivity, its loads) belongs to `physics::Particle`, which wraps a [`Body`].

use super::{contact, Contact, Pose, Shape, Vec2};
use std::sync::Arc;

#[derive(Debug, Clone)]
pub struct Body {
    pub shape: Arc<dyn Shape>,
    pub pose: Pose,
}

impl Body {
    pub fn new(shape: Arc<dyn Shape>, pose: Pose) -> Self {
        Self { shape, pose }
    }

    /// The pose that places the shape on the grid: the body's own, except that a shape
    /// a rotation leaves unchanged (a circle) is placed unrotated. Its markers, control points
    /// and contours then stay where they are as it spins, so its discretisation, and every
    /// force and velocity computed from it, do not depend on its angle: a spinning circle
    /// sees the same interface data at every angle.
    pub fn frame(&self) -> Pose {
        if self.shape.is_rotation_invariant() {
            Pose::new(self.pose.center, 0.0)
        } else {
            self.pose
        }
    }

    /// Level set in domain coordinates: negative inside.
    pub fn level_set(&self, x: Vec2) -> f64 {
        self.shape.level_set(self.frame().to_body(x))
    }

    /// Closest approach to `other` ([`contact`] of the two frames).
    pub fn contact(&self, other: &Body) -> Contact {
        contact(
            self.shape.as_ref(),
            &self.frame(),
            other.shape.as_ref(),
            &other.frame(),
        )
    }
}

impl AsRef<Body> for Body {
    fn as_ref(&self) -> &Body {
        self
    }
}

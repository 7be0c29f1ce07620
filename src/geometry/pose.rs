//! Placement of a body-frame shape in the domain: `x = c + R(α) X`.

use super::Vec2;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Centre, metres.
    pub center: Vec2,
    /// Orientation, radians, counter-clockwise from +x.
    pub angle: f64,
}

impl Pose {
    pub fn new(center: Vec2, angle: f64) -> Self {
        Self { center, angle }
    }

    /// Body-frame vector rotated into the domain frame.
    pub fn rotate(&self, v: Vec2) -> Vec2 {
        let (s, c) = self.angle.sin_cos();
        [c * v[0] - s * v[1], s * v[0] + c * v[1]]
    }

    /// Domain-frame vector rotated into the body frame.
    pub fn unrotate(&self, v: Vec2) -> Vec2 {
        let (s, c) = self.angle.sin_cos();
        [c * v[0] + s * v[1], -s * v[0] + c * v[1]]
    }

    /// Body-frame point to domain frame.
    pub fn to_world(&self, p: Vec2) -> Vec2 {
        let r = self.rotate(p);
        [self.center[0] + r[0], self.center[1] + r[1]]
    }

    /// Domain-frame point to body frame.
    pub fn to_body(&self, p: Vec2) -> Vec2 {
        self.unrotate([p[0] - self.center[0], p[1] - self.center[1]])
    }
}

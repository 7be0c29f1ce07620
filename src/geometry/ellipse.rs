//! Ellipse with semi-axes `a` (body x) and `b` (body y): `X(t) = (a cos t, b sin t)`.
//!
//! Level set `φ(x) = (sqrt((x/a)² + (y/b)²) - 1) · min(a, b)`: zero on the curve, negative
//! inside, gradient of order one near the curve (not a distance away from it).

use super::{Shape, Vec2};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ellipse {
    pub a: f64,
    pub b: f64,
}

impl Ellipse {
    pub fn new(a: f64, b: f64) -> Self {
        Self { a, b }
    }
}

impl Shape for Ellipse {
    fn point(&self, t: f64) -> Vec2 {
        [self.a * t.cos(), self.b * t.sin()]
    }
    fn tangent(&self, t: f64) -> Vec2 {
        [-self.a * t.sin(), self.b * t.cos()]
    }
    fn second_derivative(&self, t: f64) -> Vec2 {
        [-self.a * t.cos(), -self.b * t.sin()]
    }
    fn level_set(&self, p: Vec2) -> f64 {
        ((p[0] / self.a).hypot(p[1] / self.b) - 1.0) * self.a.min(self.b)
    }
    fn level_set_gradient(&self, p: Vec2) -> Vec2 {
        let r = (p[0] / self.a).hypot(p[1] / self.b);
        let m = self.a.min(self.b);
        if r == 0.0 {
            return [1.0, 0.0];
        }
        [
            m * p[0] / (self.a * self.a * r),
            m * p[1] / (self.b * self.b * r),
        ]
    }
    fn bounding_radius(&self) -> f64 {
        self.a.max(self.b)
    }
    fn min_half_width(&self) -> f64 {
        self.a.min(self.b)
    }
    fn is_rotation_invariant(&self) -> bool {
        self.a == self.b
    }
    /// Maximiser of `(a cos t, b sin t)·d`: `(a² d_x, b² d_y) / sqrt(a² d_x² + b² d_y²)`.
    fn support_point(&self, dir: Vec2) -> Vec2 {
        let s = (self.a * dir[0]).hypot(self.b * dir[1]);
        [self.a * self.a * dir[0] / s, self.b * self.b * dir[1] / s]
    }
    fn initial_parameter(&self, p: Vec2) -> f64 {
        (p[1] / self.b).atan2(p[0] / self.a)
    }
}

//! Circle of radius `r`: `X(t) = r (cos t, sin t)`, level set `|x| - r` (a signed distance).

use super::{Shape, Vec2};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle {
    pub radius: f64,
}

impl Circle {
    pub fn new(radius: f64) -> Self {
        Self { radius }
    }
}

impl Shape for Circle {
    fn point(&self, t: f64) -> Vec2 {
        [self.radius * t.cos(), self.radius * t.sin()]
    }
    fn tangent(&self, t: f64) -> Vec2 {
        [-self.radius * t.sin(), self.radius * t.cos()]
    }
    fn second_derivative(&self, t: f64) -> Vec2 {
        [-self.radius * t.cos(), -self.radius * t.sin()]
    }
    fn level_set(&self, p: Vec2) -> f64 {
        p[0].hypot(p[1]) - self.radius
    }
    fn level_set_gradient(&self, p: Vec2) -> Vec2 {
        let r = p[0].hypot(p[1]);
        if r == 0.0 {
            [1.0, 0.0]
        } else {
            [p[0] / r, p[1] / r]
        }
    }
    fn bounding_radius(&self) -> f64 {
        self.radius
    }
    fn min_half_width(&self) -> f64 {
        self.radius
    }
    fn is_rotation_invariant(&self) -> bool {
        true
    }
    fn support_point(&self, dir: Vec2) -> Vec2 {
        [self.radius * dir[0], self.radius * dir[1]]
    }
    fn curvature(&self, _t: f64) -> f64 {
        1.0 / self.radius
    }
}

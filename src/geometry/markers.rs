//! Boundary markers: points on a placed shape at equal steps of the curve parameter, with
//! the quadrature weight `|X'(t)| Δt` of the trapezoidal rule (spectrally accurate for
//! smooth closed curves) and the outward normal.

use super::{Pose, Shape, Vec2};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Marker {
    /// Curve parameter.
    pub t: f64,
    /// Domain-frame position, metres.
    pub x: Vec2,
    /// Outward unit normal, domain frame.
    pub normal: Vec2,
    /// Arc-length quadrature weight, metres.
    pub weight: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct MarkerSet {
    pub markers: Vec<Marker>,
}

impl MarkerSet {
    /// `n` markers at equal parameter steps.
    pub fn uniform(shape: &dyn Shape, pose: &Pose, n: usize) -> Self {
        let dt = std::f64::consts::TAU / n as f64;
        let markers = (0..n)
            .map(|k| {
                let t = k as f64 * dt;
                Marker {
                    t,
                    x: pose.to_world(shape.point(t)),
                    normal: pose.rotate(shape.normal(t)),
                    weight: shape.speed(t) * dt,
                }
            })
            .collect();
        Self { markers }
    }

    /// Markers about `spacing` apart in arc length (at least 16, see [`symmetric_count`]).
    pub fn with_spacing(shape: &dyn Shape, pose: &Pose, spacing: f64) -> Self {
        Self::uniform(
            shape,
            pose,
            symmetric_count(shape.perimeter() / spacing, 16),
        )
    }

    pub fn len(&self) -> usize {
        self.markers.len()
    }

    pub fn is_empty(&self) -> bool {
        self.markers.is_empty()
    }
}

/// Number of equally spaced parameter points for about `n` (at least `min`), rounded up to a
/// multiple of 4: then `t → −t`, `t → π − t` and `t → t + π` map the point set onto itself, so
/// a scene that is mirror- or point-symmetric is discretised symmetrically too (circles and
/// ellipses are parametrised symmetrically about their axes).
pub fn symmetric_count(n: f64, min: usize) -> usize {
    (n.ceil() as usize).max(min).next_multiple_of(4)
}

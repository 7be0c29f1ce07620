//! Control points of one boundary at equal steps of arc length, where the force density is
//! carried.
//!
//! A curve's parameter t is not arc length (an ellipse's equal parameter steps crowd at its
//! tips, 0.5 of the mean spacing at 2:1), and control points closer than about 1.7 cells
//! leave a force pattern that the grid cannot see: the discrete mobility gets a near-null
//! mode there (measured: a 9 × 4.5 µm ellipse at 320² cells, equal parameter steps 2 cells
//! on average, a mode localised at the tips with singular value 0.014 against 0.06 for the
//! rest; GMRES slowed and the velocities erred by per cent). So the points sit at equal arc
//! length, `s_m = m P/N`, and data on them are functions of s, interpolated and
//! differentiated as trigonometric polynomials in `2π s/P` ([`super::spectral`]).
//!
//! Arc length from the speed's Fourier series: with `|X'(t)| = a₀ + Σ (a_k cos kt + b_k sin kt)`
//! (from 1024 samples), `s(t) = a₀ t + Σ (a_k sin kt + b_k (1 − cos kt))/k`, and `t(s)` by
//! Newton's method on it.

use crate::geometry::{Pose, Shape, Vec2};
use rustfft::num_complex::Complex64 as C;
use rustfft::FftPlanner;
use std::f64::consts::TAU;

/// Samples of the speed for its Fourier series.
pub const SAMPLES: usize = 1024;

/// The arc-length function of a shape.
#[derive(Debug, Clone)]
pub struct ArcLength {
    a0: f64,
    /// `(a_k, b_k)` for k = 1, 2, ...
    ab: Vec<(f64, f64)>,
}

impl ArcLength {
    pub fn new(shape: &dyn Shape) -> Self {
        let n = SAMPLES;
        let mut c: Vec<C> = (0..n)
            .map(|m| C::new(shape.speed(TAU * m as f64 / n as f64), 0.0))
            .collect();
        FftPlanner::new().plan_fft_forward(n).process(&mut c);
        let s = 1.0 / n as f64;
        let a0 = c[0].re * s;
        let mut ab: Vec<(f64, f64)> = (1..n / 2)
            .map(|k| (2.0 * c[k].re * s, -2.0 * c[k].im * s))
            .collect();
        // Drop the trailing harmonics at rounding level (all of a circle's; a 2:1 ellipse
        // keeps about 30): `s(t)` is evaluated for every crossed row term, and summing 511
        // sines there dominated building the geometry of hundreds of bodies.
        let keep = ab
            .iter()
            .rposition(|(a, b)| a.abs() + b.abs() > 1e-15 * a0)
            .map_or(0, |k| k + 1);
        ab.truncate(keep);
        Self { a0, ab }
    }

    /// The perimeter.
    pub fn perimeter(&self) -> f64 {
        self.a0 * TAU
    }

    /// `s(t)`, arc length from t = 0.
    pub fn s(&self, t: f64) -> f64 {
        let mut s = self.a0 * t;
        for (k, (a, b)) in self.ab.iter().enumerate() {
            let k = (k + 1) as f64;
            let (sn, cs) = (k * t).sin_cos();
            s += (a * sn + b * (1.0 - cs)) / k;
        }
        s
    }

    /// `t(s)` for `s ∈ [0, P)`.
    pub fn t(&self, shape: &dyn Shape, s: f64) -> f64 {
        let mut t = TAU * s / self.perimeter();
        for _ in 0..50 {
            let step = (self.s(t) - s) / shape.speed(t);
            t -= step;
            if step.abs() < 1e-15 {
                break;
            }
        }
        t
    }
}

/// The control points of one body.
#[derive(Debug, Clone)]
pub struct ArcControls {
    pub arc: ArcLength,
    /// Curve parameter, position (m), outward normal of each point.
    pub t: Vec<f64>,
    pub x: Vec<Vec2>,
    pub normal: Vec<Vec2>,
}

impl ArcControls {
    /// `n` points at equal arc-length steps from t = 0, placed by `pose`.
    pub fn new(shape: &dyn Shape, pose: &Pose, n: usize) -> Self {
        let arc = ArcLength::new(shape);
        let p = arc.perimeter();
        let t: Vec<f64> = (0..n)
            .map(|m| arc.t(shape, p * m as f64 / n as f64))
            .collect();
        let x = t.iter().map(|&t| pose.to_world(shape.point(t))).collect();
        let normal = t.iter().map(|&t| pose.rotate(shape.normal(t))).collect();
        Self { arc, t, x, normal }
    }

    pub fn len(&self) -> usize {
        self.t.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Arc length between neighbouring points, m (the trapezoidal weight of each).
    pub fn spacing(&self) -> f64 {
        self.arc.perimeter() / self.len() as f64
    }

    /// `(cos θ, sin θ)` of the angle `θ = 2π s(t)/P` of the point of parameter `t`, in which
    /// data on the control points are interpolated (the m-th point at `θ_m = 2πm/N`).
    pub fn angle(&self, t: f64) -> [f64; 2] {
        let (s, c) = (TAU * self.arc.s(t) / self.arc.perimeter()).sin_cos();
        [c, s]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Ellipse;

    #[test]
    fn arc_length_points_are_equally_spaced_on_an_ellipse() {
        let e = Ellipse::new(9.0, 4.5);
        let c = ArcControls::new(&e, &Pose::new([0.0, 0.0], 0.3), 40);
        // Ramanujan's perimeter (relative error ~1e-10 at this aspect ratio).
        let h = ((9.0f64 - 4.5) / 13.5).powi(2);
        let ram = std::f64::consts::PI * 13.5 * (1.0 + 3.0 * h / (10.0 + (4.0 - 3.0 * h).sqrt()));
        assert!((c.arc.perimeter() - ram).abs() < 1e-9 * ram);
        // Chords of equal arcs on a smooth curve: equal to O(spacing³ κ²).
        let chords: Vec<f64> = (0..40)
            .map(|m| {
                let (a, b) = (c.x[m], c.x[(m + 1) % 40]);
                (a[0] - b[0]).hypot(a[1] - b[1])
            })
            .collect();
        let (lo, hi) = chords
            .iter()
            .fold((f64::MAX, 0.0f64), |(l, u), &v| (l.min(v), u.max(v)));
        assert!(hi / lo < 1.02, "chords from {lo} to {hi}");
        assert!((c.arc.s(c.t[7]) - 7.0 * c.spacing()).abs() < 1e-12);
    }
}

//! Control points on one particle boundary and the jump `q = [∂φ/∂n]` carried on them.
//!
//! Control points sit at equal steps of the curve parameter `t_k = 2πk/N` (the markers of
//! [`MarkerSet::uniform`]). Between them `q` and `dq/dt` are interpolated by periodic 4-point
//! Lagrange polynomials in `t`; `dq/dt` (and `d²q/dt²`) at control points are periodic
//! 4th-order central differences. `dq/ds = (dq/dt)/|X'(t)|`.

use crate::geometry::{MarkerSet, Pose, Shape, Vec2};

/// Local interface geometry and jump at one curve point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JumpData {
    pub x: Vec2,
    pub normal: Vec2,
    pub tangent: Vec2,
    pub curvature: f64,
    /// `[∂φ/∂n]`.
    pub q: f64,
    /// `d[∂φ/∂n]/ds`.
    pub dq_ds: f64,
}

impl JumpData {
    /// `J(d)`: plus-side (fluid) minus minus-side value at `X + d`, to third order.
    #[inline]
    pub fn jump(&self, d: Vec2) -> f64 {
        let dn = self.normal[0] * d[0] + self.normal[1] * d[1];
        let dt = self.tangent[0] * d[0] + self.tangent[1] * d[1];
        self.q * dn + 0.5 * self.curvature * self.q * (dt * dt - dn * dn) + self.dq_ds * dn * dt
    }

    /// The coefficients `(a, b)` of `J(d) = a q + b dq/ds`.
    #[inline]
    pub fn jump_coefficients(&self, d: Vec2) -> (f64, f64) {
        let dn = self.normal[0] * d[0] + self.normal[1] * d[1];
        let dt = self.tangent[0] * d[0] + self.tangent[1] * d[1];
        (dn + 0.5 * self.curvature * (dt * dt - dn * dn), dn * dt)
    }
}

/// The control points of one particle.
#[derive(Debug, Clone)]
pub struct ControlPoints {
    pub markers: MarkerSet,
    /// `|X'(t_k)|`.
    pub speed: Vec<f64>,
    pub curvature: Vec<f64>,
}

impl ControlPoints {
    pub fn new(shape: &dyn Shape, pose: &Pose, n: usize) -> Self {
        let markers = MarkerSet::uniform(shape, pose, n);
        let speed = markers.markers.iter().map(|m| shape.speed(m.t)).collect();
        let curvature = markers
            .markers
            .iter()
            .map(|m| shape.curvature(m.t))
            .collect();
        Self {
            markers,
            speed,
            curvature,
        }
    }

    pub fn len(&self) -> usize {
        self.markers.len()
    }

    pub fn is_empty(&self) -> bool {
        self.markers.is_empty()
    }

    fn dt(&self) -> f64 {
        std::f64::consts::TAU / self.len() as f64
    }

    /// `dq/dt` at every control point (periodic 4th-order central differences).
    pub fn dq_dt(&self, q: &[f64]) -> Vec<f64> {
        let n = q.len();
        let c = 1.0 / (12.0 * self.dt());
        (0..n)
            .map(|k| {
                let at = |o: isize| q[(k as isize + o).rem_euclid(n as isize) as usize];
                c * (-at(2) + 8.0 * at(1) - 8.0 * at(-1) + at(-2))
            })
            .collect()
    }

    /// Jump data at control point `k`.
    pub fn at_control(&self, k: usize, q: &[f64], dq_dt: &[f64]) -> JumpData {
        let m = &self.markers.markers[k];
        JumpData {
            x: m.x,
            normal: m.normal,
            tangent: [-m.normal[1], m.normal[0]],
            curvature: self.curvature[k],
            q: q[k],
            dq_ds: dq_dt[k] / self.speed[k],
        }
    }

    /// `d²q/dt²` at every control point (periodic 4th-order central differences).
    pub fn d2q_dt2(&self, q: &[f64]) -> Vec<f64> {
        let n = q.len();
        let c = 1.0 / (12.0 * self.dt() * self.dt());
        (0..n)
            .map(|k| {
                let at = |o: isize| q[(k as isize + o).rem_euclid(n as isize) as usize];
                c * (-at(2) + 16.0 * at(1) - 30.0 * at(0) + 16.0 * at(-1) - at(-2))
            })
            .collect()
    }

    /// The periodic 4-point Lagrange stencil at parameter `t`: control indices and weights,
    /// so that a value at `t` is `Σ w[o] q[k[o]]`.
    pub fn lagrange_stencil(&self, t: f64) -> ([usize; 4], [f64; 4]) {
        let n = self.len() as isize;
        let s = t.rem_euclid(std::f64::consts::TAU) / self.dt();
        let k0 = s.floor() as isize;
        let x = s - k0 as f64;
        // Nodes at -1, 0, 1, 2 relative to k0.
        let w = [
            -x * (x - 1.0) * (x - 2.0) / 6.0,
            (x + 1.0) * (x - 1.0) * (x - 2.0) / 2.0,
            -(x + 1.0) * x * (x - 2.0) / 2.0,
            (x + 1.0) * x * (x - 1.0) / 6.0,
        ];
        let k = std::array::from_fn(|o| (k0 - 1 + o as isize).rem_euclid(n) as usize);
        (k, w)
    }

    /// `(q, dq/dt)` at parameter `t` by periodic 4-point Lagrange interpolation.
    pub fn interpolate(&self, t: f64, q: &[f64], dq_dt: &[f64]) -> (f64, f64) {
        let (k, w) = self.lagrange_stencil(t);
        let (mut a, mut b) = (0.0, 0.0);
        for (wo, &ko) in w.iter().zip(&k) {
            a += wo * q[ko];
            b += wo * dq_dt[ko];
        }
        (a, b)
    }
}

//! Shared helpers of the electric tests: the analytic circle in a uniform field, material
//! parameters, particles and observed orders.
#![allow(dead_code)]

use depsim::geometry::{Circle, Pose, Shape};
use depsim::physics::{ElectricParams, FluidParams, Particle};
use std::sync::Arc;

/// Circle of radius `a` at `c` in the uniform field `E0 x̂`, `K = (σ_p − σ_f)/(σ_p + σ_f)`:
/// outside `φ = −E0 (r − K a²/r) cos t`, inside `φ = −E0 (1 − K) r cos t`.
pub struct ExactCircle {
    pub c: [f64; 2],
    pub a: f64,
    pub k: f64,
    pub e0: f64,
}

impl ExactCircle {
    pub fn phi(&self, x: [f64; 2]) -> f64 {
        let (dx, dy) = (x[0] - self.c[0], x[1] - self.c[1]);
        let r = dx.hypot(dy);
        let ct = if r > 0.0 { dx / r } else { 0.0 };
        if r >= self.a {
            -self.e0 * (r - self.k * self.a * self.a / r) * ct
        } else {
            -self.e0 * (1.0 - self.k) * r * ct
        }
    }
    /// Fluid-side E at `x` (outside or on the circle).
    pub fn e_fluid(&self, x: [f64; 2]) -> [f64; 2] {
        let (dx, dy) = (x[0] - self.c[0], x[1] - self.c[1]);
        let r2 = dx * dx + dy * dy;
        let a2k = self.k * self.a * self.a;
        let gx = -self.e0 * (1.0 - a2k * (r2 - 2.0 * dx * dx) / (r2 * r2));
        let gy = -self.e0 * (a2k * 2.0 * dx * dy / (r2 * r2));
        [-gx, -gy]
    }
    pub fn e_inside(&self) -> [f64; 2] {
        [self.e0 * (1.0 - self.k), 0.0]
    }
}

pub fn fluid(sigma: f64, eps_r: f64) -> FluidParams {
    FluidParams::new(sigma, eps_r, 1e-3, 1e3)
}

pub fn electrodes(left: f64, right: f64) -> ElectricParams {
    ElectricParams::dc(left, right)
}

pub fn particle(shape: Arc<dyn Shape>, center: [f64; 2], angle: f64, sigma: f64) -> Particle {
    Particle::new(shape, Pose::new(center, angle), sigma)
}

pub fn circle(center: [f64; 2], radius: f64, sigma: f64) -> Particle {
    particle(Arc::new(Circle::new(radius)), center, 0.0, sigma)
}

/// Least-squares slope of `log err` against `log h` (the observed order).
pub fn observed_order(cells: &[usize], err: &[f64]) -> f64 {
    let xs: Vec<f64> = cells.iter().map(|&n| -(n as f64).ln()).collect();
    let ys: Vec<f64> = err.iter().map(|e| e.ln()).collect();
    let n = xs.len() as f64;
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

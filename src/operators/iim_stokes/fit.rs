//! The boundary velocity at a control point from the MAC velocities, by a jump-aware
//! weighted least-squares quadratic (as [`crate::operators::iim::fit`] does for φ).
//!
//! About the control point `X`, the quadratic in `d = x − X` is fitted to the u-faces (for
//! the x-component) or v-faces (y-component) within ~2.6 h. Fluid points enter as they are;
//! points inside the same body enter as fluid-side values through the jump relation about
//! X, `u⁺(x) = u⁻(x) + J_u(x − X)` (velocity jump of [`super::jumps`] at X), and points of
//! other bodies are left out. Since `[u] = 0` the fitted value at `X` is the boundary
//! velocity, linear in the grid velocities and in `Q` at X:
//! `U(X) = Σ_p w_p u_p + Σ_q β_q Q_q(X)`, `β_q = Σ_{p inside} w_p α_q(x_p − X)`.
//!
//! Expanding about X rather than about each point's own closest boundary point is
//! deliberate: the inside values then continue the fluid side by its Taylor polynomial
//! about X, which a quadratic fits well; the exact continuation of a Stokes flow into the
//! body has large higher derivatives (measured on the manufactured flow of
//! `tests/hydro_interface.rs`: 9e-4 against 3.6e-3 at 9 cells per radius).

use super::jumps::{LocalFrame, NQ};
use super::rows::{Component, MacRegions};
use crate::geometry::Vec2;
use crate::operators::iim::fit::polynomial_value_weights;
use decomposition::Field;

/// One velocity component's fit.
#[derive(Debug, Clone, PartialEq)]
pub struct ComponentFit {
    pub points: Vec<((isize, isize), f64)>,
    pub beta: [f64; NQ],
}

impl ComponentFit {
    /// Least-squares fit of component `comp` (U or V) about `x` (grid units, `x[0]` within
    /// the stored columns) for body label `label` with local frame `frame`. `None` if too
    /// few points qualify.
    pub fn new(
        x: Vec2,
        comp: Component,
        regions: &MacRegions,
        label: u32,
        frame: &LocalFrame,
    ) -> Option<Self> {
        let reg = regions.of(comp);
        let c = match comp {
            Component::U => 0,
            _ => 1,
        };
        let off = comp.point(0, 0);
        let ci = (x[0] - off[0]).round() as isize;
        let cj = (x[1] - off[1]).round() as isize;
        let mut radius: f64 = 2.6;
        loop {
            let mut cells = Vec::new();
            let mut pts: Vec<[f64; 3]> = Vec::new();
            let mut alphas = Vec::new();
            let r = radius.ceil() as isize + 1;
            for i in ci - r..=ci + r {
                for j in cj - r..=cj + r {
                    let p = comp.point(i, j);
                    let d = [p[0] - x[0], p[1] - x[1]];
                    let dist = d[0].hypot(d[1]);
                    if dist > radius {
                        continue;
                    }
                    let Some(l) = reg.get(i, j) else {
                        continue;
                    };
                    let alpha = if l == 0 {
                        [0.0; NQ]
                    } else if l == label {
                        frame.velocity_jump(d)[c]
                    } else {
                        continue;
                    };
                    let rr = dist / radius;
                    cells.push((i, j));
                    pts.push([d[0], d[1], (1.0 - rr * rr).powi(2)]);
                    alphas.push(alpha);
                }
            }
            if pts.len() >= 12 {
                let w = polynomial_value_weights(&pts, 2)?;
                let mut beta = [0.0; NQ];
                for (wp, a) in w.iter().zip(&alphas) {
                    for q in 0..NQ {
                        beta[q] += wp * a[q];
                    }
                }
                let points = cells.into_iter().zip(w).collect();
                return Some(Self { points, beta });
            }
            radius += 0.5;
            if radius > 6.0 {
                return None;
            }
        }
    }

    /// The fitted boundary value from `f` (halo filled) and `Q` at the control point.
    #[inline]
    pub fn eval(&self, f: &Field, q: &[f64; NQ]) -> f64 {
        let grid: f64 = self.points.iter().map(|(c, w)| w * f[*c]).sum();
        grid + self.beta.iter().zip(q).map(|(b, v)| b * v).sum::<f64>()
    }
}

/// Both velocity components at one control point of one body.
#[derive(Debug, Clone, PartialEq)]
pub struct VelocityFit {
    pub body: usize,
    pub index: usize,
    pub u: ComponentFit,
    pub v: ComponentFit,
}

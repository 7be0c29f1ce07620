//! Jump-aware least-squares fits of the fluid-side φ and its gradient at an interface point.
//!
//! About a point `X`, the quadratic `p(d) = c0 + c1 ξ + c2 η + c3 ξ² + c4 ξη + c5 η²`
//! (`(ξ, η) = d/h`) is fitted in least squares to the cell values within radius ~2.6 h.
//! For an interface fit, cells inside the particle enter as plus-side values through the
//! jump relation, `u⁺ = u⁻ + J(x − X)`, so both sides contribute and the fit is
//! one-sided only in the smoothness it assumes (Li & Ito 2006 §6.2; Beale & Layton 2006
//! discuss the accuracy of such gradients). Cells of other particles are left out. The
//! value and gradient are linear in the cell values and in `(q, dq/ds)` at `X`:
//! `∇u⁺(X) = Σ_p w_p (u_p + χ_p (a_p q + b_p dq/ds))`.

use super::{JumpData, Regions};
use crate::geometry::Vec2;
use decomposition::Field;
use nalgebra::{Matrix6, Vector6};

/// A cell of a fit being formed: index, `(dx, dy, weight)`, jump coefficients.
type Candidate = ((isize, isize), [f64; 3], [f64; 2]);

/// One cell of a fit with its weights.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitPoint {
    pub cell: (isize, isize),
    /// Weights of the value and the gradient components.
    pub w: [f64; 3],
    /// For a cell inside the particle: the jump coefficients `(a, b)`; else zeros.
    pub jump: [f64; 2],
}

/// A linear functional `(u, ∂u/∂x, ∂u/∂y)` at a point from nearby cells.
#[derive(Debug, Clone, PartialEq)]
pub struct LocalFit {
    pub points: Vec<FitPoint>,
}

/// Fit of the fluid-side φ at a control point of particle `particle`.
#[derive(Debug, Clone, PartialEq)]
pub struct InterfaceFit {
    pub particle: usize,
    pub index: usize,
    pub fit: LocalFit,
}

impl LocalFit {
    /// Least-squares fit about `x`. Cells labelled `fluid` (0) enter as they are; cells
    /// labelled `inside` (if given, with geometry `jd`) through the jump relation; others are
    /// skipped. `None` if the regions do not cover the stencil or too few cells qualify.
    pub fn new(
        x: Vec2,
        h: f64,
        regions: &Regions,
        inside: Option<(u32, &JumpData)>,
    ) -> Option<Self> {
        let ci = (x[0] / h - 0.5).round() as isize;
        let cj = (x[1] / h - 0.5).round() as isize;
        let mut radius: f64 = 2.6;
        loop {
            let mut pts: Vec<Candidate> = Vec::new();
            let r = radius.ceil() as isize + 1;
            for i in ci - r..=ci + r {
                for j in cj - r..=cj + r {
                    let c = [(i as f64 + 0.5) * h, (j as f64 + 0.5) * h];
                    let d = [c[0] - x[0], c[1] - x[1]];
                    if d[0].hypot(d[1]) > radius * h {
                        continue;
                    }
                    if j < 0 || j >= regions.ny as isize || i < 0 || i >= regions.nx as isize {
                        continue;
                    }
                    let label = regions.get(i, j)?;
                    let jump = if label == 0 {
                        [0.0; 2]
                    } else if let Some((_, jd)) = inside.filter(|(l, _)| *l == label) {
                        let (a, b) = jd.jump_coefficients(d);
                        [a, b]
                    } else {
                        continue;
                    };
                    let rr = d[0].hypot(d[1]) / (radius * h);
                    let w = (1.0 - rr * rr).powi(2);
                    pts.push(((i, j), [d[0], d[1], w], jump));
                }
            }
            if pts.len() >= 12 {
                return Self::solve(&pts, h);
            }
            radius += 0.5;
            if radius > 6.0 {
                return None;
            }
        }
    }

    fn solve(pts: &[Candidate], h: f64) -> Option<Self> {
        let offsets: Vec<[f64; 3]> = pts.iter().map(|(_, d, _)| *d).collect();
        let weights = quadratic_weights(&offsets, h)?;
        let points = pts
            .iter()
            .zip(weights)
            .map(|(&(cell, _, jump), w)| FitPoint { cell, w, jump })
            .collect();
        Some(Self { points })
    }

    /// `(u, ∂u/∂x, ∂u/∂y)` of the fluid side at the fit point, from `u` (halo filled) and
    /// the jump `(q, dq/ds)` there.
    #[inline]
    pub fn eval(&self, u: &Field, q: f64, dq_ds: f64) -> [f64; 3] {
        let mut out = [0.0; 3];
        for p in &self.points {
            let v = u[p.cell] + p.jump[0] * q + p.jump[1] * dq_ds;
            out[0] += p.w[0] * v;
            out[1] += p.w[1] * v;
            out[2] += p.w[2] * v;
        }
        out
    }
}

/// Weights of the weighted least-squares quadratic through points at offsets `(dx, dy)` with
/// weights `ω` (`pts[p] = [dx, dy, ω]`) from the fit centre: the fitted value and gradient
/// there are `Σ_p w_p u_p` with `w_p = [value, ∂/∂x, ∂/∂y]`. `None` if the points do not
/// determine a quadratic.
pub fn quadratic_weights(pts: &[[f64; 3]], h: f64) -> Option<Vec<[f64; 3]>> {
    let basis = |d: [f64; 3]| {
        let (x, y) = (d[0] / h, d[1] / h);
        Vector6::new(1.0, x, y, x * x, x * y, y * y)
    };
    let mut m = Matrix6::<f64>::zeros();
    for d in pts {
        let b = basis(*d);
        m += b * b.transpose() * d[2];
    }
    let inv = m.try_inverse()?;
    Some(
        pts.iter()
            .map(|&d| {
                let c = inv * basis(d) * d[2];
                [c[0], c[1] / h, c[2] / h]
            })
            .collect(),
    )
}

/// The value weights of the weighted least-squares polynomial of total degree `degree`
/// through points at offsets `pts[p] = [dx, dy, ω]` (units of `h`) from the fit centre:
/// the fitted value there is `Σ_p w_p u_p`. `None` if the points do not determine it.
pub fn polynomial_value_weights(pts: &[[f64; 3]], degree: usize) -> Option<Vec<f64>> {
    let powers: Vec<(i32, i32)> = (0..=degree as i32)
        .flat_map(|d| (0..=d).map(move |b| (d - b, b)))
        .collect();
    let nb = powers.len();
    let basis = |d: &[f64; 3]| -> Vec<f64> {
        powers
            .iter()
            .map(|&(a, b)| d[0].powi(a) * d[1].powi(b))
            .collect()
    };
    let mut m = nalgebra::DMatrix::<f64>::zeros(nb, nb);
    let rows: Vec<Vec<f64>> = pts.iter().map(basis).collect();
    for (r, d) in rows.iter().zip(pts) {
        for i in 0..nb {
            for j in 0..nb {
                m[(i, j)] += r[i] * r[j] * d[2];
            }
        }
    }
    let inv = m.try_inverse()?;
    // The value is the first coefficient: w_p = (M⁻¹ b_p ω_p)[0] = Σ_j inv[0][j] b_p[j] ω_p.
    Some(
        rows.iter()
            .zip(pts)
            .map(|(r, d)| (0..nb).map(|j| inv[(0, j)] * r[j]).sum::<f64>() * d[2])
            .collect(),
    )
}

//! Rigid-body constraint solve of the rigid multiblob method (Kallemov, Bhalla, Griffith &
//! Donev, Commun. Appl. Math. Comput. Sci. 11, 2016), mobility problem:
//!
//! ```text
//!   [ M   −K ] [ λ ]   [ −w ]      M = J L⁻¹ S  marker mobility (Stokes solve between)
//!   [ −Kᵀ  0 ] [ Y ] = [ −F ]      (K Y)_m = U_k + Ω_k ẑ × (x_m − c_k)
//! ```
//!
//! `w` is the velocity at the markers of a flow driven by anything but the markers (zero in
//! steady Stokes; the fluid's own momentum in a Navier–Stokes step).
//!
//! λ are the marker forces, `Y = (U_k, Ω_k)` the rigid velocities, `F = (F_k, τ_k)` the applied
//! loads: the fluid velocity at every marker equals the rigid motion and the marker forces
//! balance the load. Unknowns are dimensionless (the caller scales), replicated on every rank
//! and summed in marker order, so the solve is identical on any rank count.
//!
//! FGMRES with relaxed inner accuracy ([`relaxed`]), right-preconditioned by the block-diagonal approximation of Kallemov et al.: each
//! body's marker mobility is replaced by a dense regularised 2D Stokeslet (Cortez, SIAM J.
//! Sci. Comput. 23, 2001, blob size ε, log cut-off ℓ),
//! `M̃_mn = (1/4π)[(ln ℓ − ½ ln(r² + ε²)) I + r rᵀ/(r² + ε²)]`, factorised by Cholesky (faer);
//! then per body `Y = −N (r_F + Kᵀ M̃⁻¹ r_λ)`, `λ = M̃⁻¹ (r_λ + K Y)`, `N = (Kᵀ M̃⁻¹ K)⁻¹`.

use crate::geometry::Vec2;
pub mod distributed;
pub mod relaxed;

use crate::solvers::krylov::{KrylovParams, KrylovReport};
use faer::linalg::solvers::Solve;
use faer::{Mat, Side};
use nalgebra::Matrix3;
use std::ops::Range;

/// Markers of one body: their index range and positions relative to the body centre (grid
/// units).
#[derive(Debug, Clone)]
pub struct BodyMarkers {
    pub range: Range<usize>,
    pub rel: Vec<Vec2>,
}

/// Blob size and log cut-off of the preconditioner's Stokeslet, grid units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlobModel {
    pub epsilon: f64,
    pub cutoff: f64,
}

#[derive(Debug)]
struct Block {
    llt: faer::linalg::solvers::Llt<f64>,
    /// M̃⁻¹ K, 2n x 3.
    minv_k: Mat<f64>,
    /// N = (Kᵀ M̃⁻¹ K)⁻¹.
    n: Matrix3<f64>,
}

/// The per-body block preconditioner.
#[derive(Debug)]
pub struct RigidPreconditioner {
    bodies: Vec<BodyMarkers>,
    blocks: Vec<Block>,
}

/// Error when a body's approximate mobility is not positive definite.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the approximate mobility of body {body} is not positive definite (markers too close or the blob cut-off too small)")]
pub struct PreconditionerError {
    pub body: usize,
}

/// Cortez's (2001) regularised Stokeslet for the blob `3ε³ / (2π (r² + ε²)^{5/2})`, whose
/// Fourier transform is positive, so the sampled matrix is positive definite once the log
/// cut-off ℓ exceeds the body size:
/// `4π G = [ln ℓ − ln(S + ε) + ε (S + 2ε) / ((S + ε) S)] I + x xᵀ (S + 2ε) / ((S + ε)² S)`,
/// `S = √(r² + ε²)`.
fn blob_matrix(rel: &[Vec2], model: BlobModel) -> Mat<f64> {
    let n = rel.len();
    let eps = model.epsilon;
    let c = 1.0 / (4.0 * std::f64::consts::PI);
    Mat::<f64>::from_fn(2 * n, 2 * n, |a, b| {
        let (p, q) = (a / 2, b / 2);
        let (ca, cb) = (a % 2, b % 2);
        let d = [rel[p][0] - rel[q][0], rel[p][1] - rel[q][1]];
        let s = (d[0] * d[0] + d[1] * d[1] + eps * eps).sqrt();
        let iso = if ca == cb {
            model.cutoff.ln() - (s + eps).ln() + eps * (s + 2.0 * eps) / ((s + eps) * s)
        } else {
            0.0
        };
        c * (iso + d[ca] * d[cb] * (s + 2.0 * eps) / ((s + eps).powi(2) * s))
    })
}

fn k_row(r: Vec2) -> [[f64; 3]; 2] {
    [[1.0, 0.0, -r[1]], [0.0, 1.0, r[0]]]
}

impl RigidPreconditioner {
    pub fn new(bodies: Vec<BodyMarkers>, model: BlobModel) -> Result<Self, PreconditionerError> {
        let mut blocks = Vec::with_capacity(bodies.len());
        for (k, b) in bodies.iter().enumerate() {
            let n = b.rel.len();
            let llt = blob_matrix(&b.rel, model)
                .llt(Side::Lower)
                .or_else(|_| {
                    let wider = BlobModel {
                        cutoff: model.cutoff * 16.0,
                        ..model
                    };
                    blob_matrix(&b.rel, wider).llt(Side::Lower)
                })
                .map_err(|_| PreconditionerError { body: k })?;
            let kmat = Mat::<f64>::from_fn(2 * n, 3, |a, j| k_row(b.rel[a / 2])[a % 2][j]);
            let minv_k = llt.solve(&kmat);
            let mut ninv = Matrix3::zeros();
            for i in 0..3 {
                for j in 0..3 {
                    ninv[(i, j)] = (0..2 * n).map(|a| kmat[(a, i)] * minv_k[(a, j)]).sum();
                }
            }
            let nmat = ninv.try_inverse().ok_or(PreconditionerError { body: k })?;
            blocks.push(Block {
                llt,
                minv_k,
                n: nmat,
            });
        }
        Ok(Self { bodies, blocks })
    }

    pub fn bodies(&self) -> &[BodyMarkers] {
        &self.bodies
    }

    /// Number of marker unknowns (2 per marker).
    pub fn marker_unknowns(&self) -> usize {
        2 * self.bodies.iter().map(|b| b.rel.len()).sum::<usize>()
    }

    /// `z ≈ A⁻¹ r` body by body; `r = [λ part (2 per marker), Y part (3 per body)]`.
    pub fn apply(&self, r: &[f64], z: &mut [f64]) {
        let nl = self.marker_unknowns();
        for (k, (b, blk)) in self.bodies.iter().zip(&self.blocks).enumerate() {
            let (s, e) = (2 * b.range.start, 2 * b.range.end);
            let rl = Mat::<f64>::from_fn(e - s, 1, |a, _| r[s + a]);
            let t = blk.llt.solve(&rl);
            let mut rhs =
                nalgebra::Vector3::new(r[nl + 3 * k], r[nl + 3 * k + 1], r[nl + 3 * k + 2]);
            for (a, rr) in b.rel.iter().enumerate() {
                let kr = k_row(*rr);
                for c in 0..2 {
                    for j in 0..3 {
                        rhs[j] += kr[c][j] * t[(2 * a + c, 0)];
                    }
                }
            }
            let y = -(blk.n * rhs);
            for a in 0..e - s {
                z[s + a] = t[(a, 0)] + (0..3).map(|j| blk.minv_k[(a, j)] * y[j]).sum::<f64>();
            }
            for j in 0..3 {
                z[nl + 3 * k + j] = y[j];
            }
        }
    }
}

/// `y = A x` given the mobility product `mobility(λ) = M λ` (2 per marker).
fn apply_saddle(
    bodies: &[BodyMarkers],
    mobility: &mut impl FnMut(&[f64]) -> Vec<f64>,
    x: &[f64],
    y: &mut [f64],
) {
    let nl: usize = 2 * bodies.iter().map(|b| b.rel.len()).sum::<usize>();
    let ml = mobility(&x[..nl]);
    y[..nl].copy_from_slice(&ml);
    for (k, b) in bodies.iter().enumerate() {
        let yk = [x[nl + 3 * k], x[nl + 3 * k + 1], x[nl + 3 * k + 2]];
        let mut load = [0.0; 3];
        for (a, rr) in b.rel.iter().enumerate() {
            let m = b.range.start + a;
            let kr = k_row(*rr);
            for c in 0..2 {
                y[2 * m + c] -= (0..3).map(|j| kr[c][j] * yk[j]).sum::<f64>();
                for j in 0..3 {
                    load[j] += kr[c][j] * x[2 * m + c];
                }
            }
        }
        for j in 0..3 {
            y[nl + 3 * k + j] = -load[j];
        }
    }
}

/// Solves the mobility problem for loads `(F_x, F_y, τ)` per body (τ divided by the length
/// unit of `rel`) and background marker velocities `w` (2 per marker; empty for none); `x` is
/// the warm start `[λ, Y]` and gets the solution. `mobility(λ, η)` returns `M λ` to relative
/// accuracy η ∈ [η_min, η_max] ([`relaxed::relaxed_fgmres`]).
pub fn solve(
    pre: &RigidPreconditioner,
    mut mobility: impl FnMut(&[f64], f64) -> Vec<f64>,
    background: &[f64],
    loads: &[[f64; 3]],
    x: &mut Vec<f64>,
    params: &KrylovParams,
    (eta_min, eta_max): (f64, f64),
) -> KrylovReport {
    let nl = pre.marker_unknowns();
    let n = nl + 3 * pre.bodies.len();
    if x.len() != n {
        *x = vec![0.0; n];
    }
    let mut b = vec![0.0; n];
    for (bm, w) in b[..nl].iter_mut().zip(background) {
        *bm = -w;
    }
    for (k, l) in loads.iter().enumerate() {
        for j in 0..3 {
            b[nl + 3 * k + j] = -l[j];
        }
    }
    relaxed::relaxed_fgmres(
        |v, w, eta| apply_saddle(&pre.bodies, &mut |l: &[f64]| mobility(l, eta), v, w),
        |r, z| pre.apply(r, z),
        &b,
        x,
        params,
        eta_min,
        eta_max,
    )
}

/// Rigid velocity `(K Y)` at every marker.
pub fn rigid_marker_velocities(bodies: &[BodyMarkers], y: &[f64]) -> Vec<Vec2> {
    let mut out = Vec::new();
    for (k, b) in bodies.iter().enumerate() {
        for rr in &b.rel {
            let kr = k_row(*rr);
            let yk = &y[3 * k..3 * k + 3];
            out.push([
                (0..3).map(|j| kr[0][j] * yk[j]).sum(),
                (0..3).map(|j| kr[1][j] * yk[j]).sum(),
            ]);
        }
    }
    out
}

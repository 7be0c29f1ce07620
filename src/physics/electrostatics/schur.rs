//! The augmented system for `q = [∂φ/∂n]` and the vectors GMRES iterates on.
//!
//! ```text
//!   φ = φ_b + φ_q,   Δ_h φ_b = b (electrodes),   Δ_h φ_q = C(q) (IIM correction)
//!   R_m(q, φ) = (σ_f ∂_n φ⁺ − σ_k ∂_n φ⁻)/((σ_f + σ_k)/2),   ∂_n φ⁻ = ∂_n φ⁺ − q
//!   solve  R(q, φ_q) = −R(0, φ_b)
//! ```
//! The scaling makes the operator `I − 2K 𝒦'` at the continuous level (𝒦' the adjoint
//! double-layer operator, `|K| = |σ_k − σ_f|/(σ_k + σ_f) < 1`): a second-kind equation, so
//! GMRES needs few iterations for any contrast and grid. Each GMRES vector carries, as a
//! passenger, the potential `φ_q` it induces, so the solution is assembled without a final
//! Poisson solve: the preconditioner slot computes `z = (v, Δ_h⁻¹ C(v))`, and the operator
//! reads `φ_q` from `z`.

use crate::solvers::krylov::{KrylovParams, KrylovReport, Space};
use decomposition::Field;

/// A jump vector (replicated on every rank) with, in solution space, its potential.
#[derive(Debug, Clone)]
pub struct Augmented {
    pub q: Vec<f64>,
    pub u: Option<Field>,
}

/// Dot products over `q` only (replicated, so identical on every rank).
pub struct AugmentedSpace;

impl Space<Augmented> for AugmentedSpace {
    fn dot(&self, a: &Augmented, b: &Augmented) -> f64 {
        a.q.iter().zip(&b.q).map(|(x, y)| x * y).sum()
    }
    fn axpy(&self, alpha: f64, x: &Augmented, y: &mut Augmented) {
        y.q.iter_mut().zip(&x.q).for_each(|(a, b)| *a += alpha * b);
        match (&x.u, &mut y.u) {
            (Some(xu), Some(yu)) => {
                for (a, b) in yu.raw_mut().iter_mut().zip(xu.raw()) {
                    *a += alpha * b;
                }
            }
            (None, None) => {}
            (Some(xu), None) => {
                let mut f = xu.clone();
                f.raw_mut().iter_mut().for_each(|v| *v *= alpha);
                y.u = Some(f);
            }
            (None, Some(_)) => panic!("augmented axpy: residual-space vector added to a solution"),
        }
    }
    fn scale(&self, alpha: f64, x: &mut Augmented) {
        x.q.iter_mut().for_each(|v| *v *= alpha);
        if let Some(u) = &mut x.u {
            u.raw_mut().iter_mut().for_each(|v| *v *= alpha);
        }
    }
    fn zeros_like(&self, like: &Augmented) -> Augmented {
        Augmented {
            q: vec![0.0; like.q.len()],
            u: None,
        }
    }
}

/// FGMRES (as [`crate::solvers::krylov::fgmres`]) whose preconditioner also receives the
/// current residual norm, so that inner solves may be inexact: the error an inner solve
/// leaves at step k enters the final residual scaled by about `|r_{k-1}|/|b|`
/// (Simoncini & Szyld 2003), so its tolerance can grow as the outer residual falls.
pub fn fgmres_inexact<V: Clone, S: Space<V>>(
    space: &S,
    mut apply: impl FnMut(&V, &mut V),
    mut precond: impl FnMut(&V, &mut V, f64),
    b: &V,
    x: &mut V,
    p: &KrylovParams,
) -> KrylovReport {
    let bnorm = space.norm(b);
    let tol = (p.rtol * bnorm).max(p.atol);
    let m = p.restart.max(1);
    let mut r = space.zeros_like(b);
    let mut its = 0;
    loop {
        apply(x, &mut r);
        space.scale(-1.0, &mut r);
        space.axpy(1.0, b, &mut r);
        let beta = space.norm(&r);
        if beta <= tol || its >= p.max_iters || !beta.is_finite() {
            return KrylovReport {
                iterations: its,
                residual: beta,
                rhs_norm: bnorm,
                converged: beta <= tol,
            };
        }
        let mut v: Vec<V> = Vec::with_capacity(m + 1);
        let mut z: Vec<V> = Vec::with_capacity(m);
        space.scale(1.0 / beta, &mut r);
        v.push(r.clone());
        let mut h = vec![vec![0.0; m]; m + 1];
        let (mut cs, mut sn) = (vec![0.0; m], vec![0.0; m]);
        let mut g = vec![0.0; m + 1];
        g[0] = beta;
        let mut k = 0;
        while k < m && its < p.max_iters {
            let mut zk = space.zeros_like(b);
            precond(&v[k], &mut zk, g[k].abs());
            let mut w = space.zeros_like(b);
            apply(&zk, &mut w);
            z.push(zk);
            for (i, vi) in v.iter().enumerate() {
                h[i][k] = space.dot(&w, vi);
                space.axpy(-h[i][k], vi, &mut w);
            }
            let wnorm = space.norm(&w);
            h[k + 1][k] = wnorm;
            for i in 0..k {
                let t = cs[i] * h[i][k] + sn[i] * h[i + 1][k];
                h[i + 1][k] = -sn[i] * h[i][k] + cs[i] * h[i + 1][k];
                h[i][k] = t;
            }
            let d = h[k][k].hypot(h[k + 1][k]);
            (cs[k], sn[k]) = if d == 0.0 {
                (1.0, 0.0)
            } else {
                (h[k][k] / d, h[k + 1][k] / d)
            };
            h[k][k] = d;
            h[k + 1][k] = 0.0;
            g[k + 1] = -sn[k] * g[k];
            g[k] *= cs[k];
            if wnorm > 0.0 {
                space.scale(1.0 / wnorm, &mut w);
            }
            v.push(w);
            k += 1;
            its += 1;
            if g[k].abs() <= tol || wnorm == 0.0 {
                break;
            }
        }
        let mut y = vec![0.0; k];
        for i in (0..k).rev() {
            let s: f64 = (i + 1..k).map(|j| h[i][j] * y[j]).sum();
            y[i] = (g[i] - s) / h[i][i];
        }
        for (zi, yi) in z.iter().zip(&y) {
            space.axpy(*yi, zi, x);
        }
    }
}

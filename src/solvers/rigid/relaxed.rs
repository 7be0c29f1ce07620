//! Flexible GMRES with a relaxed-accuracy operator (inexact Krylov: Bouras & Frayssé, SIAM J.
//! Matrix Anal. Appl. 26, 2005; Simoncini & Szyld, SIAM J. Sci. Comput. 25, 2003).
//!
//! Each product `A v` here is an inner Stokes solve. The error allowed in the k-th product
//! may grow as the outer residual falls: the operator is asked for relative accuracy
//! `η_k = clamp(0.1 ε |b| / |r_{k−1}|, η_min, η_max)` (ε the outer tolerance), so the last
//! outer iterations use cheap inner solves. Restart residuals `b − A x` are computed at
//! `η_min`. The warm start is first scaled by the best factor α (one product). Replicated vectors: every rank runs the same arithmetic.

use crate::solvers::krylov::{KrylovParams, KrylovReport};

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Solves `A x = b`; `apply(v, w, η)` sets `w ≈ A v` to relative accuracy η, `precond(r, z)`
/// sets `z ≈ A⁻¹ r`. `x` is the warm start on entry.
pub fn relaxed_fgmres(
    mut apply: impl FnMut(&[f64], &mut [f64], f64),
    mut precond: impl FnMut(&[f64], &mut [f64]),
    b: &[f64],
    x: &mut [f64],
    p: &KrylovParams,
    eta_min: f64,
    eta_max: f64,
) -> KrylovReport {
    let n = b.len();
    let bnorm = dot(b, b).sqrt();
    let tol = (p.rtol * bnorm).max(p.atol);
    let m = p.restart.max(1);
    let mut r = vec![0.0; n];
    let mut its = 0;
    let mut first = true;
    loop {
        apply(x, &mut r, eta_min);
        if first {
            // Best multiple of the warm start: |b − α A x0| ≤ min(|b|, |b − A x0|), so a
            // stale guess (a load that changed a lot) never costs more than starting cold.
            first = false;
            let ww = dot(&r, &r);
            let alpha = if ww > 0.0 { dot(b, &r) / ww } else { 0.0 };
            x.iter_mut().for_each(|xi| *xi *= alpha);
            r.iter_mut().for_each(|ri| *ri *= alpha);
        }
        r.iter_mut().zip(b).for_each(|(ri, bi)| *ri = bi - *ri);
        let beta = dot(&r, &r).sqrt();
        if beta <= tol || its >= p.max_iters || !beta.is_finite() {
            return KrylovReport {
                iterations: its,
                residual: beta,
                rhs_norm: bnorm,
                converged: beta <= tol,
            };
        }
        let mut v: Vec<Vec<f64>> = vec![r.iter().map(|ri| ri / beta).collect()];
        let mut z: Vec<Vec<f64>> = Vec::with_capacity(m);
        let mut h = vec![vec![0.0; m]; m + 1];
        let (mut cs, mut sn) = (vec![0.0; m], vec![0.0; m]);
        let mut g = vec![0.0; m + 1];
        g[0] = beta;
        let mut k = 0;
        while k < m && its < p.max_iters {
            let mut zk = vec![0.0; n];
            precond(&v[k], &mut zk);
            let eta =
                (0.1 * p.rtol * bnorm / g[k].abs().max(f64::MIN_POSITIVE)).clamp(eta_min, eta_max);
            let mut w = vec![0.0; n];
            apply(&zk, &mut w, eta);
            z.push(zk);
            for (i, vi) in v.iter().enumerate() {
                h[i][k] = dot(&w, vi);
                w.iter_mut()
                    .zip(vi)
                    .for_each(|(wj, vj)| *wj -= h[i][k] * vj);
            }
            let wnorm = dot(&w, &w).sqrt();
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
                w.iter_mut().for_each(|wj| *wj /= wnorm);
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
            x.iter_mut().zip(zi).for_each(|(xj, zj)| *xj += yi * zj);
        }
    }
}

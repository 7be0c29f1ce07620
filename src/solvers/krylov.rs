//! Krylov methods over distributed vectors: flexible GMRES (Saad 1993) and preconditioned
//! conjugate gradients.
//!
//! faer's iterative solvers take local dot products, which are wrong for slab-distributed
//! vectors; here every inner product goes through a [`Space`], whose `dot` reduces through the
//! decomposition layer in a rank-count-independent order (so iterates are bitwise the same on
//! any number of ranks).
//!
//! FGMRES(m) with right preconditioning solves `A x = b` by minimising `|b - A x|` over
//! `x0 + span{z_1..z_k}`, `z_i = M_i(v_i)`; the preconditioner may change between iterations
//! (a multigrid cycle, an inner Krylov solve). Givens rotations keep the least-squares residual
//! available at every step.

use decomposition::{Comm, Field};

/// Vector operations on the owned part of a distributed vector.
pub trait Space<V> {
    /// Global inner product, identical on every rank.
    fn dot(&self, a: &V, b: &V) -> f64;
    /// `y += alpha x`.
    fn axpy(&self, alpha: f64, x: &V, y: &mut V);
    /// `x *= alpha`.
    fn scale(&self, alpha: f64, x: &mut V);
    /// A zero vector shaped like `like`.
    fn zeros_like(&self, like: &V) -> V;
    /// Euclidean norm.
    fn norm(&self, a: &V) -> f64 {
        self.dot(a, a).sqrt()
    }
    /// `x /= norm`, to make a Krylov basis vector: by default `x *= 1/norm` (one division
    /// for a long distributed vector).
    fn normalize(&self, x: &mut V, norm: f64) {
        self.scale(1.0 / norm, x);
    }
}

/// [`Space`] of slab-distributed [`Field`]s: owned points only, sums per column in global
/// column order.
pub struct FieldSpace<'a> {
    pub comm: &'a Comm,
}

impl Space<Field> for FieldSpace<'_> {
    fn dot(&self, a: &Field, b: &Field) -> f64 {
        let (g, ny) = (a.layout().ghost, a.ny());
        let parts: Vec<f64> = a
            .owned_x()
            .map(|i| {
                let (ca, cb) = (
                    &a.column(i as isize)[g..g + ny],
                    &b.column(i as isize)[g..g + ny],
                );
                ca.iter().zip(cb).fold(0.0, |s, (x, y)| s + x * y)
            })
            .collect();
        self.comm.ordered_sum(&parts)
    }
    fn axpy(&self, alpha: f64, x: &Field, y: &mut Field) {
        for (yv, xv) in y.raw_mut().iter_mut().zip(x.raw()) {
            *yv += alpha * xv;
        }
    }
    fn scale(&self, alpha: f64, x: &mut Field) {
        x.raw_mut().iter_mut().for_each(|v| *v *= alpha);
    }
    fn zeros_like(&self, like: &Field) -> Field {
        Field::zeros(like.layout().clone())
    }
}

/// Stopping rule: `|r| <= max(rtol |b|, atol)` or `max_iters` iterations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KrylovParams {
    pub rtol: f64,
    pub atol: f64,
    pub max_iters: usize,
    /// GMRES restart length.
    pub restart: usize,
}

impl Default for KrylovParams {
    fn default() -> Self {
        Self {
            rtol: 1e-10,
            atol: 0.0,
            max_iters: 500,
            restart: 50,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KrylovReport {
    pub iterations: usize,
    /// Final (true, for CG recursive) residual norm.
    pub residual: f64,
    /// Norm of the right-hand side.
    pub rhs_norm: f64,
    pub converged: bool,
}

/// Flexible GMRES with right preconditioner `precond(r, z)` (`z ≈ A⁻¹ r`); `x` holds the
/// initial guess (warm start) on entry and the solution on exit.
pub fn fgmres<V: Clone, S: Space<V>>(
    space: &S,
    apply: impl FnMut(&V, &mut V),
    mut precond: impl FnMut(&V, &mut V),
    b: &V,
    x: &mut V,
    p: &KrylovParams,
) -> KrylovReport {
    fgmres_inexact(space, apply, |r, z, _| precond(r, z), b, x, p)
}

/// [`fgmres`] whose preconditioner also receives the current residual norm `|r_{k-1}|`, so
/// that inner solves may be inexact: the error an inner solve leaves at step k enters the
/// final residual scaled by about `|r_{k-1}|/|b|` (Simoncini & Szyld, SIAM J. Sci. Comput. 25,
/// 2003), so its tolerance can grow as the outer residual falls.
pub fn fgmres_inexact<V: Clone, S: Space<V>>(
    space: &S,
    mut apply: impl FnMut(&V, &mut V),
    precond: impl FnMut(&V, &mut V, f64),
    b: &V,
    x: &mut V,
    p: &KrylovParams,
) -> KrylovReport {
    fgmres_core(space, |v, w, _| apply(v, w), precond, b, x, p, false)
}

/// Which product `A v` [`fgmres_core`] asks for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Product {
    /// For a restart's residual `b − A x`.
    Restart,
    /// For the Arnoldi step at least-squares residual `|r_{k-1}|` (an inexact operator may
    /// be less accurate as it falls: Bouras & Frayssé, SIAM J. Matrix Anal. Appl. 26, 2005).
    Arnoldi { residual: f64 },
}

/// The one FGMRES(m) of depsim, right-preconditioned, Givens rotations, modified
/// Gram–Schmidt: `apply(v, w, product)` sets `w ≈ A v` (told which product it is),
/// `precond(r, z, |r_{k-1}|)` sets `z ≈ A⁻¹ r`; `x` is the warm start on entry. With
/// `rescale_warm_start` the warm start is first scaled by the α minimising `|b − α A x0|`
/// (one product), so a stale guess never costs more than starting cold.
#[allow(clippy::too_many_arguments)]
pub fn fgmres_core<V: Clone, S: Space<V>>(
    space: &S,
    mut apply: impl FnMut(&V, &mut V, Product),
    mut precond: impl FnMut(&V, &mut V, f64),
    b: &V,
    x: &mut V,
    p: &KrylovParams,
    rescale_warm_start: bool,
) -> KrylovReport {
    let bnorm = space.norm(b);
    let tol = (p.rtol * bnorm).max(p.atol);
    let m = p.restart.max(1);
    let mut r = space.zeros_like(b);
    let mut its = 0;
    let mut rescale = rescale_warm_start;
    loop {
        // r = b - A x
        apply(x, &mut r, Product::Restart);
        if rescale {
            // |b − α A x0| ≤ min(|b|, |b − A x0|) at the best α.
            rescale = false;
            let ww = space.dot(&r, &r);
            let alpha = if ww > 0.0 { space.dot(b, &r) / ww } else { 0.0 };
            space.scale(alpha, x);
            space.scale(alpha, &mut r);
        }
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
        space.normalize(&mut r, beta);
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
            apply(
                &zk,
                &mut w,
                Product::Arnoldi {
                    residual: g[k].abs(),
                },
            );
            z.push(zk);
            // Modified Gram–Schmidt.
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
                space.normalize(&mut w, wnorm);
            }
            v.push(w);
            k += 1;
            its += 1;
            if g[k].abs() <= tol || wnorm == 0.0 {
                break;
            }
        }
        // Back substitution for y, then x += Z y.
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

/// Preconditioned conjugate gradients for symmetric positive definite `A` and `M`.
pub fn pcg<V: Clone, S: Space<V>>(
    space: &S,
    mut apply: impl FnMut(&V, &mut V),
    mut precond: impl FnMut(&V, &mut V),
    b: &V,
    x: &mut V,
    p: &KrylovParams,
) -> KrylovReport {
    let bnorm = space.norm(b);
    let tol = (p.rtol * bnorm).max(p.atol);
    let mut r = space.zeros_like(b);
    apply(x, &mut r);
    space.scale(-1.0, &mut r);
    space.axpy(1.0, b, &mut r);
    let mut z = space.zeros_like(b);
    precond(&r, &mut z);
    let mut d = z.clone();
    let mut rz = space.dot(&r, &z);
    let mut q = space.zeros_like(b);
    let mut rnorm = space.norm(&r);
    let mut its = 0;
    while rnorm > tol && its < p.max_iters && rnorm.is_finite() {
        apply(&d, &mut q);
        let alpha = rz / space.dot(&d, &q);
        space.axpy(alpha, &d, x);
        space.axpy(-alpha, &q, &mut r);
        rnorm = space.norm(&r);
        its += 1;
        if rnorm <= tol {
            break;
        }
        precond(&r, &mut z);
        let rz_new = space.dot(&r, &z);
        let beta = rz_new / rz;
        rz = rz_new;
        space.scale(beta, &mut d);
        space.axpy(1.0, &z, &mut d);
    }
    KrylovReport {
        iterations: its,
        residual: rnorm,
        rhs_norm: bnorm,
        converged: rnorm <= tol,
    }
}

/// Serial [`Space`] of plain vectors, for rank-local systems (e.g. replicated rigid-body
/// unknowns) and tests.
pub struct LocalSpace;

impl Space<Vec<f64>> for LocalSpace {
    fn dot(&self, a: &Vec<f64>, b: &Vec<f64>) -> f64 {
        a.iter().zip(b).map(|(x, y)| x * y).sum()
    }
    fn axpy(&self, alpha: f64, x: &Vec<f64>, y: &mut Vec<f64>) {
        y.iter_mut().zip(x).for_each(|(yv, xv)| *yv += alpha * xv);
    }
    fn scale(&self, alpha: f64, x: &mut Vec<f64>) {
        x.iter_mut().for_each(|v| *v *= alpha);
    }
    fn zeros_like(&self, like: &Vec<f64>) -> Vec<f64> {
        vec![0.0; like.len()]
    }
    /// Divides entry by entry (one rounding per entry), the arithmetic the rigid-body
    /// constraint solve had before it shared [`fgmres_core`]: its iterates stay bitwise.
    fn normalize(&self, x: &mut Vec<f64>, norm: f64) {
        x.iter_mut().for_each(|v| *v /= norm);
    }
}

/// [`Space`] of plain vectors distributed over the ranks (each rank holds its own entries,
/// e.g. the marker forces of the markers it owns): inner products are exact sums
/// ([`decomposition::ExactSum`], one integer reduction), so they are bitwise the same for any
/// rank count and any distribution of the entries. Entry-wise operations are local.
pub struct ExactSpace<'a> {
    pub comm: &'a Comm,
}

impl Space<Vec<f64>> for ExactSpace<'_> {
    fn dot(&self, a: &Vec<f64>, b: &Vec<f64>) -> f64 {
        self.comm.exact_dot(a, b)
    }
    fn axpy(&self, alpha: f64, x: &Vec<f64>, y: &mut Vec<f64>) {
        LocalSpace.axpy(alpha, x, y)
    }
    fn scale(&self, alpha: f64, x: &mut Vec<f64>) {
        LocalSpace.scale(alpha, x)
    }
    fn zeros_like(&self, like: &Vec<f64>) -> Vec<f64> {
        LocalSpace.zeros_like(like)
    }
    fn normalize(&self, x: &mut Vec<f64>, norm: f64) {
        LocalSpace.normalize(x, norm)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 1D convection–diffusion: non-symmetric, tridiagonal.
    fn convdiff(n: usize, x: &[f64], y: &mut [f64]) {
        for i in 0..n {
            let l = if i > 0 { x[i - 1] } else { 0.0 };
            let r = if i + 1 < n { x[i + 1] } else { 0.0 };
            y[i] = 2.0 * x[i] - 1.3 * l - 0.7 * r;
        }
    }

    #[test]
    fn fgmres_solves_a_nonsymmetric_system_to_tolerance() {
        let n = 200;
        let exact: Vec<f64> = (0..n).map(|i| (i as f64 * 0.1).sin()).collect();
        let mut b = vec![0.0; n];
        convdiff(n, &exact, &mut b);
        let mut x = vec![0.0; n];
        let p = KrylovParams {
            rtol: 1e-12,
            restart: 30,
            max_iters: 2000,
            ..Default::default()
        };
        let rep = fgmres(
            &LocalSpace,
            |v, w| convdiff(n, v, w),
            |r, z| z.copy_from_slice(r),
            &b,
            &mut x,
            &p,
        );
        assert!(rep.converged, "{rep:?}");
        let mut r = vec![0.0; n];
        convdiff(n, &x, &mut r);
        let res: f64 = r
            .iter()
            .zip(&b)
            .map(|(a, c)| (a - c).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(
            res <= 1e-12 * LocalSpace.norm(&b) * 1.01,
            "true residual {res}"
        );
        let err = x
            .iter()
            .zip(&exact)
            .map(|(a, c)| (a - c).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-8, "error {err}");
    }

    #[test]
    fn fgmres_with_exact_preconditioner_takes_one_iteration() {
        let n = 50;
        let d: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
        let b: Vec<f64> = (0..n).map(|i| (i as f64).cos()).collect();
        let mut x = vec![0.0; n];
        let rep = fgmres(
            &LocalSpace,
            |v, w| {
                w.iter_mut()
                    .zip(v)
                    .zip(&d)
                    .for_each(|((wi, vi), di)| *wi = di * vi)
            },
            |r, z| {
                z.iter_mut()
                    .zip(r)
                    .zip(&d)
                    .for_each(|((zi, ri), di)| *zi = ri / di)
            },
            &b,
            &mut x,
            &KrylovParams::default(),
        );
        assert!(rep.converged && rep.iterations == 1, "{rep:?}");
    }

    #[test]
    fn pcg_solves_the_1d_laplacian_in_at_most_n_iterations() {
        let n = 100;
        let lap = |x: &Vec<f64>, y: &mut Vec<f64>| {
            for i in 0..n {
                let l = if i > 0 { x[i - 1] } else { 0.0 };
                let r = if i + 1 < n { x[i + 1] } else { 0.0 };
                y[i] = 2.0 * x[i] - l - r;
            }
        };
        let b = vec![1.0; n];
        let mut x = vec![0.0; n];
        let p = KrylovParams {
            rtol: 1e-12,
            ..Default::default()
        };
        let rep = pcg(
            &LocalSpace,
            lap,
            |r, z| z.copy_from_slice(r),
            &b,
            &mut x,
            &p,
        );
        // Exact arithmetic: at most n/2 distinct eigenvalue pairs are excited by a symmetric b.
        assert!(rep.converged && rep.iterations <= n, "{rep:?}");
        // Exact solution of -u'' = 1 with zero ends: x_i = (i+1)(n-i)/2.
        let err = (0..n)
            .map(|i| (x[i] - ((i + 1) * (n - i)) as f64 / 2.0).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-6, "{err}");
    }
}

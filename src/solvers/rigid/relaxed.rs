//! Flexible GMRES with a relaxed-accuracy operator (inexact Krylov: Bouras & Frayssé, SIAM J.
//! Matrix Anal. Appl. 26, 2005; Simoncini & Szyld, SIAM J. Sci. Comput. 25, 2003).
//!
//! Each product `A v` here is an inner Stokes solve. The error allowed in the k-th product
//! may grow as the outer residual falls: the operator is asked for relative accuracy
//! `η_k = clamp(0.1 ε |b| / |r_{k−1}|, η_min, η_max)` (ε the outer tolerance), so the last
//! outer iterations use cheap inner solves. Restart residuals `b − A x` are computed at
//! `η_min`; a product with the zero vector (a cold start) is zero and costs no solve. The
//! warm start is first scaled by the best factor α (one product). The vectors live in a
//! [`Space`]: replicated ([`LocalSpace`], every rank runs the same arithmetic) or distributed
//! with exact inner products ([`crate::solvers::krylov::ExactSpace`]). The iteration is
//! [`crate::solvers::krylov::fgmres_core`]; this module chooses the accuracies.

use crate::solvers::krylov::{fgmres_core, KrylovParams, KrylovReport, LocalSpace, Product, Space};

/// Solves `A x = b`; `apply(v, w, η)` sets `w ≈ A v` to relative accuracy η, `precond(r, z)`
/// sets `z ≈ A⁻¹ r`. `x` is the warm start on entry. Replicated vectors.
pub fn relaxed_fgmres(
    apply: impl FnMut(&[f64], &mut [f64], f64),
    precond: impl FnMut(&[f64], &mut [f64]),
    b: &[f64],
    x: &mut [f64],
    p: &KrylovParams,
    eta_min: f64,
    eta_max: f64,
) -> KrylovReport {
    let all_zero = |v: &[f64]| v.iter().all(|x| *x == 0.0);
    relaxed_fgmres_in(
        &LocalSpace,
        all_zero,
        apply,
        precond,
        b,
        x,
        p,
        (eta_min, eta_max),
    )
}

/// [`relaxed_fgmres`] over the vectors of `space`; `all_zero(v)` says whether `v` is zero on
/// every rank (for distributed vectors it must be decided by all ranks together, since a
/// product is a collective Stokes solve).
#[allow(clippy::too_many_arguments)]
pub fn relaxed_fgmres_in(
    space: &impl Space<Vec<f64>>,
    all_zero: impl Fn(&[f64]) -> bool,
    mut apply: impl FnMut(&[f64], &mut [f64], f64),
    mut precond: impl FnMut(&[f64], &mut [f64]),
    b: &[f64],
    x: &mut [f64],
    p: &KrylovParams,
    (eta_min, eta_max): (f64, f64),
) -> KrylovReport {
    let b = b.to_vec();
    let bnorm = space.norm(&b);
    let accuracy = |product: Product| match product {
        Product::Restart => eta_min,
        Product::Arnoldi { residual } => {
            (0.1 * p.rtol * bnorm / residual.max(f64::MIN_POSITIVE)).clamp(eta_min, eta_max)
        }
    };
    let mut xv = x.to_vec();
    let report = fgmres_core(
        space,
        |v, w, product| {
            if all_zero(v) {
                // A cold start (or any zero vector): A·0 = 0 without an inner solve.
                w.fill(0.0);
            } else {
                apply(v, w, accuracy(product))
            }
        },
        |r, z, _| precond(r, z),
        &b,
        &mut xv,
        p,
        true,
    );
    x.copy_from_slice(&xv);
    report
}

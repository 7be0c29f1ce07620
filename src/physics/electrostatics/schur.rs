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
//! Poisson solve (GMRES is [`crate::solvers::krylov::fgmres_inexact`]): the preconditioner slot computes `z = (v, Δ_h⁻¹ C(v))`, and the operator
//! reads `φ_q` from `z`.
//!
//! `q` is distributed by control point ([`super::jumps`]): each rank holds the jumps of the
//! control points in its slab. Dot products add the products exactly (`Comm::exact_dot`, one
//! integer reduction of 71 words), so GMRES takes bitwise the same steps on any rank count.

use crate::solvers::krylov::Space;
use decomposition::{Comm, Field};

/// This rank's part of a jump vector (part after part: Re then Im in AC) with, in solution
/// space, the potential each part induces (empty in residual space).
#[derive(Debug, Clone)]
pub struct Augmented {
    pub q: Vec<f64>,
    pub u: Vec<Field>,
}

/// Dot products over `q` only, exact over the ranks. In AC this is the real inner product of
/// `(Re q̂, Im q̂)`, `Re⟨a, b⟩` of the complex vectors: GMRES runs on the real form.
pub struct AugmentedSpace<'a> {
    pub comm: &'a Comm,
}

impl Space<Augmented> for AugmentedSpace<'_> {
    fn dot(&self, a: &Augmented, b: &Augmented) -> f64 {
        self.comm.exact_dot(&a.q, &b.q)
    }
    fn axpy(&self, alpha: f64, x: &Augmented, y: &mut Augmented) {
        y.q.iter_mut().zip(&x.q).for_each(|(a, b)| *a += alpha * b);
        match (x.u.is_empty(), y.u.is_empty()) {
            (false, false) => {
                for (yu, xu) in y.u.iter_mut().zip(&x.u) {
                    for (a, b) in yu.raw_mut().iter_mut().zip(xu.raw()) {
                        *a += alpha * b;
                    }
                }
            }
            (true, true) => {}
            (false, true) => {
                y.u =
                    x.u.iter()
                        .map(|xu| {
                            let mut f = xu.clone();
                            f.raw_mut().iter_mut().for_each(|v| *v *= alpha);
                            f
                        })
                        .collect();
            }
            (true, false) => panic!("augmented axpy: residual-space vector added to a solution"),
        }
    }
    fn scale(&self, alpha: f64, x: &mut Augmented) {
        x.q.iter_mut().for_each(|v| *v *= alpha);
        for u in &mut x.u {
            u.raw_mut().iter_mut().for_each(|v| *v *= alpha);
        }
    }
    fn zeros_like(&self, like: &Augmented) -> Augmented {
        Augmented {
            q: vec![0.0; like.q.len()],
            u: Vec::new(),
        }
    }
}

//! Jumps of the Stokes velocity and pressure across a boundary carrying a force density, and
//! the interface data they depend on.
//!
//! Grid units (`h = 1`, `μ = 1`), n outward, τ = ẑ × n counter-clockwise, κ the curvature,
//! s arc length, `[w] = w⁺ − w⁻` (fluid minus inside). With `F = F_n n + F_t τ` the force
//! density the boundary exerts on the fluid, the derivatives `'` along s, and the Hessian
//! identities of a curve, `[g_ττ] = [g]'' + κ[g_n]`, `[g_nτ] = [g_n]' − κ[g_τ]`,
//! `[g_nn] = [Δg] − [g_ττ]`:
//! ```text
//!   velocity   [u] = 0,   [u_n] = −F_t τ,   [Δu] = [∇p] = F_t' n + F_n' τ
//!              [u_ττ] = −κ F_t τ,   [u_nτ] = −F_t' τ + κ F_t n,   [u_nn] = F_t' n + F_n' τ + κ F_t τ
//!   pressure   [p] = F_n,   [p_n] = F_t',   [p_τ] = F_n',   [Δp] = 0
//!              [p_ττ] = F_n'' + κ F_t',   [p_nτ] = F_t'' − κ F_n',   [p_nn] = −[p_ττ]
//! ```
//! so that `w⁺(X + d) − w⁻(X + d) = J_w(d) + O(|d|³)`,
//! `J_w(d) = [w] + [w_n] d_n + [w_τ] d_τ + ½ [w_nn] d_n² + [w_nτ] d_n d_τ + ½ [w_ττ] d_τ²`
//! (`d_n = n·d`, `d_τ = τ·d`). LeVeque & Li (SIAM J. Sci. Comput. 18, 1997) give the first
//! derivatives; the second follow from the identities (Xu & Wang, SIAM J. Sci. Comput. 27,
//! 2006, derive them systematically). The shift `c u` of an unsteady step and smooth body
//! forces do not change them (`[u] = 0`). `J_w` is linear in the six interface quantities
//! `Q = (F_n, F_t, F_n', F_t', F_n'', F_t'')` at X: `J_w(d) = Σ_q α_q(d) Q_q`.

use super::controls::ArcControls;
use crate::geometry::{Pose, Shape, Vec2};

/// Number of interface quantities the jumps depend on.
pub const NQ: usize = 6;
/// Indices of `Q`.
pub const FN: usize = 0;
pub const FT: usize = 1;
pub const DFN: usize = 2;
pub const DFT: usize = 3;
pub const D2FN: usize = 4;
pub const D2FT: usize = 5;

/// Normal, tangent, curvature and its arc-length derivative at a boundary point (grid units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalFrame {
    pub normal: Vec2,
    pub tangent: Vec2,
    pub curvature: f64,
    pub curvature_derivative: f64,
}

impl LocalFrame {
    /// The frame of `shape` placed by `pose` at parameter `t`, in units of `h`
    /// (`κ' = dκ/ds` by a central difference in t).
    pub fn of(shape: &dyn Shape, pose: &Pose, t: f64, h: f64) -> Self {
        let normal = pose.rotate(shape.normal(t));
        let dt = 1e-4;
        let kp = (shape.curvature(t + dt) - shape.curvature(t - dt)) / (2.0 * dt * shape.speed(t));
        Self {
            normal,
            tangent: [-normal[1], normal[0]],
            curvature: shape.curvature(t) * h,
            curvature_derivative: kp * h * h,
        }
    }

    /// `(d_n, d_τ)`.
    #[inline]
    fn split(&self, d: Vec2) -> (f64, f64) {
        (
            self.normal[0] * d[0] + self.normal[1] * d[1],
            self.tangent[0] * d[0] + self.tangent[1] * d[1],
        )
    }

    /// `α` of both velocity components: `J_u(d)[c] = Σ_q α[c][q] Q_q`, to third order
    /// (see [`third_derivatives`]).
    pub fn velocity_jump(&self, d: Vec2) -> [[f64; NQ]; 2] {
        let (dn, dt) = self.split(d);
        let k = self.curvature;
        let (n, t) = (self.normal, self.tangent);
        let third = self.third_derivatives();
        std::array::from_fn(|c| {
            let mut a = [0.0; NQ];
            a[FT] = -t[c] * dn + 0.5 * k * t[c] * (dn * dn - dt * dt) + k * n[c] * dn * dt;
            a[DFT] = 0.5 * n[c] * dn * dn - t[c] * dn * dt;
            a[DFN] = 0.5 * t[c] * dn * dn;
            let [d111, d112, d122, d222] = &third[c];
            let w = [
                dn * dn * dn / 6.0,
                0.5 * dn * dn * dt,
                0.5 * dn * dt * dt,
                dt * dt * dt / 6.0,
            ];
            for q in 0..NQ {
                a[q] += w[0] * d111[q] + w[1] * d112[q] + w[2] * d122[q] + w[3] * d222[q];
            }
            a
        })
    }

    /// Third derivatives of the velocity jump in the local frame (ξ along n, η along τ),
    /// `[u_ξξξ], [u_ξξη], [u_ξηη], [u_ηηη]` per component, as coefficients of `Q`.
    ///
    /// From a Taylor expansion of the jump function `J` about X along the curve
    /// `ξ = −κs²/2 − κ's³/6`, `η = s − κ²s³/6` (normal `n(s) = n + κs τ + ½s²(κ'τ − κ²n)`):
    /// `J = [u](s)` to O(s³), `∇J·n = [u_n](s)` to O(s²) and `∂(ΔJ) = ∂[∇p]`, which give, with
    /// `j₁ = [u_n]`, `[u] = 0`, `c₂₂ = κ j₁`, `c₁₂ = j₁'`, `c₁₁ = [Δu] − c₂₂`:
    /// ```text
    ///   d₂₂₂ = κ' j₁ + 3κ c₁₂,    d₁₂₂ = j₁'' + κ c₁₁ + κ² j₁ − 2κ c₂₂
    ///   d₁₁₁ = [p_nn] n + [p_nτ] τ − d₁₂₂,    d₁₁₂ = [p_nτ] n + [p_ττ] τ − d₂₂₂
    /// ```
    /// (`j₁ = −F_t τ`, `j₁' = −F_t' τ + κF_t n`,
    /// `j₁'' = −F_t'' τ + (2κF_t' + κ'F_t) n + κ²F_t τ`).
    fn third_derivatives(&self) -> [[[f64; NQ]; 4]; 2] {
        let (k, kp) = (self.curvature, self.curvature_derivative);
        let (n, t) = (self.normal, self.tangent);
        std::array::from_fn(|c| {
            let (nc, tc) = (n[c], t[c]);
            let mut d222 = [0.0; NQ];
            d222[FT] = -kp * tc + 3.0 * k * k * nc;
            d222[DFT] = -3.0 * k * tc;
            let mut d122 = [0.0; NQ];
            d122[D2FT] = -tc;
            d122[DFT] = 3.0 * k * nc;
            d122[FT] = kp * nc + 3.0 * k * k * tc;
            d122[DFN] = k * tc;
            // [∂_ξ ∇p] = [p_nn] n + [p_nτ] τ, [∂_η ∇p] = [p_nτ] n + [p_ττ] τ.
            let mut lx = [0.0; NQ];
            lx[D2FN] = -nc;
            lx[DFT] = -k * nc;
            lx[D2FT] = tc;
            lx[DFN] = -k * tc;
            let mut ly = [0.0; NQ];
            ly[D2FT] = nc;
            ly[DFN] = -k * nc;
            ly[D2FN] = tc;
            ly[DFT] = k * tc;
            let d111 = std::array::from_fn(|q| lx[q] - d122[q]);
            let d112 = std::array::from_fn(|q| ly[q] - d222[q]);
            [d111, d112, d122, d222]
        })
    }

    /// `α` of the pressure: `J_p(d) = Σ_q α[q] Q_q`.
    pub fn pressure_jump(&self, d: Vec2) -> [f64; NQ] {
        let (dn, dt) = self.split(d);
        let k = self.curvature;
        let half = 0.5 * (dt * dt - dn * dn);
        let mut a = [0.0; NQ];
        a[FN] = 1.0;
        a[DFT] = dn + k * half;
        a[DFN] = dt - k * dn * dt;
        a[D2FN] = half;
        a[D2FT] = dn * dt;
        a
    }
}

/// The interface quantities `Q` of one body at its control points, from the control forces
/// `λ_m = F(X_m) Δs` (2 per control point, `Δs` the arc spacing, grid units): the
/// components of `F = λ/Δs` on the local normal and tangent, and their arc-length
/// derivatives as trigonometric polynomials in `2π s/P`.
pub fn interface_quantities(controls: &ArcControls, h: f64, lambda: &[f64]) -> [Vec<f64>; NQ] {
    let n = controls.len();
    let ds = controls.spacing() / h;
    let per = controls.arc.perimeter() / h;
    let mut fnv = Vec::with_capacity(n);
    let mut ftv = Vec::with_capacity(n);
    for (m, nrm) in controls.normal.iter().enumerate() {
        let f = [lambda[2 * m] / ds, lambda[2 * m + 1] / ds];
        fnv.push(f[0] * nrm[0] + f[1] * nrm[1]);
        ftv.push(-f[0] * nrm[1] + f[1] * nrm[0]);
    }
    let k = std::f64::consts::TAU / per;
    let d = |q: &[f64]| -> (Vec<f64>, Vec<f64>) {
        let (a, b) = super::spectral::derivatives(q);
        (
            a.iter().map(|v| v * k).collect(),
            b.iter().map(|v| v * k * k).collect(),
        )
    };
    let (dfn, d2fn) = d(&fnv);
    let (dft, d2ft) = d(&ftv);
    [fnv, ftv, dfn, dft, d2fn, d2ft]
}

//! Immersed interface method (augmented form) for `div(σ grad φ) = 0` with σ piecewise
//! constant, `[φ] = 0` and `[σ ∂φ/∂n] = 0` on each particle boundary.
//!
//! Li & Ito, *The Immersed Interface Method* (SIAM 2006), ch. 6: with the unknown jump
//! `q = [∂φ/∂n]` (fluid minus particle, n outward from the particle) on control points,
//! φ is harmonic on both sides with known jumps, so it solves the constant-coefficient
//! 5-point Poisson equation `Δ_h φ = b + C(q)` where `C` is the IIM correction at irregular
//! cells ([`correction`]); the interface condition `σ_f ∂_n φ⁺ − σ_k ∂_n φ⁻ = 0`, evaluated by a
//! jump-aware least-squares fit ([`fit`]), closes a small system for `q` solved by GMRES.
//!
//! Jump relations (Li & Ito §2.3; `τ` the counter-clockwise tangent, `κ` the curvature,
//! `s` arc length; `[u] = 0` and `[Δu] = 0` here):
//! ```text
//!   [∇u]  = q n
//!   [u_ττ] = κ q,   [u_nτ] = dq/ds,   [u_nn] = −κ q          (Hessian components)
//!   u⁺(x) = u⁻(x) + J(x − X) + O(|x − X|³),
//!   J(d) = q (n·d) + ½ κ q ((τ·d)² − (n·d)²) + dq/ds (n·d)(τ·d)
//! ```

pub mod correction;
pub mod fit;
pub mod jumps;
pub mod regions;

pub use correction::{Crossing, Crossings};
pub use fit::{FitPoint, InterfaceFit, LocalFit};
pub use jumps::{ControlPoints, JumpData};
pub use regions::Regions;

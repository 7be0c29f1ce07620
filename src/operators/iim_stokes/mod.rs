//! Immersed interface method for Stokes flow past rigid boundaries on the MAC grid, in the
//! augmented form of the electric solver ([`crate::operators::iim`]).
//!
//! The unknown is the force density `F(s)` each boundary exerts on the fluid, carried at
//! control points at equal steps of arc length ([`controls`]) and interpolated between
//! them as a trigonometric polynomial ([`spectral`]). With
//! μ the same on both sides, `(c − μΔ)u + ∇p = f + ∫ F δ(x − X(s)) ds`, `∇·u = 0`:
//!
//! - [`jumps`]: the jumps of u and p and their derivatives that F implies, and the third-order
//!   jump expansion `J_w(d)` of each MAC component (LeVeque & Li, SIAM J. Sci. Comput. 18,
//!   1997; Xu & Wang, SIAM J. Sci. Comput. 27, 2006).
//! - [`rows`]: the IIM right-hand-side corrections `C(F)` of the u-, v-momentum and
//!   continuity rows whose stencils cross a boundary, so that the unchanged MAC operator,
//!   solved exactly by the Fourier solver, gives the piecewise-smooth solution:
//!   `A (u, p) = b + C(F)`.
//! - [`fit`]: the boundary velocity at each control point from a jump-aware least-squares
//!   fit, linear in the grid velocities and in F.
//!
//! For rigid bodies (Le, Khoo & Peraire, J. Comput. Phys. 220, 2006: an unknown force density
//! on rigid boundaries; Li, Ito & Lai, Comput. Fluids 36, 2007: augmented Stokes IIM) the
//! boundary velocity must be the rigid motion and F must balance the load; that small system
//! is solved in [`crate::physics::hydrodynamics::sharp`].

pub mod controls;
pub mod fit;
pub mod jumps;
pub mod rows;
pub mod spectral;

pub use controls::{ArcControls, ArcLength};
pub use fit::{ComponentFit, VelocityFit};
pub use jumps::{interface_quantities, LocalFrame, NQ};
pub use rows::{
    add_corrections, near_columns, row_terms, Component, MacRegions, RowError, RowTerm,
};

//! Rigid particles in Stokes flow by the immersed interface method
//! ([`crate::operators::iim_stokes`]): the no-slip boundary is sharp, with no regularised
//! kernel and no calibrated marker inset.
//!
//! Unknowns (grid units, scaled as the multiblob solve: forces by `F_s`, velocities as
//! `μU/F_s`, lengths in cells): the control forces `λ_m = F(X_m) Δs` (force density times
//! the arc spacing of the equally spaced control points, the trapezoidal weight; 2 per
//! control point) and each body's `(U, Ω)`.
//!
//! ```text
//!   M λ = u_Γ(λ):  A (u, p) = C(λ) [+ f],  u_Γ = fit(u, λ)     one exact Fourier solve
//!   [ M   −K ] [ λ ]   [ −w ]      (K Y)_m = U_k + Ω_k ẑ × (X_m − c_k)
//!   [ −Kᵀ  0 ] [ Y ] = [ −F ]      Kᵀ λ: ∮ F ds, ∮ (x − c) × F ds (spectral trapezoid)
//! ```
//!
//! solved by the same FGMRES and body-block preconditioner as the multiblob method
//! ([`crate::solvers::rigid`]: a dense regularised Stokeslet per body, here on the control
//! points): `M` is a discretisation of the Stokes single-layer operator, which that block
//! approximates. Inside a body the exact flow is the rigid motion (and p a constant), which
//! the grid solution approximates with nothing special done there.
//!
//! Per solve, the geometry (control points, region labels, crossed row terms, fits) is
//! built once and reused by every iteration ([`geometry`]). Ownership: a control point and
//! its fit belong to the rank whose slab holds its column (velocities copied to fields with
//! [`FIT_GHOST`] ghost columns), a body to the rank holding its centre; row corrections are
//! made by the owner of the row, from the whole control-force ring, which the ranks near a
//! body exchange. The constraint unknowns are distributed by control point and body as the
//! multiblob coupling's ([`crate::solvers::rigid::distributed`]), with exact dot products;
//! the Fourier solve is bitwise rank-independent, so is the whole solve.

mod flow;
mod geometry;

pub use flow::SharpFlow;
pub use geometry::{SharpGeometry, FIT_GHOST};

use super::scaling::{self, Outcome, Scaled};
use super::{Drive, HydroError, HydroSolver, RigidSolution};
use crate::geometry::{symmetric_count, Vec2};
use crate::grid::SlabGrid;
use crate::physics::{FluidParams, Particle};
use crate::solvers::rigid::BlobModel;
use crate::solvers::stokes::{StokesSolver, StokesVec};
use decomposition::{Comm, Field};
use std::time::Instant;

/// Least number of control points of a body.
pub const MIN_CONTROLS: usize = 8;

/// The control count of a boundary of `perimeter` cells for about `spacing` cells between
/// control points: a multiple of 4 (at least `min`), rounded up, unless rounding up would
/// bring the points closer than 0.8 `spacing`; then the next multiple of 4 below.
///
/// Control points much closer than the requested 2 cells leave a force pattern that the grid
/// cannot see, a near-null mode of the control mobility `M` that the body-block
/// preconditioner misses (`iface_conditioning lone 64 3.4`: a circle of 3.4 cells radius
/// with 16 points, 1.34 cells apart, has smallest singular value 1.5e-3 against 1.8e-2 for
/// the next, and `A P⁻¹` an eigenvalue 0.038; with 12 points, 1.78 cells apart, 4.5e-2 and
/// 0.66; docs/hydrodynamics.md §11). Rounding a count up to a multiple of 4 can do that only
/// below 20 points (a perimeter under 40 cells): larger bodies keep the plain rounded-up
/// count.
pub fn control_count(perimeter: f64, spacing: f64, min: usize) -> usize {
    let n = symmetric_count(perimeter / spacing, min);
    if n >= min + 4 && perimeter / (n as f64) < 0.8 * spacing {
        n - 4
    } else {
        n
    }
}

/// The flow of prescribed force densities (N/m², per control point of `geometry`), an
/// optional body force (N/m³ on the u and v faces) and mass source (1/s on the cells), in
/// m/s and Pa, with the boundary velocity (m/s) at every control point. For verification
/// of the forward operator.
pub fn forward(
    comm: &Comm,
    slab: &SlabGrid,
    fluid: &FluidParams,
    geometry: &SharpGeometry,
    traction: &[Vec<Vec2>],
    body: Option<(&Field, &Field)>,
    mass: Option<&Field>,
) -> Result<(StokesVec, Vec<Vec2>), HydroError> {
    let (h, mu) = (slab.grid.h, fluid.viscosity);
    let mut stokes = StokesSolver::new(slab, fluid.net_flux)?;
    // F̂ = F h/μ gives velocities in m/s; λ̂ = F̂ w (w in cells).
    let mut lam = Vec::with_capacity(2 * geometry.len());
    for (k, tk) in traction.iter().enumerate() {
        for (f, w) in tk.iter().zip(geometry.weights(k)) {
            lam.extend([f[0] * h / mu * w, f[1] * h / mu * w]);
        }
    }
    let scaled = body.map(|(bu, bv)| {
        let s = h * h / mu;
        let (mut a, mut b) = (bu.clone(), bv.clone());
        a.raw_mut().iter_mut().for_each(|x| *x *= s);
        b.raw_mut().iter_mut().for_each(|x| *x *= s);
        (a, b)
    });
    let mass = mass.map(|g| {
        let mut g = g.clone();
        g.raw_mut().iter_mut().for_each(|x| *x *= h);
        g
    });
    let mut flow = SharpFlow::new(geometry, &mut stokes);
    let (vel, _) = flow.response_global(
        comm,
        &lam,
        scaled.as_ref().map(|(a, b)| (a, b)),
        mass.as_ref(),
    );
    let mut state = flow.state;
    state.p.raw_mut().iter_mut().for_each(|x| *x *= mu / h);
    Ok((state, vel.chunks_exact(2).map(|c| [c[0], c[1]]).collect()))
}

impl HydroSolver {
    /// [`HydroSolver::solve_driven`] by the immersed interface method (inputs checked and the
    /// shift set by the caller).
    pub(super) fn solve_sharp(
        &mut self,
        comm: &Comm,
        particles: &[Particle],
        loads: &[(Vec2, f64)],
        drive: Option<Drive<'_>>,
        t0: Instant,
    ) -> Result<RigidSolution, HydroError> {
        let (h, mu) = (self.slab.grid.h, self.fluid.viscosity);
        let geo = SharpGeometry::new(comm, &self.slab, particles, self.options.control_spacing)?;
        let layout = &geo.layout;
        let nl = geo.local_len();
        let params = self.krylov_params();
        let mut flow = SharpFlow::new(&geo, &mut self.stokes);
        let mut solves = 0usize;
        // The flow of the body force alone (physical units) and its boundary velocities.
        let background = drive.as_ref().map(|d| {
            let s = h * h / mu;
            let mut fu = d.fu.clone();
            let mut fv = d.fv.clone();
            fu.raw_mut().iter_mut().for_each(|x| *x *= s);
            fv.raw_mut().iter_mut().for_each(|x| *x *= s);
            let zero = vec![0.0; 2 * nl];
            let (w, beta) = flow.response(comm, &zero, Some((&fu, &fv)));
            solves += 1;
            let mut state = flow.state.clone();
            state.p.raw_mut().iter_mut().for_each(|x| *x *= mu / h);
            (state, w, -beta * mu / (h * h))
        });
        let Scaled {
            fs,
            loads: scaled,
            background: w,
        } = scaling::scale_over(
            comm,
            loads,
            h,
            mu,
            background.as_ref().map(|(_, w, _)| &w[..]),
        );
        let blob = BlobModel {
            epsilon: self.options.control_blob * self.options.control_spacing,
            cutoff: self.options.blob.cutoff,
        };
        let pre = layout.preconditioner(comm, blob)?;
        let warm = self.blob_warm.take(comm, layout, &geo.counts, &geo.owners);
        let (lambda, y, report) = if fs > 0.0 {
            let mut x = match warm {
                Some((lambda, bodies)) => layout.local_part(comm, &lambda, &bodies),
                None => Vec::new(),
            };
            x.iter_mut().for_each(|v| *v /= fs);
            let report = layout.solve(
                comm,
                &pre,
                |lam, _| {
                    solves += 1;
                    flow.constraint_response(comm, lam)
                },
                &w,
                &scaled,
                &mut x,
                &params,
                (0.0, 0.0),
            );
            let y = layout.replicate_bodies(comm, &x[2 * nl..], particles.len());
            x.truncate(2 * nl);
            (x, y, report)
        } else {
            (
                vec![0.0; 2 * nl],
                vec![0.0; 3 * particles.len()],
                scaling::at_rest(),
            )
        };
        // The flow of the converged forces: the last product's when it was of them.
        let (mut fluid, beta) = if flow.last.as_deref() == Some(&lambda[..]) {
            (flow.boundary_velocities(comm), flow.beta)
        } else {
            solves += 1;
            flow.response(comm, &lambda, None)
        };
        for (v, b) in fluid.iter_mut().zip(&w) {
            *v += b;
        }
        // The constraint as solved: fitted velocity plus the uniform normal part that closes
        // each body's discrete flux balance (see `SharpGeometry::add_normal_mode`).
        flow.add_normal_mode(&mut fluid);
        let state = flow.state;
        Ok(self.conclude(
            comm,
            layout,
            super::Solved {
                lambda,
                fluid,
                counts: geo.counts.clone(),
                owners: geo.owners.clone(),
            },
            Outcome {
                y,
                report,
                stokes_iterations: solves,
                state,
                beta,
                background: background.as_ref().map(|(f, _, g)| (f, *g)),
            },
            fs,
            t0,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_points_stay_near_the_requested_spacing() {
        for k in 0..4000 {
            let perimeter = 4.0 + 0.05 * k as f64;
            let n = control_count(perimeter, 2.0, MIN_CONTROLS);
            assert!(n % 4 == 0 && n >= MIN_CONTROLS, "{perimeter}: {n}");
            let spacing = perimeter / n as f64;
            // Never closer than 0.8 of the request (unless the least count forces it), and
            // within one step of 4 of the plain count.
            assert!(
                n == MIN_CONTROLS || spacing >= 1.6,
                "{perimeter}: {spacing}"
            );
            let plain = symmetric_count(perimeter / 2.0, MIN_CONTROLS);
            assert!(
                n == plain || n + 4 == plain,
                "{perimeter}: {n} against {plain}"
            );
            // From 40 cells of perimeter on, the plain rounded-up count.
            if perimeter > 40.0 {
                assert_eq!(n, plain, "{perimeter}");
            }
        }
    }
}

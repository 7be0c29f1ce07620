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
//! built once and reused by every iteration. Ownership: row corrections by the owner of the
//! row, fits by the owner of the control point's column (velocities copied to fields with
//! [`FIT_GHOST`] ghost columns), boundary velocities all-gathered into control order; the
//! constraint unknowns are replicated. The Fourier solve is bitwise rank-independent, so is
//! the whole solve.

use super::scaling::{self, Outcome, Scaled};
use super::{Drive, HydroError, HydroSolver, RigidSolution};
use crate::geometry::{symmetric_count, Body, Vec2};
use crate::grid::SlabGrid;
use crate::operators::iim::regions::nearest_image;
use crate::operators::iim_stokes::{
    add_corrections, interface_quantities, row_terms, ArcControls, Component, ComponentFit,
    LocalFrame, MacRegions, VelocityFit, NQ,
};
use crate::physics::{FluidParams, Particle};
use crate::solvers::rigid::{self, BlobModel, BodyMarkers, RigidPreconditioner};
use crate::solvers::stokes::{StokesSolver, StokesVec};
use decomposition::{Comm, Field, Layout, Stagger};
use std::sync::Arc;
use std::time::Instant;

/// Ghost columns of the velocity copies the fits read (fit stencils reach 4 columns).
pub const FIT_GHOST: usize = 5;

/// The interface geometry of one solve (grid units where noted).
#[derive(Debug, Clone)]
pub struct SharpGeometry {
    pub controls: Vec<ArcControls>,
    /// `offsets[k]..offsets[k + 1]`: body k's control points in the flat lists.
    pub offsets: Vec<usize>,
    h: f64,
    /// The arc weight of each control point, cells.
    weights: Vec<Vec<f64>>,
    /// Control positions relative to the body centre, cells.
    rel: Vec<Vec<Vec2>>,
    rows: Vec<crate::operators::iim_stokes::RowTerm>,
    /// Per body and row kind (u-, v-momentum, continuity): the owned rows it corrects, and
    /// their global count.
    balanced: Vec<[Vec<(isize, isize)>; 3]>,
    balanced_counts: Vec<[u64; 3]>,
    fits: Vec<VelocityFit>,
    /// Layouts of the wide velocity copies.
    wide: (Arc<Layout>, Arc<Layout>),
}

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

/// The rank-independent owner column of a control point at abscissa `x` (m, any image).
fn owner_column(x: f64, h: f64, nx: usize) -> usize {
    ((x / h).floor() as isize).rem_euclid(nx as isize) as usize
}

/// Checks that every boundary stays `2 h` from the walls and `h` from every other boundary
/// (through the periodic seam too): then no stencil segment meets two boundaries. Gaps are
/// [`Body::gap`]'s, the one measure of the scene checks.
fn validate(slab: &SlabGrid, bodies: &[&Body]) -> Result<(), HydroError> {
    let g = &slab.grid;
    for a in 0..bodies.len() {
        for b in a + 1..bodies.len() {
            let mut other = bodies[b].clone();
            let ca = bodies[a].pose.center[0];
            other.pose.center[0] = nearest_image(&other, ca, Some(g.width)).center[0];
            // Bounding discs a cell apart settle it without the contact computation, which
            // for every pair of hundreds of particles cost more than the whole solve.
            if bodies[a].gap_lower_bound(&other) >= g.h {
                continue;
            }
            let gap = bodies[a].gap(&other);
            // One cell, less rounding.
            if gap < (1.0 - 1e-9) * g.h {
                return Err(HydroError::TooClose {
                    a,
                    b,
                    gap,
                    limit: g.h,
                });
            }
        }
    }
    for (k, body) in bodies.iter().enumerate() {
        let [_, _, bottom, top] = body.wall_gaps(g.width, g.height);
        let gap = bottom.0.min(top.0);
        // NaN (a body outside the box) fails too.
        if gap.is_nan() || gap < (1.0 - 1e-9) * 2.0 * g.h {
            return Err(HydroError::WallClearance {
                particle: k,
                gap,
                clearance: 2.0 * g.h,
            });
        }
    }
    Ok(())
}

impl SharpGeometry {
    /// Control points about `spacing` cells apart on every boundary, and the corrections and
    /// fits of this rank.
    pub fn new(
        comm: &Comm,
        slab: &SlabGrid,
        particles: &[Particle],
        spacing: f64,
    ) -> Result<Self, HydroError> {
        Self::with_min_count(comm, slab, particles, spacing, MIN_CONTROLS)
    }

    /// The same with at least `min_count` control points per body ([`control_count`]).
    pub fn with_min_count(
        comm: &Comm,
        slab: &SlabGrid,
        particles: &[Particle],
        spacing: f64,
        min_count: usize,
    ) -> Result<Self, HydroError> {
        let bodies: Vec<&Body> = particles.iter().map(|p| &p.body).collect();
        validate(slab, &bodies)?;
        let g = &slab.grid;
        let h = g.h;
        let wu = slab.layout(Stagger::FaceX, FIT_GHOST, true)?;
        let wv = slab.layout(Stagger::FaceY, FIT_GHOST, true)?;
        let own = wu.owned_x();
        let gh = FIT_GHOST as isize;
        let regions = MacRegions::new(g, &bodies, own.start as isize - gh..own.end as isize + gh);
        let mut controls = Vec::new();
        let (mut weights, mut rel) = (vec![], vec![]);
        let mut offsets = vec![0];
        for p in &bodies {
            let n = control_count(p.shape.perimeter() / h, spacing, min_count);
            let c = ArcControls::new(p.shape.as_ref(), &p.frame(), n);
            weights.push(vec![c.spacing() / h; n]);
            let cen = p.pose.center;
            rel.push(
                c.x.iter()
                    .map(|x| [(x[0] - cen[0]) / h, (x[1] - cen[1]) / h])
                    .collect::<Vec<_>>(),
            );
            offsets.push(offsets.last().unwrap() + n);
            controls.push(c);
        }
        let rows = row_terms(g, &bodies, &controls, &regions, own.clone()).map_err(|e| {
            HydroError::Options(format!("interface coupling: {e}; refine the grid"))
        })?;
        let mut balanced: Vec<[Vec<(isize, isize)>; 3]> = vec![Default::default(); particles.len()];
        for t in &rows {
            let kind = match t.row {
                Component::U => 0,
                Component::V => 1,
                Component::P => 2,
            };
            let list = &mut balanced[t.body][kind];
            if list.last() != Some(&t.cell) && !list.contains(&t.cell) {
                list.push(t.cell);
            }
        }
        let balanced_counts = balanced
            .iter()
            .map(|b| b.each_ref().map(|c| comm.sum_u64(c.len() as u64).max(1)))
            .collect();
        let mut fits = Vec::new();
        for (k, c) in controls.iter().enumerate() {
            for (m, (xm, &t)) in c.x.iter().zip(&c.t).enumerate() {
                let col = owner_column(xm[0], h, g.nx);
                if !own.contains(&col) {
                    continue;
                }
                // The point in grid units, moved by whole periods next to its owner column.
                let xg = xm[0] / h;
                let x = [xg - (xg.floor() - col as f64), xm[1] / h];
                let frame = LocalFrame::of(bodies[k].shape.as_ref(), &bodies[k].frame(), t, h);
                let label = k as u32 + 1;
                let fit = |comp| {
                    ComponentFit::new(x, comp, &regions, label, &frame).ok_or_else(|| {
                        HydroError::Options(format!(
                            "particle {k}: no least-squares stencil at boundary point {m}; the grid is too coarse"
                        ))
                    })
                };
                fits.push(VelocityFit {
                    body: k,
                    index: m,
                    u: fit(Component::U)?,
                    v: fit(Component::V)?,
                });
            }
        }
        Ok(Self {
            controls,
            offsets,
            h,
            weights,
            rel,
            rows,
            balanced,
            balanced_counts,
            fits,
            wide: (wu, wv),
        })
    }

    /// Total number of control points.
    pub fn len(&self) -> usize {
        *self.offsets.last().unwrap()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The bodies as the constraint solve sees them (control points, cells).
    pub fn bodies(&self) -> Vec<BodyMarkers> {
        (0..self.controls.len())
            .map(|k| BodyMarkers {
                range: self.offsets[k]..self.offsets[k + 1],
                rel: self.rel[k].clone(),
            })
            .collect()
    }

    /// Arc weight `|X'| Δt` of each control point of body k, cells.
    pub fn weights(&self, k: usize) -> &[f64] {
        &self.weights[k]
    }

    /// Adds `n_m (Σ_l n_l·λ_l)/P` to the boundary velocities `vel` of each body (P its
    /// perimeter, cells). A uniform normal force density only raises the pressure inside and
    /// moves nothing (`M n = 0`, exactly also for the discrete operator); this term makes
    /// `∮ F·n ds` part of the system (zero at the solution, up to the discrete flux defect of
    /// the rigid motion), so the constraint system is not singular.
    pub fn add_normal_mode(&self, lam: &[f64], vel: &mut [f64]) {
        for (k, c) in self.controls.iter().enumerate() {
            let r = self.offsets[k]..self.offsets[k + 1];
            let per: f64 = self.weights[k].iter().sum();
            let s: f64 = r
                .clone()
                .zip(&c.normal)
                .map(|(i, n)| n[0] * lam[2 * i] + n[1] * lam[2 * i + 1])
                .sum::<f64>()
                / per;
            for (i, n) in r.zip(&c.normal) {
                vel[2 * i] += s * n[0];
                vel[2 * i + 1] += s * n[1];
            }
        }
    }

    /// The interface quantities `Q` of every body from the flat control forces (grid units).
    pub fn quantities(&self, lam: &[f64]) -> Vec<[Vec<f64>; NQ]> {
        (0..self.controls.len())
            .map(|k| {
                let (a, b) = (2 * self.offsets[k], 2 * self.offsets[k + 1]);
                interface_quantities(&self.controls[k], self.h, &lam[a..b])
            })
            .collect()
    }
}

/// Work fields of the Stokes solves of one sharp-interface solve.
pub struct SharpFlow<'a> {
    pub geometry: &'a SharpGeometry,
    stokes: &'a mut StokesSolver,
    /// The last flow and the control forces it belongs to.
    pub state: StokesVec,
    pub last: Option<Vec<f64>>,
    /// Mean body force of the last solve (`NetFlux::Zero`).
    beta: f64,
    fu: Field,
    fv: Field,
    g: Field,
    wu: Field,
    wv: Field,
}

impl<'a> SharpFlow<'a> {
    pub fn new(geometry: &'a SharpGeometry, stokes: &'a mut StokesSolver) -> Self {
        let state = stokes.zeros();
        let (fu, fv, g) = (state.u.clone(), state.v.clone(), state.p.clone());
        Self {
            wu: Field::zeros(geometry.wide.0.clone()),
            wv: Field::zeros(geometry.wide.1.clone()),
            geometry,
            stokes,
            state,
            last: None,
            beta: 0.0,
            fu,
            fv,
            g,
        }
    }

    /// The flow of control forces `lam` (grid units) and the optional body force `(fu, fv)`
    /// (grid units) into `self.state`: the boundary velocity at every control point (2 per
    /// control point, replicated) and the mean body force of a zero net flux.
    pub fn response(
        &mut self,
        comm: &Comm,
        lam: &[f64],
        body: Option<(&Field, &Field)>,
    ) -> (Vec<f64>, f64) {
        self.response_with_source(comm, lam, body, None)
    }

    /// The same with a mass source `g` in the continuity rows (grid units).
    pub fn response_with_source(
        &mut self,
        comm: &Comm,
        lam: &[f64],
        body: Option<(&Field, &Field)>,
        mass: Option<&Field>,
    ) -> (Vec<f64>, f64) {
        let q = self.assemble(comm, lam, body, mass);
        let rep =
            self.stokes
                .solve_with_source(comm, &self.fu, &self.fv, Some(&self.g), &mut self.state);
        self.last = Some(lam.to_vec());
        self.beta = rep.mean_body_force;
        (self.boundary_velocities(comm, &q), rep.mean_body_force)
    }

    /// The right-hand side of the flow of `lam`: `(fu, fv, g)` = body force and mass source
    /// plus the corrections `C(λ)` (grid units); returns the interface quantities.
    fn assemble(
        &mut self,
        comm: &Comm,
        lam: &[f64],
        body: Option<(&Field, &Field)>,
        mass: Option<&Field>,
    ) -> Vec<[Vec<f64>; NQ]> {
        let geo = self.geometry;
        let q = geo.quantities(lam);
        match body {
            Some((bu, bv)) => {
                self.fu.raw_mut().copy_from_slice(bu.raw());
                self.fv.raw_mut().copy_from_slice(bv.raw());
            }
            None => {
                self.fu.fill(0.0);
                self.fv.fill(0.0);
            }
        }
        match mass {
            Some(g) => self.g.raw_mut().copy_from_slice(g.raw()),
            None => self.g.fill(0.0),
        }
        let totals = add_corrections(&geo.rows, &q, &mut self.fu, &mut self.fv, &mut self.g);
        // Discrete balances of each body: its momentum corrections must add up to the force
        // it exerts on the fluid, Σ λ (else the channel gains a different momentum than the
        // body gives), and its continuity corrections to zero (its interior keeps its
        // volume; else the remainder is spread over the whole channel). Both hold in the
        // continuum and to O(h²) here: the defect is removed evenly from the body's
        // corrected rows of each kind.
        let nb = geo.controls.len();
        let sums = comm.ordered_sums(&totals, 3 * nb.max(1));
        for k in 0..nb {
            let (a, b) = (geo.offsets[k], geo.offsets[k + 1]);
            let force = [
                (a..b).map(|m| lam[2 * m]).sum::<f64>(),
                (a..b).map(|m| lam[2 * m + 1]).sum::<f64>(),
                0.0,
            ];
            for (kind, f) in [&mut self.fu, &mut self.fv, &mut self.g]
                .into_iter()
                .enumerate()
            {
                let (cells, count) = (&geo.balanced[k][kind], geo.balanced_counts[k][kind]);
                let shift = (sums[3 * k + kind] - force[kind]) / count as f64;
                for &c in cells {
                    f[c] -= shift;
                }
            }
        }
        q
    }

    /// The corrections `C(λ)` alone (grid units): u- and v-momentum, continuity.
    pub fn corrections(&mut self, comm: &Comm, lam: &[f64]) -> (&Field, &Field, &Field) {
        self.assemble(comm, lam, None, None);
        (&self.fu, &self.fv, &self.g)
    }

    /// The fitted boundary velocities of given velocity fields (owned values read) with the
    /// jumps of `lam` (grid units).
    pub fn fitted_velocities(
        &mut self,
        comm: &Comm,
        u: &Field,
        v: &Field,
        lam: &[f64],
    ) -> Vec<f64> {
        self.state.u.raw_mut().copy_from_slice(u.raw());
        self.state.v.raw_mut().copy_from_slice(v.raw());
        let q = self.geometry.quantities(lam);
        self.last = None;
        self.boundary_velocities(comm, &q)
    }

    /// Fitted boundary velocities of the current state.
    fn boundary_velocities(&mut self, comm: &Comm, q: &[[Vec<f64>; NQ]]) -> Vec<f64> {
        let geo = self.geometry;
        for (w, f) in [(&mut self.wu, &self.state.u), (&mut self.wv, &self.state.v)] {
            let (gw, gf, ny) = (w.layout().ghost, f.layout().ghost, f.ny());
            for i in f.owned_x() {
                let i = i as isize;
                w.column_mut(i)[gw..gw + ny].copy_from_slice(&f.column(i)[gf..gf + ny]);
            }
            w.fill_halo(comm);
        }
        let mut local = Vec::with_capacity(3 * geo.fits.len());
        for f in &geo.fits {
            let qk: [f64; NQ] = std::array::from_fn(|c| q[f.body][c][f.index]);
            let id = geo.offsets[f.body] + f.index;
            local.extend([id as f64, f.u.eval(&self.wu, &qk), f.v.eval(&self.wv, &qk)]);
        }
        let all = comm.all_gather_f64(&local);
        let mut out = vec![0.0; 2 * geo.len()];
        for t in all.chunks_exact(3) {
            let id = t[0] as usize;
            out[2 * id] = t[1];
            out[2 * id + 1] = t[2];
        }
        out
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
    let (vel, _) = flow.response_with_source(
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
        let nc = geo.len();
        let bodies = geo.bodies();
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
            let zero = vec![0.0; 2 * nc];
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
        } = scaling::scale(loads, h, mu, background.as_ref().map(|(_, w, _)| &w[..]));
        let blob = BlobModel {
            epsilon: self.options.control_blob * self.options.control_spacing,
            cutoff: self.options.blob.cutoff,
        };
        let pre = RigidPreconditioner::new(bodies, blob)?;
        let mut x = std::mem::take(&mut self.warm);
        let report = if fs > 0.0 {
            x.iter_mut().for_each(|v| *v /= fs);
            rigid::solve(
                &pre,
                |lam, _| {
                    solves += 1;
                    let mut v = flow.response(comm, lam, None).0;
                    geo.add_normal_mode(lam, &mut v);
                    v
                },
                &w,
                &scaled,
                &mut x,
                &params,
                (0.0, 0.0),
            )
        } else {
            x = vec![0.0; 2 * nc + 3 * particles.len()];
            scaling::at_rest()
        };
        // The flow of the converged forces: the last product's when it was of them.
        let (mut fluid, beta) = if flow.last.as_deref() == Some(&x[..2 * nc]) {
            let q = geo.quantities(&x[..2 * nc]);
            (flow.boundary_velocities(comm, &q), flow.beta)
        } else {
            solves += 1;
            flow.response(comm, &x[..2 * nc], None)
        };
        for (v, b) in fluid.iter_mut().zip(&w) {
            *v += b;
        }
        // The constraint as solved: fitted velocity plus the uniform normal part that closes
        // each body's discrete flux balance (see `add_normal_mode`).
        geo.add_normal_mode(&x[..2 * nc], &mut fluid);
        let rigid = rigid::rigid_marker_velocities(pre.bodies(), &x[2 * nc..]);
        let (sol, warm) = Outcome {
            x,
            markers: nc,
            report,
            stokes_iterations: solves,
            state: flow.state,
            beta,
            background: background.as_ref().map(|(f, _, g)| (f, *g)),
            fluid,
            rigid,
        }
        .finish(h, mu, fs, t0);
        self.warm = warm;
        self.warm_markers = nc;
        Ok(sol)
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

//! Rigid particles in Stokes flow: given each particle's external force and torque, the
//! translational and angular velocities from the rigid-multiblob constraint solve
//! ([`crate::solvers::rigid`]) with the MAC Stokes solver ([`crate::solvers::stokes`]) and the
//! immersed-boundary transfer ([`crate::operators::ib`]) inside the marker mobility
//! `M = J L⁻¹ S / μ`.
//!
//! Scaling: marker forces are divided by a force scale `F_s` (the largest load), velocities
//! are carried as `μ U / F_s` and `μ h Ω / F_s`, lengths in grid cells, so the constraint
//! system is dimensionless and O(1). Markers are regenerated from the replicated particle
//! state at each solve, each rank building only the rings of the bodies that reach its slab
//! ([`markers`]; a marker's owner is the rank whose slab holds its cell column, a body's the
//! rank whose slab holds its centre). The constraint unknowns are distributed the same way
//! ([`crate::solvers::rigid::distributed`]), and the solver object keeps the last solution as
//! the warm start of the next ([`warm`]: the only state that follows the bodies between
//! solves). docs/decomposition.md describes the layout.

pub mod inertial;
mod markers;
mod report;
mod scaling;
pub mod sharp;
mod warm;

pub use report::{ParticleVelocityReport, RigidReport};
pub use warm::SavedWarmStart;

use crate::geometry::Vec2;
use crate::grid::SlabGrid;
use crate::operators::ib::MarkerCloud;
use crate::physics::{FluidParams, Particle};
use crate::solvers::krylov::KrylovParams;
use crate::solvers::rigid::distributed::MarkerLayout;
use crate::solvers::rigid::{self, BlobModel};
use crate::solvers::stokes::{StokesMethod, StokesSolver, StokesVec};
use decomposition::{Comm, DecompositionError, Field};
use scaling::{Outcome, Scaled};
use std::time::Instant;
use warm::BlobWarm;

/// Errors of the hydrodynamic solve; each names the quantity at fault.
#[derive(Debug, thiserror::Error)]
pub enum HydroError {
    #[error(transparent)]
    Decomposition(#[from] DecompositionError),
    #[error("loads: {got} (force, torque) pairs given for {particles} particles")]
    LoadCount { got: usize, particles: usize },
    #[error("particle {particle}: a boundary marker at y = {y} m lies outside the channel 0 < y < {height} m")]
    OutsideChannel {
        particle: usize,
        y: f64,
        height: f64,
    },
    #[error(
        "particle {particle}: the load (force, torque) must be finite, got {force:?}, {torque}"
    )]
    Load {
        particle: usize,
        force: Vec2,
        torque: f64,
    },
    #[error("particle {particle}: its boundary comes within {gap:e} m of a wall; the interface coupling needs {clearance:e} m (2 grid cells; the multiblob coupling has no such limit)")]
    WallClearance {
        particle: usize,
        gap: f64,
        clearance: f64,
    },
    #[error("particles {a} and {b} are {gap:e} m apart; the interface coupling needs {limit:e} m (1 grid cell) between boundaries (the multiblob coupling has no such limit)")]
    TooClose {
        a: usize,
        b: usize,
        gap: f64,
        limit: f64,
    },
    #[error("fluid.viscosity must be positive and finite, got {0}")]
    Viscosity(f64),
    #[error("hydrodynamics options: {0}")]
    Options(String),
    /// A checkpoint's Navier–Stokes state that does not fit the grid.
    #[error("{0}")]
    Checkpoint(String),
    #[error(transparent)]
    Preconditioner(#[from] rigid::PreconditionerError),
}

/// Loosest relative tolerance of an inner Stokes solve.
const MAX_INNER_RTOL: f64 = 1e-6;

/// How the rigid boundaries enter the flow.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HydroMethod {
    /// Sharp interface: the immersed interface method with the force density on control
    /// points as unknown ([`sharp`]).
    Interface,
    /// The rigid multiblob immersed boundary method (regularised kernel, inset markers).
    Multiblob,
}

/// Numerical options of the rigid-body solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HydroOptions {
    pub method: HydroMethod,
    /// Interface method: control-point spacing along each boundary, grid cells.
    pub control_spacing: f64,
    /// Interface method: preconditioner blob size per control spacing.
    pub control_blob: f64,
    /// Marker spacing along each boundary, in grid cells (1–4; 2 conditions the constraint
    /// solve best, Kallemov et al. 2016).
    pub marker_spacing: f64,
    /// Markers sit this many grid cells inside the boundary (along the normal), so that the
    /// hydrodynamic radius of the marker ring matches the particle (calibrated once on the
    /// torque on a rotating cylinder, 4πμa²Ω; see docs/hydrodynamics.md).
    pub marker_inset: f64,
    /// Relative tolerance of the constraint solve.
    pub rtol: f64,
    /// Relative tolerance of the inner Stokes solves: the tightest one asked for (at the start
    /// of the constraint solve and for the final flow); later ones are relaxed up to
    /// `MAX_INNER_RTOL` (1e-6) as the outer residual falls (inexact Krylov). Only the
    /// iterative `StokesMethod::Multigrid` uses it: the default Fourier solve is direct.
    pub stokes_rtol: f64,
    pub max_iterations: usize,
    /// GMRES restart length of the constraint solve (basis vectors of two numbers per
    /// marker or control point and three per body, distributed by owner).
    pub restart: usize,
    /// Preconditioner Stokeslet blob size and log cut-off, grid cells.
    pub blob: BlobModel,
}

impl Default for HydroOptions {
    fn default() -> Self {
        Self {
            method: HydroMethod::Interface,
            control_spacing: 2.0,
            control_blob: 0.25,
            marker_spacing: 2.0,
            marker_inset: 0.43,
            rtol: 1e-8,
            stokes_rtol: 1e-10,
            max_iterations: 200,
            restart: 200,
            blob: BlobModel {
                epsilon: 1.5,
                cutoff: 16.0,
            },
        }
    }
}

/// Velocities of the particles and the flow they drive.
#[derive(Debug, Clone)]
pub struct RigidSolution {
    /// Translational velocity per particle, m/s.
    pub velocities: Vec<Vec2>,
    /// Angular velocity per particle, rad/s (counter-clockwise positive).
    pub angular_velocities: Vec<f64>,
    /// Constraint-solve (outer FGMRES) iterations.
    pub iterations: usize,
    /// Inner Stokes FGMRES iterations, summed over the solve.
    pub stokes_iterations: usize,
    /// Relative residual of the constraint solve.
    pub residual: f64,
    pub converged: bool,
    /// Largest |fluid velocity − rigid velocity| at a marker over the largest rigid marker speed.
    /// Interface coupling: at a control point, the fitted velocity with the uniform normal
    /// part that closes each body's discrete flux balance (docs/hydrodynamics.md §11).
    pub rigidity_error: f64,
    /// Mean pressure gradient dp/dx holding the flux at zero (`NetFlux::Zero`), Pa/m.
    pub mean_pressure_gradient: f64,
    pub markers: usize,
    pub wall_time: f64,
    /// Velocity (m/s) on x-faces and y-faces, pressure (Pa, zero mean) in cells.
    pub u: Field,
    pub v: Field,
    pub p: Field,
}

/// A reusable rigid-body velocity solver (Stokes solver, work fields and warm start).
#[derive(Debug)]
pub struct HydroSolver {
    slab: SlabGrid,
    fluid: FluidParams,
    pub options: HydroOptions,
    stokes: StokesSolver,
    /// The warm start, held by the bodies' owners (either coupling: markers or control
    /// points).
    blob_warm: BlobWarm,
    /// Flow state and spread forces of the last Stokes solve (work space).
    work: Option<(StokesVec, Field, Field)>,
}

impl HydroSolver {
    pub fn new(
        slab: &SlabGrid,
        fluid: &FluidParams,
        options: HydroOptions,
    ) -> Result<Self, HydroError> {
        if !(fluid.viscosity > 0.0 && fluid.viscosity.is_finite()) {
            return Err(HydroError::Viscosity(fluid.viscosity));
        }
        if !(0.0..=1.0).contains(&options.marker_inset) {
            return Err(HydroError::Options(format!(
                "marker_inset must lie in [0, 1] grid cells, got {}",
                options.marker_inset
            )));
        }
        if !(0.5..=4.0).contains(&options.control_spacing) {
            return Err(HydroError::Options(format!(
                "control_spacing must lie in [0.5, 4] grid cells, got {}",
                options.control_spacing
            )));
        }
        if !(options.control_blob > 0.0 && options.control_blob.is_finite()) {
            return Err(HydroError::Options(format!(
                "control_blob must be positive and finite, got {}",
                options.control_blob
            )));
        }
        if !(0.5..=4.0).contains(&options.marker_spacing) {
            return Err(HydroError::Options(format!(
                "marker_spacing must lie in [0.5, 4] grid cells, got {}",
                options.marker_spacing
            )));
        }
        let mut stokes = StokesSolver::new(slab, fluid.net_flux)?;
        stokes.params.rtol = options.stokes_rtol;
        Ok(Self {
            slab: slab.clone(),
            fluid: *fluid,
            options,
            stokes,
            blob_warm: BlobWarm::Cold,
            work: None,
        })
    }

    /// Zero velocity and pressure fields shaped like this solver's flow.
    pub fn zeros(&self) -> StokesVec {
        self.stokes.zeros()
    }

    /// The warm start of the next solve, `(λ_m, U_k, Ω_k)` scaled as in the constraint
    /// system times the force scale, as a checkpoint saves it (each rank's runs of marker
    /// values, every body's values); `None` before the first solve. Save it in a checkpoint
    /// so that a restarted run continues bitwise. Collective.
    pub fn warm_start(&self, comm: &Comm) -> Option<SavedWarmStart> {
        self.blob_warm.saved(comm)
    }

    /// Restores a saved [`HydroSolver::warm_start`] (`markers`: every marker's 2 values, by
    /// global id; a length that does not match the next solve's markers is ignored: that
    /// solve starts cold).
    pub fn set_warm_start(&mut self, markers: &[f64], bodies: &[f64]) {
        self.blob_warm = if bodies.is_empty() {
            BlobWarm::Cold
        } else {
            BlobWarm::Global {
                lambda: markers.to_vec(),
                bodies: bodies.to_vec(),
            }
        };
    }

    /// Unit-scaled Stokes solve for marker forces `lam` (2 per marker of `cloud`): the
    /// velocities `J L⁻¹ S λ` at those markers; the state stays in `self.work` (reused from
    /// solve to solve).
    fn stokes_response(
        &mut self,
        comm: &Comm,
        cloud: &MarkerCloud,
        lam: &[f64],
        rtol: f64,
        its: &mut usize,
    ) -> (Vec<Vec2>, f64) {
        self.stokes.params.rtol = rtol;
        let forces: Vec<Vec2> = lam.chunks_exact(2).map(|c| [c[0], c[1]]).collect();
        let stokes = &mut self.stokes;
        let (state, fu, fv) = self.work.get_or_insert_with(|| {
            let s = stokes.zeros();
            let (u, v) = (s.u.clone(), s.v.clone());
            (s, u, v)
        });
        cloud.spread(comm, &forces, fu, fv);
        if stokes.method == StokesMethod::Multigrid {
            // Iterative solves start from zero, so that a restart repeats them bitwise.
            for f in [&mut state.u, &mut state.v, &mut state.p] {
                f.fill(0.0);
            }
        }
        let rep = stokes.solve(comm, fu, fv, state);
        *its += rep.krylov.iterations;
        let vel = cloud.interpolate(comm, &mut state.u, &mut state.v);
        (vel, rep.mean_body_force)
    }

    /// Velocities driven by `loads[k] = (force N/m, torque N m/m)` on particle k (steady Stokes).
    pub fn solve(
        &mut self,
        comm: &Comm,
        particles: &[Particle],
        loads: &[(Vec2, f64)],
    ) -> Result<RigidSolution, HydroError> {
        self.solve_driven(comm, particles, loads, None)
    }

    /// The same for the unsteady Stokes system of a Navier–Stokes step,
    /// `(c μ/h²) u − μ Δu + ∇p = f + S λ` with `drive = (c, f)` (see [`Drive`]); `None` is
    /// steady Stokes (`c = 0`, `f = 0`). The flow of `f` alone, `u_f`, enters the constraint as
    /// the background marker velocity (`J(u_f + L⁻¹Sλ) = K Y`), and the returned flow is the
    /// sum.
    pub fn solve_driven(
        &mut self,
        comm: &Comm,
        particles: &[Particle],
        loads: &[(Vec2, f64)],
        drive: Option<Drive<'_>>,
    ) -> Result<RigidSolution, HydroError> {
        let t0 = Instant::now();
        if loads.len() != particles.len() {
            return Err(HydroError::LoadCount {
                got: loads.len(),
                particles: particles.len(),
            });
        }
        for (k, &(force, torque)) in loads.iter().enumerate() {
            if !(force[0].is_finite() && force[1].is_finite() && torque.is_finite()) {
                return Err(HydroError::Load {
                    particle: k,
                    force,
                    torque,
                });
            }
        }
        let shift = drive.as_ref().map_or(0.0, |d| d.shift);
        if !(shift >= 0.0 && shift.is_finite()) {
            return Err(HydroError::Options(format!(
                "the time-derivative shift must be finite and non-negative, got {shift}"
            )));
        }
        self.stokes.set_shift(shift);
        if self.options.method == HydroMethod::Interface {
            return self.solve_sharp(comm, particles, loads, drive, t0);
        }
        self.solve_multiblob(comm, particles, loads, drive, t0)
    }

    /// The multiblob coupling's solve, distributed by marker and body owner.
    fn solve_multiblob(
        &mut self,
        comm: &Comm,
        particles: &[Particle],
        loads: &[(Vec2, f64)],
        drive: Option<Drive<'_>>,
        t0: Instant,
    ) -> Result<RigidSolution, HydroError> {
        let (h, mu) = (self.slab.grid.h, self.fluid.viscosity);
        let local = markers::local_markers(&self.slab, comm, &self.options, particles)?;
        let (layout, cloud) = (&local.layout, &local.cloud);
        let nm = layout.markers();
        let mut stokes_its = 0;
        // The flow of the body force alone (m/s, Pa/m for the flux-holding gradient) and its
        // velocity at the markers.
        let background = drive
            .as_ref()
            .map(|d| self.driven_flow(comm, cloud, d, &mut stokes_its));
        let flat: Option<Vec<f64>> = background
            .as_ref()
            .map(|(_, w, _)| w.iter().flat_map(|v| [v[0], v[1]]).collect());
        let Scaled {
            fs,
            loads: scaled,
            background: w,
        } = scaling::scale_over(comm, loads, h, mu, flat.as_deref());
        let pre = layout.preconditioner(comm, self.options.blob)?;
        let params = self.krylov_params();
        let warm = self
            .blob_warm
            .take(comm, layout, &local.counts, &local.owners);
        let tight = self.options.stokes_rtol;
        let (lambda, y, report) = if fs > 0.0 {
            let mut x = match warm {
                Some((lambda, bodies)) => layout.local_part(comm, &lambda, &bodies),
                None => Vec::new(),
            };
            x.iter_mut().for_each(|v| *v /= fs);
            let report = layout.solve(
                comm,
                &pre,
                |lam, eta| {
                    let (vel, _) = self.stokes_response(comm, cloud, lam, eta, &mut stokes_its);
                    vel.iter().flat_map(|v| [v[0], v[1]]).collect()
                },
                &w,
                &scaled,
                &mut x,
                &params,
                // A loose fluid tolerance may ask for more than MAX_INNER_RTOL itself.
                (tight, MAX_INNER_RTOL.max(tight)),
            );
            let y = layout.replicate_bodies(comm, &x[2 * nm..], particles.len());
            x.truncate(2 * nm);
            (x, y, report)
        } else {
            // No load and no flow to carry the particles: no motion.
            (
                vec![0.0; 2 * nm],
                vec![0.0; 3 * particles.len()],
                scaling::at_rest(),
            )
        };
        // The flow of the converged forces, and the rigidity check on it.
        let (vel, beta) = self.stokes_response(comm, cloud, &lambda, tight, &mut stokes_its);
        let mut fluid: Vec<f64> = vel.iter().flat_map(|v| [v[0], v[1]]).collect();
        for (f, b) in fluid.iter_mut().zip(&w) {
            *f += b;
        }
        let state = self.work.as_ref().expect("solved").0.clone();
        Ok(self.conclude(
            comm,
            layout,
            Solved {
                lambda,
                fluid,
                counts: local.counts,
                owners: local.owners,
            },
            Outcome {
                y,
                report,
                stokes_iterations: stokes_its,
                state,
                beta,
                background: background.as_ref().map(|(f, _, g)| (f, *g)),
            },
            fs,
            t0,
        ))
    }

    /// The end of either coupling's distributed solve: the rigidity check of the converged
    /// flow, the solution in SI units, and the warm start the bodies' owners keep for the
    /// next solve.
    fn conclude(
        &mut self,
        comm: &Comm,
        layout: &MarkerLayout,
        solved: Solved,
        outcome: Outcome<'_>,
        fs: f64,
        t0: Instant,
    ) -> RigidSolution {
        let (h, mu) = (self.slab.grid.h, self.fluid.viscosity);
        let rigid = layout.rigid_velocities(&outcome.y);
        let error = rigidity_error(comm, &solved.fluid, &rigid);
        let y = outcome.y.clone();
        let sol = outcome.finish((h, mu, fs), solved.counts.iter().sum(), error, t0);
        self.blob_warm = BlobWarm::owned(
            comm,
            layout,
            &solved.lambda,
            &y,
            fs,
            solved.counts,
            solved.owners,
        );
        sol
    }

    /// Parameters of the constraint solve's FGMRES.
    fn krylov_params(&self) -> KrylovParams {
        KrylovParams {
            rtol: self.options.rtol,
            atol: 0.0,
            max_iters: self.options.max_iterations,
            restart: self.options.restart.max(1),
        }
    }

    /// The flow of the drive's body force alone in physical units (u, v m/s; p Pa), its
    /// velocity at the markers, and the mean pressure gradient (Pa/m) holding the flux.
    fn driven_flow(
        &mut self,
        comm: &Comm,
        cloud: &MarkerCloud,
        d: &Drive<'_>,
        its: &mut usize,
    ) -> (StokesVec, Vec<Vec2>, f64) {
        let (h, mu) = (self.slab.grid.h, self.fluid.viscosity);
        let g = h * h / mu;
        let mut fu = d.fu.clone();
        let mut fv = d.fv.clone();
        fu.raw_mut().iter_mut().for_each(|x| *x *= g);
        fv.raw_mut().iter_mut().for_each(|x| *x *= g);
        let mut flow = self.stokes.zeros();
        self.stokes.params.rtol = self.options.stokes_rtol;
        let rep = self.stokes.solve(comm, &fu, &fv, &mut flow);
        *its += rep.krylov.iterations;
        // Grid-unit pressure of a physical-velocity solve is p h/μ.
        flow.p.raw_mut().iter_mut().for_each(|x| *x *= mu / h);
        let w = cloud.interpolate(comm, &mut flow.u, &mut flow.v);
        (flow, w, -rep.mean_body_force * mu / (h * h))
    }
}

/// The time-discrete part of a Navier–Stokes step seen by the rigid solve: the operator
/// shift `c = a₀ ρ h²/(μ Δt)` (grid units) and the known body force `f` (N/m³ on the u and v
/// faces: `ρ`-weighted old velocities and the extrapolated advection).
#[derive(Debug, Clone, Copy)]
pub struct Drive<'a> {
    pub shift: f64,
    pub fu: &'a Field,
    pub fv: &'a Field,
}

/// What either coupling's distributed solve ends with, besides its [`Outcome`] (scaled).
struct Solved {
    /// This rank's λ (2 per marker or control point).
    lambda: Vec<f64>,
    /// The converged flow's velocity at this rank's points, background included (2 each).
    fluid: Vec<f64>,
    /// Markers (or control points) of every body, and every body's owner.
    counts: Vec<usize>,
    owners: Vec<usize>,
}

/// Largest |fluid − rigid velocity| at a marker or control point over the largest rigid
/// speed (`fluid` 2 per point, this rank's points). Collective.
fn rigidity_error(comm: &Comm, fluid: &[f64], rigid: &[Vec2]) -> f64 {
    let (mut err, mut speed) = (0.0f64, 0.0f64);
    for (f, r) in fluid.chunks_exact(2).zip(rigid) {
        err = err.max((f[0] - r[0]).hypot(f[1] - r[1]));
        speed = speed.max(r[0].hypot(r[1]));
    }
    let (err, speed) = (comm.max(err), comm.max(speed));
    if speed > 0.0 {
        err / speed
    } else {
        err
    }
}

/// One rigid-body velocity solve (builds a solver; keep a [`HydroSolver`] to warm-start).
pub fn rigid_velocities(
    slab: &SlabGrid,
    comm: &Comm,
    fluid: &FluidParams,
    particles: &[Particle],
    loads: &[(Vec2, f64)],
    options: HydroOptions,
) -> Result<RigidSolution, HydroError> {
    HydroSolver::new(slab, fluid, options)?.solve(comm, particles, loads)
}

//! Electrostatics of the particle suspension: `div(σ grad φ) = 0`, σ piecewise constant,
//! `[φ] = 0` and `[σ ∂φ/∂n] = 0` on each particle boundary, `φ = φ_L` at x = 0, `φ = φ_R`
//! at x = W, `∂φ/∂y = 0` at y = 0, H; `E = −grad φ`; DEP force and torque from the Maxwell
//! stress ([`mst`]).
//!
//! Method: the augmented immersed interface method ([`crate::operators::iim`], [`schur`]):
//! GMRES over the jump `q = [∂φ/∂n]` at control points, each iteration one
//! constant-coefficient Poisson solve by multigrid-preconditioned FGMRES
//! ([`crate::solvers::multigrid`]). [`ElectricSolver`] keeps the multigrid hierarchy, the
//! electrode solution and the last `q` and potential, so a solve after a small particle move
//! starts from the previous one. [`solve_forces`] is the one-shot entry.

pub mod dipole;
mod fields;
pub mod geometry;
pub mod jumps;
pub mod mst;
mod report;
pub mod resolution;
pub mod schur;
mod solver;

pub use fields::electric_field;
pub use report::{ForcesReport, GridReport, ParticleReport};
pub use solver::{
    ElectricSolver, ImaginaryPart, InterfaceTraffic, PotentialSolution, WarmState, GHOST,
};

use crate::grid::SlabGrid;
use crate::physics::{ElectricParams, FluidParams, Particle};
use crate::solvers::krylov::KrylovParams;
use crate::solvers::multigrid::MultigridError;
use decomposition::{Comm, DecompositionError, Field};
use mst::MarkerRecord;
use std::sync::Arc;
use std::time::Instant;

#[derive(Debug, thiserror::Error)]
pub enum ElectricError {
    #[error("electric: {0}")]
    Input(String),
    #[error("electric: interface system not converged after {iterations} iterations (relative residual {residual:e})")]
    NotConverged { iterations: usize, residual: f64 },
    #[error("electric: a multigrid Poisson solve did not reach the relative residual {rtol:e} (round-off floor? raise poisson_rtol)")]
    PoissonNotConverged { rtol: f64 },
    #[error(transparent)]
    Multigrid(#[from] MultigridError),
    #[error("electric: {0}")]
    Decomposition(#[from] DecompositionError),
}

/// Exact Dirichlet data on all four sides (verification only).
pub type BoundaryFunction = Arc<dyn Fn([f64; 2]) -> f64 + Send + Sync>;

#[derive(Clone)]
pub struct ElectricOptions {
    /// Relative residual of the interface system.
    pub rtol: f64,
    /// Relative residual of each Poisson solve. Round-off bounds what is reachable: about
    /// `1e-16 N²` for an `N x N` grid (1e-10 at 1024²).
    pub poisson_rtol: f64,
    pub max_iters: usize,
    /// GMRES restart length of the interface system: each of its basis vectors carries a
    /// grid field (the potential it induces), so this bounds the solve's memory.
    pub restart: usize,
    /// Control-point spacing along each boundary, in cells.
    pub control_spacing: f64,
    /// Compute the contour-integral cross-check.
    pub contour: bool,
    /// Loosen inner Poisson tolerances as the interface residual falls (inexact Krylov);
    /// `poisson_rtol` is then the tightest one used.
    pub inexact: bool,
    /// Verification only: impose `φ = f(x)` on all four sides instead of electrodes and
    /// insulating walls.
    pub exact_boundary: Option<BoundaryFunction>,
    /// Verification only, with `exact_boundary` in AC: `Im φ̂ = f(x)` on all four sides
    /// (otherwise zero, the electrode amplitudes being real), so that an exact complex
    /// solution can be imposed on the box.
    pub exact_boundary_im: Option<BoundaryFunction>,
}

impl std::fmt::Debug for ElectricOptions {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ElectricOptions")
            .field("rtol", &self.rtol)
            .field("poisson_rtol", &self.poisson_rtol)
            .field("max_iters", &self.max_iters)
            .field("restart", &self.restart)
            .field("control_spacing", &self.control_spacing)
            .field("contour", &self.contour)
            .field("inexact", &self.inexact)
            .field("exact_boundary", &self.exact_boundary.is_some())
            .field("exact_boundary_im", &self.exact_boundary_im.is_some())
            .finish()
    }
}

impl Default for ElectricOptions {
    fn default() -> Self {
        Self {
            rtol: 1e-7,
            poisson_rtol: 1e-9,
            max_iters: 100,
            restart: 100,
            control_spacing: 1.0,
            contour: true,
            inexact: true,
            exact_boundary: None,
            exact_boundary_im: None,
        }
    }
}

impl ElectricOptions {
    pub(crate) fn poisson_params(&self) -> KrylovParams {
        KrylovParams {
            rtol: self.poisson_rtol,
            atol: 0.0,
            max_iters: 200,
            restart: 40,
        }
    }
}

/// Force and torque on one particle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParticleForce {
    /// Surface Maxwell-stress force, N/m.
    pub force: [f64; 2],
    /// Surface torque, N m/m.
    pub torque: f64,
    /// Cross-check on a fluid contour (NaN if not computed).
    pub contour_force: [f64; 2],
    pub contour_torque: f64,
    /// Offset of that contour from the boundary, m.
    pub contour_offset: f64,
}

impl ParticleForce {
    /// The force to drive the dynamics: the contour integral when it was computed (measured
    /// to be the more accurate one, docs/electric.md), else the surface integral.
    pub fn dep_force(&self) -> [f64; 2] {
        if self.contour_force.iter().all(|v| v.is_finite()) {
            self.contour_force
        } else {
            self.force
        }
    }
}

/// The imaginary parts of an AC solve's amplitudes: `Im φ̂` (V) and `Im Ê` (V/m).
pub struct ImaginaryFields {
    pub potential: Field,
    pub field_x: Field,
    pub field_y: Field,
}

/// Everything one electric solve produces.
pub struct ElectricSolution {
    /// In AC, time averages.
    pub forces: Vec<ParticleForce>,
    /// φ (V), E components and |E| (V/m), cell-centred, halo filled. In AC: `Re φ̂`,
    /// `Re Ê` and the rms magnitude `√(½ |Ê|²)`.
    pub potential: Field,
    pub field_x: Field,
    pub field_y: Field,
    pub field_magnitude: Field,
    /// AC only: `Im φ̂` and `Im Ê`.
    pub imaginary: Option<ImaginaryFields>,
    /// This rank's boundary markers, ordered by particle and index (all of them on one
    /// rank; in AC their fields are `Re Ê` and their traction the time average); [`mst::gather_records`] brings every rank's to rank 0 for an output.
    pub markers: Vec<MarkerRecord>,
    /// Interface GMRES iterations and total multigrid-FGMRES iterations.
    pub iterations: usize,
    pub poisson_iterations: usize,
    /// Bytes this rank sent for the particles' part of the solve: the distributed jumps
    /// ([`PotentialSolution::interface_traffic`]) and the forces (the per-particle sums of
    /// the surface and contour integrals). Without a replicated gather both are bounded by
    /// the points near slab edges and a few numbers per particle (docs/decomposition.md).
    pub interface_traffic: InterfaceTraffic,
    pub force_bytes: u64,
    pub residual: f64,
    pub wall_time: f64,
}

impl ElectricSolver {
    /// Solves for φ and the DEP forces with the particles at their current poses. In AC the
    /// forces and torques are time averages, `⟨T⟩ = ½ ε_f Re(Ê Ê*ᵀ − ½ |Ê|² I)`, which is
    /// `½ (T(Re Ê) + T(Im Ê))`: each integral runs once per part of the amplitude.
    pub fn solve(
        &mut self,
        comm: &Comm,
        fluid: &FluidParams,
        electric: &ElectricParams,
        particles: &[Particle],
    ) -> Result<ElectricSolution, ElectricError> {
        let t0 = Instant::now();
        let sol = self.solve_potential(comm, particles)?;
        let (forces, markers, force_bytes) =
            self.loads(comm, &sol, particles, fluid.permittivity());
        let geo = &sol.geometry;
        let (ex, ey, mut em) = electric_field(
            comm,
            self,
            Some(electric),
            geo,
            &sol.potential,
            &sol.q_near,
            &sol.dq_near,
        );
        let imaginary = sol.imaginary.as_ref().map(|im| {
            let (ix, iy, im_mag) = electric_field(
                comm,
                self,
                None,
                geo,
                &im.potential,
                &im.q_near,
                &im.dq_near,
            );
            // The rms field: |E|_rms² = ½ (|Re Ê|² + |Im Ê|²).
            for (a, b) in em.raw_mut().iter_mut().zip(im_mag.raw()) {
                *a = (0.5 * (*a * *a + b * b)).sqrt();
            }
            ImaginaryFields {
                potential: im.potential.clone(),
                field_x: ix,
                field_y: iy,
            }
        });
        Ok(ElectricSolution {
            forces,
            potential: sol.potential,
            field_x: ex,
            field_y: ey,
            field_magnitude: em,
            imaginary,
            markers,
            iterations: sol.iterations,
            poisson_iterations: sol.poisson_iterations,
            interface_traffic: sol.interface_traffic,
            force_bytes,
            residual: sol.residual,
            wall_time: t0.elapsed().as_secs_f64(),
        })
    }

    /// The DEP force and torque on each particle of a solved potential (in AC their period
    /// averages), this rank's marker records, and the bytes sent for them. Collective.
    pub fn loads(
        &self,
        comm: &Comm,
        sol: &PotentialSolution,
        particles: &[Particle],
        eps: f64,
    ) -> (Vec<ParticleForce>, Vec<MarkerRecord>, u64) {
        let before = comm.times().bytes_sent;
        let geo = &sol.geometry;
        let (mut surf, mut markers) = mst::surface_forces(
            comm,
            geo,
            &sol.potential,
            &sol.q_near,
            &sol.dq_near,
            particles,
            eps,
        );
        if let Some(im) = &sol.imaginary {
            let (si, mi) = mst::surface_forces(
                comm,
                geo,
                &im.potential,
                &im.q_near,
                &im.dq_near,
                particles,
                eps,
            );
            surf = time_average(&surf, &si);
            for (m, i) in markers.iter_mut().zip(&mi) {
                m.traction = [
                    0.5 * (m.traction[0] + i.traction[0]),
                    0.5 * (m.traction[1] + i.traction[1]),
                ];
            }
        }
        let g = &self.slab.grid;
        let (contour, delta) = if self.opts.contour {
            let delta: Vec<f64> = (0..particles.len())
                .map(|k| mst::contour_offset(k, particles, g.width, g.height))
                .collect();
            let on =
                |u: &Field| mst::contour_forces(comm, geo, u, particles, eps, g.h, g.nx, &delta);
            let mut c = on(&sol.potential);
            if let Some(im) = &sol.imaginary {
                c = time_average(&c, &on(&im.potential));
            }
            (c, delta)
        } else {
            (
                vec![[f64::NAN; 3]; particles.len()],
                vec![f64::NAN; particles.len()],
            )
        };
        let force_bytes = comm.times().bytes_sent - before;
        let forces = surf
            .iter()
            .zip(&contour)
            .zip(&delta)
            .map(|((s, c), d)| ParticleForce {
                force: [s[0], s[1]],
                torque: s[2],
                contour_force: [c[0], c[1]],
                contour_torque: c[2],
                contour_offset: *d,
            })
            .collect();
        (forces, markers, force_bytes)
    }
}

/// `½ (a + b)` per particle: the time average of a quadratic load from the loads of the
/// amplitude's real and imaginary parts.
fn time_average(a: &[[f64; 3]], b: &[[f64; 3]]) -> Vec<[f64; 3]> {
    a.iter()
        .zip(b)
        .map(|(a, b)| {
            [
                0.5 * (a[0] + b[0]),
                0.5 * (a[1] + b[1]),
                0.5 * (a[2] + b[2]),
            ]
        })
        .collect()
}

/// One-shot electric solve and DEP forces (builds the solver, solves once).
pub fn solve_forces(
    slab: &SlabGrid,
    comm: &Comm,
    electric: &ElectricParams,
    fluid: &FluidParams,
    particles: &[Particle],
    opts: ElectricOptions,
) -> Result<ElectricSolution, ElectricError> {
    let t0 = Instant::now();
    let mut solver = ElectricSolver::new(slab, comm, electric, fluid, opts)?;
    let mut sol = solver.solve(comm, fluid, electric, particles)?;
    sol.wall_time = t0.elapsed().as_secs_f64();
    Ok(sol)
}

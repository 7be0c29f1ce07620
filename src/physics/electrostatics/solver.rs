//! The electric solver object: multigrid hierarchy, electrode solution and warm-start
//! state, reused across particle moves.

use super::geometry::{owner_column, InterfaceGeometry};
use super::resolution::validate;
use super::schur::{Augmented, AugmentedSpace};
use super::{ElectricError, ElectricOptions};
use crate::grid::SlabGrid;
use crate::physics::{check_conductivity, ElectricParams, FluidParams, Particle};
use crate::solvers::krylov::{fgmres_inexact, KrylovParams, KrylovReport};
use crate::solvers::multigrid::{Multigrid, YBoundary};
use decomposition::{Comm, Field, Layout, Stagger};
use std::sync::Arc;

/// Ghost columns of the potential: the widest fit stencil reaches 4 columns.
pub const GHOST: usize = 5;

/// The converged augmented solve.
pub struct PotentialSolution {
    pub geometry: InterfaceGeometry,
    /// Potential φ (halo filled).
    pub potential: Field,
    /// Flat jump `q` over all control points.
    pub q: Vec<f64>,
    pub iterations: usize,
    pub poisson_iterations: usize,
    /// Relative residual of the interface system.
    pub residual: f64,
}

pub struct ElectricSolver {
    pub slab: SlabGrid,
    pub layout: Arc<Layout>,
    mg: Multigrid,
    pub fluid_conductivity: f64,
    pub opts: ElectricOptions,
    /// Potential of the electrodes (or exact boundary data) alone.
    boundary_solution: Field,
    /// Warm-start state of the last solve: control-point counts, q and φ_q.
    warm: Option<(Vec<usize>, Vec<f64>, Field)>,
    pub boundary_poisson_iterations: usize,
}

impl ElectricSolver {
    pub fn new(
        slab: &SlabGrid,
        comm: &Comm,
        electric: &ElectricParams,
        fluid: &FluidParams,
        opts: ElectricOptions,
    ) -> Result<Self, ElectricError> {
        if let Err(e) = check_conductivity(fluid.conductivity) {
            return Err(ElectricError::Input(format!("fluid conductivity {e}")));
        }
        if !(electric.left_potential.is_finite() && electric.right_potential.is_finite()) {
            return Err(ElectricError::Input(
                "electrode potentials must be finite".into(),
            ));
        }
        let layout = slab.layout(Stagger::Cell, GHOST, false)?;
        let y_bc = if opts.exact_boundary.is_some() {
            YBoundary::Dirichlet
        } else {
            YBoundary::Neumann
        };
        let mg = Multigrid::new(layout.clone(), slab.grid.h, y_bc)?;
        let b = boundary_rhs(slab, &layout, electric, &opts);
        let mut ub = Field::zeros(layout.clone());
        let rep = mg.solve(comm, &b, &mut ub, &opts.poisson_params());
        // `!= 0`, not `> 0`: a NaN norm (non-finite data) is a failure too.
        if !rep.converged && rep.rhs_norm != 0.0 {
            return Err(ElectricError::PoissonNotConverged {
                rtol: opts.poisson_rtol,
            });
        }
        ub.fill_halo(comm);
        Ok(Self {
            slab: slab.clone(),
            layout,
            mg,
            fluid_conductivity: fluid.conductivity,
            opts,
            boundary_solution: ub,
            warm: None,
            boundary_poisson_iterations: rep.iterations,
        })
    }

    /// Forgets the warm-start state.
    pub fn reset(&mut self) {
        self.warm = None;
    }

    /// The warm-start state, for checkpoints: control-point counts per particle, the flat
    /// jump `q` (replicated) and this rank's slab of the particle-induced potential `φ_q`.
    /// `None` before the first solve.
    pub fn warm_state(&self) -> Option<(&[usize], &[f64], &Field)> {
        self.warm.as_ref().map(|(c, q, u)| (&c[..], &q[..], u))
    }

    /// Restores a state from [`ElectricSolver::warm_state`] (`potential` in this solver's
    /// layout, its owned points set; the halo is filled here), so that a restarted run
    /// repeats the next solve bit for bit. Collective.
    pub fn restore_warm_state(
        &mut self,
        comm: &Comm,
        counts: Vec<usize>,
        q: Vec<f64>,
        mut potential: Field,
    ) -> Result<(), ElectricError> {
        if potential.layout() != &self.layout || q.len() != counts.iter().sum::<usize>() {
            return Err(ElectricError::Input(format!(
                "warm state: expected the potential's layout and {} jumps, got {} jumps",
                counts.iter().sum::<usize>(),
                q.len()
            )));
        }
        potential.fill_halo(comm);
        self.warm = Some((counts, q, potential));
        Ok(())
    }

    /// One constant-coefficient Poisson solve `Δ_h u = rhs` by this solver's multigrid-
    /// preconditioned FGMRES at its `poisson_rtol`, `u` the start and the result: the unit of
    /// cost its benchmark compares the electric solve with (the solve carries no particles).
    pub fn plain_poisson(&self, comm: &Comm, rhs: &Field, u: &mut Field) -> KrylovReport {
        self.mg.solve(comm, rhs, u, &self.opts.poisson_params())
    }

    /// Potential of the boundary data alone (no particles).
    pub fn boundary_solution(&self) -> &Field {
        &self.boundary_solution
    }

    /// Multigrid-FGMRES solve; returns the iterations and sets `failed` when the tolerance
    /// was not met.
    fn poisson(
        &self,
        comm: &Comm,
        rhs: &Field,
        u: &mut Field,
        rtol: f64,
        failed: &mut bool,
    ) -> usize {
        let mut p = self.opts.poisson_params();
        p.rtol = rtol;
        let rep = self.mg.solve(comm, rhs, u, &p);
        u.fill_halo(comm);
        *failed |= !rep.converged && rep.rhs_norm != 0.0;
        rep.iterations
    }

    fn correction_rhs(&self, geo: &InterfaceGeometry, q: &[f64]) -> Field {
        let mut rhs = Field::zeros(self.layout.clone());
        let (qs, dq) = geo.per_particle(q);
        geo.crossings
            .add_correction(self.slab.grid.h, &geo.controls, &qs, &dq, &mut rhs);
        rhs
    }

    /// Discrete net charge of each particle, `Σ_P h² C_P(q)` over the irregular cells of
    /// particle k: by the discrete Gauss law of the 5-point operator it is the net current
    /// `∮ ∂_n φ ds` through any grid contour enclosing particle k alone. Summed per column in
    /// global column order, so it does not depend on the decomposition.
    fn discrete_charge(
        &self,
        comm: &Comm,
        geo: &InterfaceGeometry,
        qs: &[Vec<f64>],
        dq: &[Vec<f64>],
    ) -> Vec<f64> {
        let np = geo.controls.len();
        if np == 0 {
            // No particles, no charges (and no tuples to sum: every rank agrees on `np`).
            return Vec::new();
        }
        let own = self.layout.owned_x();
        let mut parts = vec![0.0; own.len() * np];
        for c in &geo.crossings.list {
            let jd = c.jump_data(&geo.controls[c.particle], &qs[c.particle], &dq[c.particle]);
            parts[(c.cell.0 as usize - own.start) * np + c.particle] += c.sign * jd.jump(c.d);
        }
        comm.ordered_sums(&parts, np)
    }

    /// Interface residual `R(q, u)` at every control point, replicated on every rank.
    fn interface_residual(
        &self,
        comm: &Comm,
        geo: &InterfaceGeometry,
        particles: &[Particle],
        q: &[f64],
        u: &Field,
    ) -> Vec<f64> {
        let (qs, dq) = geo.per_particle(q);
        let sf = self.fluid_conductivity;
        let mut ids = Vec::with_capacity(geo.fits.len());
        let mut vals = Vec::with_capacity(geo.fits.len());
        for f in &geo.fits {
            let (k, m) = (f.particle, f.index);
            let jd = geo.controls[k].at_control(m, &qs[k], &dq[k]);
            let g = f.fit.eval(u, jd.q, jd.dq_ds);
            let gn = g[1] * jd.normal[0] + g[2] * jd.normal[1];
            let sk = particles[k].conductivity;
            ids.push((geo.offsets[k] + m) as u64);
            vals.push((sf * gn - sk * (gn - jd.q)) / (0.5 * (sf + sk)));
        }
        let ids = comm.all_gather_u64(&ids);
        let vals = comm.all_gather_f64(&vals);
        let mut r = vec![0.0; geo.len()];
        for (i, v) in ids.iter().zip(&vals) {
            r[*i as usize] = *v;
        }
        // Replace the weighted mean of the local conditions by the particle's net charge,
        // zero in the continuum. Without it, at σ_k ≫ σ_f the O(h²) errors in ∮ ∂_n φ⁻ are
        // amplified by σ_k/σ_f into a spurious charge. The discrete charge (rather than the
        // flux of the fitted gradients, used before) makes the net current through any
        // enclosing contour vanish for the grid solution itself: measured, it removed the
        // force error Q E of a residual charge Q (3.2% of the ellipse force at 256²).
        let charge = self.discrete_charge(comm, geo, &qs, &dq);
        let mut out = vec![0.0; geo.len()];
        for (k, c) in geo.controls.iter().enumerate() {
            let range = geo.offsets[k]..geo.offsets[k + 1];
            let (mut wsum, mut rmean) = (0.0, 0.0);
            for (m, i) in range.clone().enumerate() {
                let w = c.markers.markers[m].weight;
                wsum += w;
                rmean += w * r[i];
            }
            let shift = (charge[k] - rmean) / wsum;
            for i in range {
                out[i] = r[i] + shift;
            }
        }
        out
    }

    /// Relative tolerance of an inner Poisson solve: `wanted` if inexact solves are on,
    /// bounded below by `poisson_rtol` and above by 1e-3 (or by `poisson_rtol` itself when a
    /// loose `electric_tolerance` sets it above 1e-3).
    fn inner_tolerance(&self, wanted: f64) -> f64 {
        if self.opts.inexact {
            let tight = self.opts.poisson_rtol;
            wanted.clamp(tight, tight.max(1e-3))
        } else {
            self.opts.poisson_rtol
        }
    }

    /// Solves for the potential with the particles at their current poses; warm-starts
    /// from the previous solve when the control-point counts are unchanged.
    pub fn solve_potential(
        &mut self,
        comm: &Comm,
        particles: &[Particle],
    ) -> Result<PotentialSolution, ElectricError> {
        validate(&self.slab, particles)?;
        let geo = InterfaceGeometry::new(
            &self.slab,
            &self.layout,
            particles,
            self.opts.control_spacing,
        )?;
        let counts: Vec<usize> = geo.controls.iter().map(|c| c.len()).collect();
        let mut poisson_its = 0;
        let mut failed = false;
        // Right-hand side −R(0, φ_b).
        let zero = vec![0.0; geo.len()];
        let rb = self.interface_residual(comm, &geo, particles, &zero, &self.boundary_solution);
        let rhs = Augmented {
            q: rb.iter().map(|v| -v).collect(),
            u: None,
        };
        // Initial guess: the previous q, with its potential under the new geometry.
        let mut x = match self.warm.take() {
            Some((c, q, mut u)) if c == counts => {
                let r = self.correction_rhs(&geo, &q);
                // Its error stays in the final potential: hold it below the outer tolerance.
                let tol = self.inner_tolerance(0.2 * self.opts.rtol);
                poisson_its += self.poisson(comm, &r, &mut u, tol, &mut failed);
                Augmented { q, u: Some(u) }
            }
            _ => Augmented {
                q: vec![0.0; geo.len()],
                u: Some(Field::zeros(self.layout.clone())),
            },
        };
        let params = KrylovParams {
            rtol: self.opts.rtol,
            atol: 0.0,
            max_iters: self.opts.max_iters,
            restart: self.opts.restart,
        };
        let mut inner = 0usize;
        let mut inner_failed = false;
        let rep = {
            let inner = &mut inner;
            let inner_failed = &mut inner_failed;
            let me = &*self;
            let geo = &geo;
            let bnorm = rhs.q.iter().map(|v| v * v).sum::<f64>().sqrt();
            fgmres_inexact(
                &AugmentedSpace,
                |z: &Augmented, w: &mut Augmented| {
                    let u = z.u.as_ref().expect("solution-space vector");
                    w.q = me.interface_residual(comm, geo, particles, &z.q, u);
                    w.u = None;
                },
                |v: &Augmented, z: &mut Augmented, res: f64| {
                    let r = me.correction_rhs(geo, &v.q);
                    let mut u = Field::zeros(me.layout.clone());
                    // Inexact Krylov: step k may leave an error ~ rtol |b| / |r_{k-1}|.
                    let tol = me.inner_tolerance(0.2 * me.opts.rtol * bnorm / res.max(1e-300));
                    *inner += me.poisson(comm, &r, &mut u, tol, inner_failed);
                    z.q = v.q.clone();
                    z.u = Some(u);
                },
                &rhs,
                &mut x,
                &params,
            )
        };
        poisson_its += inner;
        if failed || inner_failed {
            return Err(ElectricError::PoissonNotConverged {
                rtol: self.opts.poisson_rtol,
            });
        }
        if !rep.converged && rep.rhs_norm != 0.0 {
            return Err(ElectricError::NotConverged {
                iterations: rep.iterations,
                residual: rep.residual / rep.rhs_norm,
            });
        }
        let uq = x.u.take().expect("solution-space vector");
        let mut potential = self.boundary_solution.clone();
        for (a, b) in potential.raw_mut().iter_mut().zip(uq.raw()) {
            *a += b;
        }
        potential.fill_halo(comm);
        let q = x.q.clone();
        self.warm = Some((counts, x.q, uq));
        Ok(PotentialSolution {
            geometry: geo,
            potential,
            q,
            iterations: rep.iterations,
            poisson_iterations: poisson_its,
            residual: if rep.rhs_norm > 0.0 {
                rep.residual / rep.rhs_norm
            } else {
                0.0
            },
        })
    }

    /// The Dirichlet value on the boundary face point `x` (electrodes or exact data).
    pub fn boundary_value(&self, electric: &ElectricParams, x: [f64; 2]) -> f64 {
        boundary_value(&self.slab, electric, &self.opts, x)
    }

    /// Owner column of a point (for callers placing evaluation points).
    pub fn owner_column(&self, x: f64) -> usize {
        owner_column(x, self.slab.grid.h, self.slab.grid.nx)
    }
}

fn boundary_value(slab: &SlabGrid, e: &ElectricParams, o: &ElectricOptions, x: [f64; 2]) -> f64 {
    match &o.exact_boundary {
        Some(f) => f(x),
        None => {
            let w = slab.grid.width;
            e.left_potential + (e.right_potential - e.left_potential) * (x[0] / w)
        }
    }
}

/// `b`: Dirichlet faces move `−2 g / h²` to the right-hand side of their boundary cells.
fn boundary_rhs(
    slab: &SlabGrid,
    layout: &Arc<Layout>,
    e: &ElectricParams,
    o: &ElectricOptions,
) -> Field {
    let g = &slab.grid;
    let h = g.h;
    let c = -2.0 / (h * h);
    let mut b = Field::zeros(layout.clone());
    let yd = o.exact_boundary.is_some();
    for i in layout.owned_x() {
        let x = (i as f64 + 0.5) * h;
        for j in 0..g.ny {
            let y = (j as f64 + 0.5) * h;
            let mut v = 0.0;
            if i == 0 {
                v += boundary_value(slab, e, o, [0.0, y]);
            }
            if i + 1 == g.nx {
                v += boundary_value(slab, e, o, [g.width, y]);
            }
            if yd && j == 0 {
                v += boundary_value(slab, e, o, [x, 0.0]);
            }
            if yd && j + 1 == g.ny {
                v += boundary_value(slab, e, o, [x, g.height]);
            }
            b[(i as isize, j as isize)] = c * v;
        }
    }
    b
}

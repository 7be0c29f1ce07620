//! The electric solver object: multigrid hierarchy, electrode solution and warm-start
//! state, reused across particle moves.

use super::geometry::{owner_column, InterfaceGeometry};
use super::resolution::{validate_materials, validate_resolution};
use super::schur::{Augmented, AugmentedSpace};
use super::{ElectricError, ElectricOptions};
use crate::grid::SlabGrid;
use crate::physics::{admittivity, check_conductivity, ElectricParams, FluidParams, Particle};
use crate::solvers::krylov::{fgmres_inexact, KrylovParams, KrylovReport};
use crate::solvers::multigrid::{Multigrid, YBoundary};
use decomposition::{Comm, Field, Layout, Stagger};
use num_complex::Complex64;
use std::cell::Cell;
use std::collections::BTreeMap;
use std::sync::Arc;

/// Ghost columns of the potential: the widest fit stencil reaches 4 columns.
pub const GHOST: usize = 5;

/// Keys of the charge parts in the per-particle sums: above every control-point index.
const COLUMN_KEYS: u64 = 1 << 32;

/// `(q_k, dq_k/dt)` per particle where this rank reads them ([`super::jumps::JumpLayout::expand`]).
type Expanded = (Vec<Vec<f64>>, Vec<Vec<f64>>);

/// A view of the warm-start state for a checkpoint ([`ElectricSolver::warm_state`]).
pub struct WarmState<'a> {
    /// Control points per particle.
    pub counts: &'a [usize],
    /// Global indices (ascending) and jumps of this rank's control points: `parts` numbers
    /// per control point (1 in DC; Re and Im in AC).
    pub ids: &'a [u64],
    pub q: &'a [f64],
    pub parts: usize,
    /// This rank's slab of the particle-induced potential, one field per part.
    pub potentials: &'a [Field],
}

/// What the next solve starts from: control-point counts per particle, the jumps this rank
/// holds (by global index, `u.len()` numbers each) and this rank's slab of the potential
/// `φ_q` they induce (per part).
struct Warm {
    counts: Vec<usize>,
    ids: Vec<u64>,
    q: Vec<f64>,
    u: Vec<Field>,
}

impl Warm {
    /// The jumps moved to the owners of their control points under `geo` (particles move
    /// between solves), in the order of this rank's control points (part after part), with
    /// the potentials; `None` on every rank if some control point found no jump. Only a rank
    /// reading a particle can name the owners of its control points: a jump of a particle
    /// this rank does not read (a restart's block of global indices, or a particle that
    /// moved away) goes first to the particle's owner (replicated), which reads it, and from
    /// there to its control point's owner. The values travel unchanged. Collective.
    fn moved_to(self, comm: &Comm, geo: &InterfaceGeometry) -> Option<(Vec<f64>, Vec<Field>)> {
        let parts = self.u.len();
        let mut relay = false;
        let dest: Vec<usize> = self
            .ids
            .iter()
            .map(|&id| {
                let id = id as usize;
                geo.control_owner(id).unwrap_or_else(|| {
                    relay = true;
                    geo.owners[geo.particle_of(id)]
                })
            })
            .collect();
        let (mut ids, mut vals) = comm.send_to(&self.ids, &self.q, parts, &dest);
        if comm.any(relay) {
            let dest: Vec<usize> = ids
                .iter()
                .map(|&id| {
                    geo.control_owner(id as usize)
                        .expect("a particle's owner reads it")
                })
                .collect();
            (ids, vals) = comm.send_to(&ids, &vals, parts, &dest);
        }
        let owned: Vec<u64> = geo
            .jumps
            .owned()
            .iter()
            .map(|&(k, m)| (geo.offsets[k] + m) as u64)
            .collect();
        let n = owned.len();
        let mut q = vec![f64::NAN; parts * n];
        let mut placed = 0;
        for (id, v) in ids.iter().zip(vals.chunks_exact(parts)) {
            if let Ok(i) = owned.binary_search(id) {
                for (p, &vp) in v.iter().enumerate() {
                    q[p * n + i] = vp;
                }
                placed += 1;
            }
        }
        let complete = placed == owned.len() && ids.len() == owned.len();
        (!comm.any(!complete)).then_some((q, self.u))
    }
}

/// The imaginary part of an AC solve: `Im φ̂` (no boundary data: the electrode amplitudes are
/// real) and its jumps, laid out as the real part's.
pub struct ImaginaryPart {
    pub potential: Field,
    pub q: Vec<f64>,
    pub q_near: Vec<Vec<f64>>,
    pub dq_near: Vec<Vec<f64>>,
}

/// The converged augmented solve. In AC, `potential`, `q`, `q_near` and `dq_near` are the
/// real part of the complex amplitude and `imaginary` holds its imaginary part.
pub struct PotentialSolution {
    pub geometry: InterfaceGeometry,
    /// Potential φ (halo filled).
    pub potential: Field,
    /// The jump `q` at this rank's control points (in the order of its fits).
    pub q: Vec<f64>,
    /// `(q_k, dq_k/dt)` per particle where this rank reads them
    /// ([`super::jumps::JumpLayout::expand`]).
    pub q_near: Vec<Vec<f64>>,
    pub dq_near: Vec<Vec<f64>>,
    pub iterations: usize,
    pub poisson_iterations: usize,
    /// Relative residual of the interface system.
    pub residual: f64,
    /// Bytes this rank sent for the distributed jumps (not the Poisson solves nor the dot
    /// products).
    pub interface_traffic: InterfaceTraffic,
    pub imaginary: Option<ImaginaryPart>,
}

/// Bytes one rank sent for the distributed jumps `q` in one solve, and how often.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct InterfaceTraffic {
    /// Interface residuals `R(q, u)`: ghost jumps and the per-particle sums.
    pub residual_bytes: u64,
    pub residuals: u64,
    /// Jumps read for a correction right-hand side or the outputs: ghost jumps only.
    pub expand_bytes: u64,
    pub expansions: u64,
}

pub struct ElectricSolver {
    pub slab: SlabGrid,
    pub layout: Arc<Layout>,
    mg: Multigrid,
    pub fluid_conductivity: f64,
    /// The fluid's relative permittivity ε_r (for its admittivity in AC).
    fluid_permittivity: f64,
    /// Angular frequency ω (rad/s; 0 in DC) and the fluid's admittivity σ_f + iωε_f.
    omega: f64,
    fluid_admittivity: Complex64,
    pub opts: ElectricOptions,
    /// Potential of the electrodes (or exact boundary data) alone.
    boundary_solution: Field,
    /// That of `exact_boundary_im` (verification only; otherwise `Im φ̂` has no boundary data).
    boundary_solution_im: Option<Field>,
    /// Warm-start state of the last solve.
    warm: Option<Warm>,
    pub boundary_poisson_iterations: usize,
    /// Bytes sent for the jumps in the current solve.
    traffic: Cell<InterfaceTraffic>,
}

impl ElectricSolver {
    pub fn new(
        slab: &SlabGrid,
        comm: &Comm,
        electric: &ElectricParams,
        fluid: &FluidParams,
        opts: ElectricOptions,
    ) -> Result<Self, ElectricError> {
        let eps = fluid.relative_permittivity;
        if !(eps > 0.0 && eps.is_finite()) {
            return Err(ElectricError::Input(format!(
                "fluid relative permittivity must be positive and finite, got {eps}"
            )));
        }
        if let Err(e) = check_conductivity(fluid.conductivity) {
            return Err(ElectricError::Input(format!("fluid conductivity {e}")));
        }
        if !(electric.left_potential.is_finite() && electric.right_potential.is_finite()) {
            return Err(ElectricError::Input(
                "electrode potentials must be finite".into(),
            ));
        }
        let f = electric.frequency;
        if !(f >= 0.0 && f.is_finite() && electric.angular_frequency().is_finite()) {
            return Err(ElectricError::Input(format!(
                "frequency must be non-negative and finite, got {f} Hz"
            )));
        }
        if opts.exact_boundary_im.is_some() && !(opts.exact_boundary.is_some() && f > 0.0) {
            return Err(ElectricError::Input(
                "exact_boundary_im needs exact_boundary and an AC field".into(),
            ));
        }
        let layout = slab.layout(Stagger::Cell, GHOST, false)?;
        let y_bc = if opts.exact_boundary.is_some() {
            YBoundary::Dirichlet
        } else {
            YBoundary::Neumann
        };
        let mg = Multigrid::new(layout.clone(), slab.grid.h, y_bc)?;
        let yd = opts.exact_boundary.is_some();
        let harmonic = |value: &dyn Fn([f64; 2]) -> f64| {
            let b = boundary_rhs(slab, &layout, yd, value);
            let mut ub = Field::zeros(layout.clone());
            let rep = mg.solve(comm, &b, &mut ub, &opts.poisson_params());
            // `!= 0`, not `> 0`: a NaN norm (non-finite data) is a failure too.
            if !rep.converged && rep.rhs_norm != 0.0 {
                return Err(ElectricError::PoissonNotConverged {
                    rtol: opts.poisson_rtol,
                });
            }
            ub.fill_halo(comm);
            Ok((ub, rep.iterations))
        };
        let (ub, mut boundary_its) = harmonic(&|x| boundary_value(slab, electric, &opts, x))?;
        let boundary_solution_im = match &opts.exact_boundary_im {
            Some(g) => {
                let (u, its) = harmonic(&|x| g(x))?;
                boundary_its += its;
                Some(u)
            }
            None => None,
        };
        Ok(Self {
            slab: slab.clone(),
            layout,
            mg,
            fluid_conductivity: fluid.conductivity,
            fluid_permittivity: fluid.relative_permittivity,
            omega: electric.angular_frequency(),
            fluid_admittivity: admittivity(
                fluid.conductivity,
                fluid.relative_permittivity,
                electric.angular_frequency(),
            ),
            opts,
            boundary_solution: ub,
            boundary_solution_im,
            warm: None,
            boundary_poisson_iterations: boundary_its,
            traffic: Cell::new(InterfaceTraffic::default()),
        })
    }

    /// Forgets the warm-start state.
    pub fn reset(&mut self) {
        self.warm = None;
    }

    /// The warm-start state, for checkpoints: control-point counts per particle, the global
    /// indices and jumps `q` of this rank's control points, and this rank's slab of the
    /// particle-induced potential `φ_q`. `None` before the first solve.
    pub fn warm_state(&self) -> Option<WarmState<'_>> {
        self.warm.as_ref().map(|w| WarmState {
            counts: &w.counts,
            ids: &w.ids,
            q: &w.q,
            parts: w.u.len(),
            potentials: &w.u,
        })
    }

    /// Parts of the potential this solver solves for: 1 in DC, 2 (Re, Im) in AC.
    pub fn parts(&self) -> usize {
        if self.is_ac() {
            2
        } else {
            1
        }
    }

    /// True when the field is AC (ω > 0).
    pub fn is_ac(&self) -> bool {
        self.omega > 0.0
    }

    /// Drives the same electrodes at another frequency (Hz), keeping the multigrid
    /// hierarchy, the electrodes' solution (both independent of ω) and the warm start, which
    /// a frequency sweep then carries from one frequency to the next.
    pub fn set_frequency(&mut self, frequency: f64) -> Result<(), ElectricError> {
        let omega = std::f64::consts::TAU * frequency;
        if !(frequency >= 0.0 && omega.is_finite()) {
            return Err(ElectricError::Input(format!(
                "frequency must be non-negative and finite, got {frequency} Hz"
            )));
        }
        self.omega = omega;
        self.fluid_admittivity =
            admittivity(self.fluid_conductivity, self.fluid_permittivity, omega);
        Ok(())
    }

    /// Restores a state from [`ElectricSolver::warm_state`]: the counts, the jumps of all
    /// control points by global index ([`ElectricSolver::parts`] numbers each), and one
    /// potential per part in this solver's layout with its owned points set (the halo is
    /// filled here), so that a restarted run repeats the next solve bit for bit. This rank
    /// keeps one block of the jumps; the next solve sends each to its control point's owner.
    /// Collective.
    pub fn restore_warm_state(
        &mut self,
        comm: &Comm,
        counts: Vec<usize>,
        q: Vec<f64>,
        mut potentials: Vec<Field>,
    ) -> Result<(), ElectricError> {
        let parts = self.parts();
        let controls = counts.iter().sum::<usize>();
        if potentials.len() != parts
            || potentials.iter().any(|u| u.layout() != &self.layout)
            || q.len() != parts * controls
        {
            return Err(ElectricError::Input(format!(
                "warm state: expected {parts} potentials in the solver's layout and {} jumps, \
                 got {} potentials and {} jumps",
                parts * controls,
                potentials.len(),
                q.len()
            )));
        }
        for u in &mut potentials {
            u.fill_halo(comm);
        }
        let (r, p, n) = (comm.rank(), comm.size(), controls);
        let block = r * n / p..(r + 1) * n / p;
        self.warm = Some(Warm {
            counts,
            ids: block.clone().map(|i| i as u64).collect(),
            q: q[parts * block.start..parts * block.end].to_vec(),
            u: potentials,
        });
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

    /// Counts the bytes `f` sends as a jump expansion's traffic.
    fn counted<T>(&self, comm: &Comm, f: impl FnOnce() -> T) -> T {
        let before = comm.times().bytes_sent;
        let out = f();
        self.count(false, comm.times().bytes_sent - before);
        out
    }

    fn count(&self, residual: bool, sent: u64) {
        let mut t = self.traffic.get();
        if residual {
            t.residual_bytes += sent;
            t.residuals += 1;
        } else {
            t.expand_bytes += sent;
            t.expansions += 1;
        }
        self.traffic.set(t);
    }

    fn correction_rhs(&self, comm: &Comm, geo: &InterfaceGeometry, q: &[f64]) -> Field {
        let mut rhs = Field::zeros(self.layout.clone());
        let (qs, dq) = self.counted(comm, || geo.jumps.expand(comm, geo.controls(), q));
        geo.crossings
            .add_correction(self.slab.grid.h, geo.controls(), &qs, &dq, &mut rhs);
        rhs
    }

    /// Discrete net charge of each particle, `Σ_P h² C_P(q)` over the irregular cells of
    /// particle k: by the discrete Gauss law of the 5-point operator it is the net current
    /// `∮ ∂_n φ ds` through any grid contour enclosing particle k alone. This rank's parts,
    /// one per owned column and particle crossing it, `((column, particle), part)` in column
    /// order, one number per part of the potential (`expanded`); the particle's owner adds
    /// them in global column order, so the charge does not depend on the decomposition.
    fn charge_parts(
        &self,
        geo: &InterfaceGeometry,
        expanded: &[Expanded],
    ) -> BTreeMap<(usize, usize), [f64; 2]> {
        let mut parts = BTreeMap::new();
        for c in &geo.crossings.list {
            let k = c.particle;
            let sum = parts.entry((c.cell.0 as usize, k)).or_insert([0.0; 2]);
            for (p, (qs, dq)) in expanded.iter().enumerate() {
                let jd = c.jump_data(geo.control(k), &qs[k], &dq[k]);
                sum[p] += c.sign * jd.jump(c.d);
            }
        }
        parts
    }

    /// The flux condition at one control point of particle `k`, scaled to the second-kind
    /// form: `(σ_f ∂_n φ⁺ − σ_k (∂_n φ⁺ − q))/((σ_f + σ_k)/2)`, from `∂_n φ⁺` (`gn`) and `q`
    /// per part. In AC the conductivities are the admittivities `σ + iωε` and part 0, 1 are
    /// Re and Im.
    fn condition(&self, particle: &Particle, gn: [f64; 2], q: [f64; 2]) -> [f64; 2] {
        if self.is_ac() {
            let sf = self.fluid_admittivity;
            let sk = admittivity(
                particle.conductivity,
                particle.relative_permittivity,
                self.omega,
            );
            let (gn, q) = (Complex64::new(gn[0], gn[1]), Complex64::new(q[0], q[1]));
            let r = (sf * gn - sk * (gn - q)) / (0.5 * (sf + sk));
            [r.re, r.im]
        } else {
            let (sf, sk) = (self.fluid_conductivity, particle.conductivity);
            [(sf * gn[0] - sk * (gn[0] - q[0])) / (0.5 * (sf + sk)), 0.0]
        }
    }

    /// Interface residual `R(q, u)` at this rank's control points, part after part (`q`
    /// likewise; one `u` per part).
    fn interface_residual(
        &self,
        comm: &Comm,
        geo: &InterfaceGeometry,
        particles: &[Particle],
        q: &[f64],
        u: &[&Field],
    ) -> Vec<f64> {
        let before = comm.times().bytes_sent;
        let parts = u.len();
        let n = geo.fits.len();
        let expanded: Vec<Expanded> = (0..parts)
            .map(|p| {
                geo.jumps
                    .expand(comm, geo.controls(), &q[p * n..(p + 1) * n])
            })
            .collect();
        let mut r = vec![0.0; parts * n];
        // Per particle and part, three sums formed on its owner: Σ w R_m in control order,
        // Σ w, and the net charge in column order (control keys sort before column keys;
        // the +0.0 each item adds to the other sums changes no bit).
        let (mut keys, mut bins, mut vals) = (vec![], vec![], vec![]);
        for (i, f) in geo.fits.iter().enumerate() {
            let (k, m) = (f.particle, f.index);
            let (mut gn, mut qm) = ([0.0; 2], [0.0; 2]);
            for (p, (qs, dq)) in expanded.iter().enumerate() {
                let jd = geo.control(k).at_control(m, &qs[k], &dq[k]);
                let g = f.fit.eval(u[p], jd.q, jd.dq_ds);
                gn[p] = g[1] * jd.normal[0] + g[2] * jd.normal[1];
                qm[p] = jd.q;
            }
            let rm = self.condition(&particles[k], gn, qm);
            let w = geo.control(k).markers.markers[m].weight;
            keys.push(m as u64);
            bins.push(k);
            for p in 0..parts {
                r[p * n + i] = rm[p];
                vals.extend([w * rm[p], w, 0.0]);
            }
        }
        for ((col, k), part) in self.charge_parts(geo, &expanded) {
            keys.push(COLUMN_KEYS + col as u64);
            bins.push(k);
            for c in &part[..parts] {
                vals.extend([0.0, 0.0, *c]);
            }
        }
        let width = 3 * parts;
        let sums = comm.owner_sums(&keys, &bins, &vals, width, &geo.owners);
        // Replace the weighted mean of the local conditions by the particle's net charge,
        // zero in the continuum (in AC, zero net complex current). Without it, at σ_k ≫ σ_f
        // the O(h²) errors in ∮ ∂_n φ⁻ are amplified by σ_k/σ_f into a spurious charge. The
        // discrete charge (rather than the flux of the fitted gradients, used before) makes
        // the net current through any enclosing contour vanish for the grid solution itself:
        // measured, it removed the force error Q E of a residual charge Q (3.2% of the
        // ellipse force at 256²).
        for p in 0..parts {
            for (f, rm) in geo.fits.iter().zip(&mut r[p * n..(p + 1) * n]) {
                let s = &sums[width * f.particle + 3 * p..width * f.particle + 3 * p + 3];
                *rm += (s[2] - s[0]) / s[1];
            }
        }
        self.count(true, comm.times().bytes_sent - before);
        r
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
    /// from the previous solve when the control-point counts are unchanged. In AC the
    /// unknowns are the complex jumps `q̂` as two real parts: the grid operator is real, so
    /// each GMRES step solves one Poisson problem per part, and the admittivities mix the
    /// parts only in the interface condition ([`ElectricSolver::condition`]).
    pub fn solve_potential(
        &mut self,
        comm: &Comm,
        particles: &[Particle],
    ) -> Result<PotentialSolution, ElectricError> {
        validate_materials(particles, self.is_ac())?;
        validate_resolution(&self.slab, particles)?;
        let geo = InterfaceGeometry::new(
            comm,
            &self.slab,
            &self.layout,
            particles,
            self.opts.control_spacing,
        )?;
        let parts = self.parts();
        let n = geo.jumps.len();
        let counts = geo.counts();
        self.traffic.set(InterfaceTraffic::default());
        let mut poisson_its = 0;
        let mut failed = false;
        // Right-hand side −R(0, φ_b); the electrodes' potential is real (its imaginary part
        // is zero unless `exact_boundary_im` gives one).
        let zero = vec![0.0; parts * n];
        // A zero imaginary boundary field only where one is needed (no whole field in DC).
        let zero_field = (parts == 2 && self.boundary_solution_im.is_none())
            .then(|| Field::zeros(self.layout.clone()));
        let mut boundary = vec![&self.boundary_solution];
        if parts == 2 {
            boundary.push(
                self.boundary_solution_im
                    .as_ref()
                    .or(zero_field.as_ref())
                    .expect("an imaginary boundary field"),
            );
        }
        let rb = self.interface_residual(comm, &geo, particles, &zero, &boundary);
        let rhs = Augmented {
            q: rb.iter().map(|v| -v).collect(),
            u: Vec::new(),
        };
        // Initial guess: the previous q, with its potential under the new geometry.
        let warm = self
            .warm
            .take()
            .filter(|w| w.counts == counts && w.u.len() == parts)
            .and_then(|w| w.moved_to(comm, &geo));
        let mut x = match warm {
            Some((q, mut u)) => {
                // Its error stays in the final potential: hold it below the outer tolerance.
                let tol = self.inner_tolerance(0.2 * self.opts.rtol);
                for (p, u) in u.iter_mut().enumerate() {
                    let r = self.correction_rhs(comm, &geo, &q[p * n..(p + 1) * n]);
                    poisson_its += self.poisson(comm, &r, u, tol, &mut failed);
                }
                Augmented { q, u }
            }
            None => Augmented {
                q: vec![0.0; parts * n],
                u: vec![Field::zeros(self.layout.clone()); parts],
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
            let bnorm = comm.exact_dot(&rhs.q, &rhs.q).sqrt();
            fgmres_inexact(
                &AugmentedSpace { comm },
                |z: &Augmented, w: &mut Augmented| {
                    assert_eq!(z.u.len(), parts, "solution-space vector");
                    let u: Vec<&Field> = z.u.iter().collect();
                    w.q = me.interface_residual(comm, geo, particles, &z.q, &u);
                    w.u = Vec::new();
                },
                |v: &Augmented, z: &mut Augmented, res: f64| {
                    // Inexact Krylov: step k may leave an error ~ rtol |b| / |r_{k-1}|.
                    let tol = me.inner_tolerance(0.2 * me.opts.rtol * bnorm / res.max(1e-300));
                    z.u = (0..parts)
                        .map(|p| {
                            let r = me.correction_rhs(comm, geo, &v.q[p * n..(p + 1) * n]);
                            let mut u = Field::zeros(me.layout.clone());
                            *inner += me.poisson(comm, &r, &mut u, tol, inner_failed);
                            u
                        })
                        .collect();
                    z.q = v.q.clone();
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
        let uq = std::mem::take(&mut x.u);
        let mut potential = self.boundary_solution.clone();
        for (a, b) in potential.raw_mut().iter_mut().zip(uq[0].raw()) {
            *a += b;
        }
        potential.fill_halo(comm);
        let q = x.q[..n].to_vec();
        let (q_near, dq_near) = self.counted(comm, || geo.jumps.expand(comm, geo.controls(), &q));
        let imaginary = (parts == 2).then(|| {
            let mut potential = uq[1].clone();
            if let Some(ub) = &self.boundary_solution_im {
                for (a, b) in potential.raw_mut().iter_mut().zip(ub.raw()) {
                    *a += b;
                }
            }
            potential.fill_halo(comm);
            let q = x.q[n..].to_vec();
            let (q_near, dq_near) =
                self.counted(comm, || geo.jumps.expand(comm, geo.controls(), &q));
            ImaginaryPart {
                potential,
                q,
                q_near,
                dq_near,
            }
        });
        // The warm state holds each control point's parts together, as checkpoints store them.
        let mut q_warm = vec![0.0; parts * n];
        for p in 0..parts {
            for i in 0..n {
                q_warm[parts * i + p] = x.q[p * n + i];
            }
        }
        self.warm = Some(Warm {
            counts,
            ids: geo
                .jumps
                .owned()
                .iter()
                .map(|&(k, m)| (geo.offsets[k] + m) as u64)
                .collect(),
            q: q_warm,
            u: uq,
        });
        Ok(PotentialSolution {
            geometry: geo,
            potential,
            q,
            q_near,
            dq_near,
            iterations: rep.iterations,
            poisson_iterations: poisson_its,
            interface_traffic: self.traffic.get(),
            residual: if rep.rhs_norm > 0.0 {
                rep.residual / rep.rhs_norm
            } else {
                0.0
            },
            imaginary,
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

/// `b`: Dirichlet faces move `−2 g / h²` to the right-hand side of their boundary cells, `g`
/// the `value` at the face centre (on the y faces too when `yd`).
fn boundary_rhs(
    slab: &SlabGrid,
    layout: &Arc<Layout>,
    yd: bool,
    value: &dyn Fn([f64; 2]) -> f64,
) -> Field {
    let g = &slab.grid;
    let h = g.h;
    let c = -2.0 / (h * h);
    let mut b = Field::zeros(layout.clone());
    for i in layout.owned_x() {
        let x = (i as f64 + 0.5) * h;
        for j in 0..g.ny {
            let y = (j as f64 + 0.5) * h;
            let mut v = 0.0;
            if i == 0 {
                v += value([0.0, y]);
            }
            if i + 1 == g.nx {
                v += value([g.width, y]);
            }
            if yd && j == 0 {
                v += value([x, 0.0]);
            }
            if yd && j + 1 == g.ny {
                v += value([x, g.height]);
            }
            b[(i as isize, j as isize)] = c * v;
        }
    }
    b
}

//! Steady Stokes on the MAC grid: FGMRES on the symmetric saddle-point system (see [`mac`])
//! with the projection preconditioner of Griffith (J. Comput. Phys. 228, 2009) and Cai,
//! Nonaka, Bell, Griffith & Donev (SIAM J. Sci. Comput. 36, 2014), in its steady form:
//!
//! ```text
//!   ũ = (−Δ)⁻¹ r_u            one line-multigrid V-cycle per component
//!   d = r_p + D ũ
//!   φ = (D G)⁻¹ d             one V-cycle on the Neumann pressure Laplacian
//!   u = ũ − G φ,  p = −d       (p = −μ L_p φ with μ = 1)
//! ```
//!
//! With the shift `c` of a Navier–Stokes step, `(c − Δ)u + ∇p`, the velocity cycles include
//! `c` and the pressure is `p = −d + c φ` (Cahouet & Chabard, Int. J. Numer. Meth. Fluids 8,
//! 1988): 5 iterations at c = 10, as few as the steady case (`tests/hydro_stokes.rs`).
//!
//! Everything is in grid units (`h = 1`, `μ = 1`): pass a physical body force `f` (N/m³) as
//! `f h²/μ`; the velocity is then in m/s and `p μ/h` in Pa (see [`StokesSolver::solve`]).
//! `NetFlux::Zero` adds the exact discrete plane-Poiseuille solution (a uniform pressure
//! gradient) that cancels the mean x-flux. Dot products go through
//! [`Comm::ordered_sum`], so iterates are bitwise the same on any rank count.

pub mod advection;
pub mod fourier;
pub mod line_mg;
pub mod mac;

use crate::grid::SlabGrid;
use crate::solvers::krylov::{fgmres, KrylovParams, KrylovReport, Space};
use decomposition::{Comm, DecompositionError, Field, Layout, Stagger};
use fourier::FourierStokes;
use line_mg::{ColumnBc, LineMultigrid};
use std::sync::Arc;

/// Mean flow along the periodic channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NetFlux {
    /// No mean pressure gradient: net particle forces pump fluid.
    Free,
    /// A uniform pressure gradient holds the net flux at zero (Faxén's setting).
    Zero,
}

/// Ghost width of the MAC fields: the 4-point delta kernel's reach.
pub const GHOST: usize = 2;

/// Velocity and pressure on the MAC grid.
#[derive(Debug, Clone)]
pub struct StokesVec {
    pub u: Field,
    pub v: Field,
    pub p: Field,
}

/// [`Space`] of [`StokesVec`]: per-column partial sums added in global column order.
pub struct StokesSpace<'a> {
    pub comm: &'a Comm,
}

impl Space<StokesVec> for StokesSpace<'_> {
    fn dot(&self, a: &StokesVec, b: &StokesVec) -> f64 {
        let mut parts = Vec::new();
        for (fa, fb) in [(&a.u, &b.u), (&a.v, &b.v), (&a.p, &b.p)] {
            let (g, ny) = (fa.layout().ghost, fa.ny());
            let cols: Vec<f64> = fa
                .owned_x()
                .map(|i| {
                    let (x, y) = (
                        &fa.column(i as isize)[g..g + ny],
                        &fb.column(i as isize)[g..g + ny],
                    );
                    x.iter().zip(y).fold(0.0, |s, (p, q)| s + p * q)
                })
                .collect();
            parts.push(cols);
        }
        let per_col: Vec<f64> = (0..parts[0].len())
            .map(|k| parts[0][k] + parts[1][k] + parts[2][k])
            .collect();
        self.comm.ordered_sum(&per_col)
    }
    fn axpy(&self, alpha: f64, x: &StokesVec, y: &mut StokesVec) {
        for (fy, fx) in [(&mut y.u, &x.u), (&mut y.v, &x.v), (&mut y.p, &x.p)] {
            fy.raw_mut()
                .iter_mut()
                .zip(fx.raw())
                .for_each(|(a, b)| *a += alpha * b);
        }
    }
    fn scale(&self, alpha: f64, x: &mut StokesVec) {
        for f in [&mut x.u, &mut x.v, &mut x.p] {
            f.raw_mut().iter_mut().for_each(|a| *a *= alpha);
        }
    }
    fn zeros_like(&self, like: &StokesVec) -> StokesVec {
        StokesVec {
            u: Field::zeros(like.u.layout().clone()),
            v: Field::zeros(like.v.layout().clone()),
            p: Field::zeros(like.p.layout().clone()),
        }
    }
}

/// Outcome of one Stokes solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StokesReport {
    pub krylov: KrylovReport,
    /// Uniform body force (grid units) standing in for the mean pressure gradient that holds
    /// the x-flux at zero (`NetFlux::Zero`); 0 otherwise.
    pub mean_body_force: f64,
}

/// How [`StokesSolver::solve`] solves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StokesMethod {
    /// Exact: Fourier in x, a block LDLᵀ solve per wavenumber ([`fourier`]). One solve costs a few
    /// transforms and all-to-alls.
    Fourier,
    /// FGMRES with the projection preconditioner on line multigrid, to `params.rtol`.
    Multigrid,
}

/// A reusable Stokes solver on one slab grid.
#[derive(Debug)]
pub struct StokesSolver {
    pub method: StokesMethod,
    fourier: FourierStokes,
    /// The line multigrids of u, v and p that precondition `StokesMethod::Multigrid`, built
    /// at its first solve: the default Fourier solve never uses them (three hierarchies of
    /// fields, a few fields' worth of memory per rank).
    multigrid: Option<Box<LineMultigrids>>,
    poiseuille: Vec<f64>,
    /// `c` of `(c − Δ) u + ∇p = f`: 0 for steady Stokes, `ρh²/(μΔt)` times the implicit
    /// time-derivative weight in a Navier–Stokes step.
    shift: f64,
    pub net_flux: NetFlux,
    pub params: KrylovParams,
    /// Layouts of u, v and p (a zero state is made from them when asked for).
    layouts: [Arc<Layout>; 3],
}

/// The projection preconditioner's line multigrids (velocity ones with the shift).
#[derive(Debug)]
struct LineMultigrids {
    u: LineMultigrid,
    v: LineMultigrid,
    p: LineMultigrid,
}

impl LineMultigrids {
    fn new(layouts: &[Arc<Layout>; 3], shift: f64) -> Self {
        let [lu, lv, lp] = layouts.clone();
        Self {
            u: LineMultigrid::new(lu, ColumnBc::DirichletHalf, shift),
            v: LineMultigrid::new(lv, ColumnBc::DirichletNode, shift),
            p: LineMultigrid::new(lp, ColumnBc::Neumann, 0.0),
        }
    }
}

impl StokesSolver {
    pub fn new(slab: &SlabGrid, net_flux: NetFlux) -> Result<Self, DecompositionError> {
        let lu = slab.layout(Stagger::FaceX, GHOST, true)?;
        let lv = slab.layout(Stagger::FaceY, GHOST, true)?;
        let lp = slab.layout(Stagger::Cell, GHOST, true)?;
        let cols = (0..lu.ranks()).map(|r| lu.owned_x_of(r)).collect();
        // Every nonzero wavenumber's MAC system is nonsingular (inf-sup stable, no pressure
        // constant); a zero pivot would be a bug, not bad input.
        let fourier = FourierStokes::new(slab.grid.nx, slab.grid.ny, slab.rank, cols)
            .expect("the MAC Stokes system of a nonzero wavenumber is nonsingular");
        Ok(Self {
            method: StokesMethod::Fourier,
            fourier,
            multigrid: None,
            poiseuille: mac::poiseuille_profile(slab.grid.ny),
            shift: 0.0,
            net_flux,
            params: KrylovParams {
                rtol: 1e-10,
                atol: 0.0,
                max_iters: 200,
                restart: 60,
            },
            layouts: [lu, lv, lp],
        })
    }

    /// The shift `c` of the operator.
    pub fn shift(&self) -> f64 {
        self.shift
    }

    /// Makes the operator `(c − Δ) u + ∇p` (`c ≥ 0`, finite): refactorises the Fourier
    /// systems, rebuilds the velocity line multigrids with `c` if the multigrid method has
    /// built them, and rebuilds the net-flux profile. Nothing happens when `c` is the
    /// current shift.
    pub fn set_shift(&mut self, c: f64) {
        assert!(
            c >= 0.0 && c.is_finite(),
            "Stokes shift must be finite and non-negative, got {c}"
        );
        if c == self.shift {
            return;
        }
        self.fourier = self
            .fourier
            .reshifted(c)
            .expect("a shifted MAC Stokes system is nonsingular");
        if let Some(mg) = self.multigrid.as_mut() {
            let [lu, lv, _] = self.layouts.clone();
            mg.u = LineMultigrid::new(lu, ColumnBc::DirichletHalf, c);
            mg.v = LineMultigrid::new(lv, ColumnBc::DirichletNode, c);
        }
        self.poiseuille = mac::shifted_poiseuille_profile(self.layouts[0].ny, c);
        self.shift = c;
    }

    /// A zero state shaped for this solver.
    pub fn zeros(&self) -> StokesVec {
        let [lu, lv, lp] = self.layouts.clone();
        StokesVec {
            u: Field::zeros(lu),
            v: Field::zeros(lv),
            p: Field::zeros(lp),
        }
    }

    /// `y = A x` for the saddle-point operator.
    pub fn apply(&self, comm: &Comm, x: &StokesVec, y: &mut StokesVec) {
        apply_operator(comm, self.shift, x, y);
    }

    /// Solves `(c − Δ)u + ∇p = f`, `−∇·u = 0` in grid units (`c` = [`Self::shift`]); `x` holds the warm start and gets
    /// the solution (pressure with zero mean). For a physical force density `f` (N/m³) pass
    /// `f h²/μ`: then `u` is in m/s and `p μ/h` is in Pa.
    pub fn solve(
        &mut self,
        comm: &Comm,
        fu: &Field,
        fv: &Field,
        x: &mut StokesVec,
    ) -> StokesReport {
        self.solve_with_source(comm, fu, fv, None, x)
    }

    /// The same with a mass source in the continuity rows, `−D u = g` (cells, grid units; the
    /// walls admit only sources of zero total, so the mean of `g` is removed).
    pub fn solve_with_source(
        &mut self,
        comm: &Comm,
        fu: &Field,
        fv: &Field,
        g: Option<&Field>,
        x: &mut StokesVec,
    ) -> StokesReport {
        let krylov = match self.method {
            StokesMethod::Fourier => {
                self.fourier.solve_with_source(comm, fu, fv, g, x);
                // One exact solve; its residual is rounding (not computed here, see tests).
                KrylovReport {
                    iterations: 1,
                    residual: f64::NAN,
                    rhs_norm: f64::NAN,
                    converged: true,
                }
            }
            StokesMethod::Multigrid => {
                let mut b = self.zeros();
                b.u.raw_mut().copy_from_slice(fu.raw());
                b.v.raw_mut().copy_from_slice(fv.raw());
                if let Some(g) = g {
                    b.p.raw_mut().copy_from_slice(g.raw());
                    let gm = mac::mean(comm, &b.p);
                    b.p.raw_mut().iter_mut().for_each(|v| *v -= gm);
                }
                zero_wall_rows(&mut b.v);
                zero_wall_rows(&mut x.v);
                let space = StokesSpace { comm };
                let c = self.shift;
                let layouts = &self.layouts;
                let mg = self
                    .multigrid
                    .get_or_insert_with(|| Box::new(LineMultigrids::new(layouts, c)));
                let (mg_u, mg_v, mg_p) = (&mut mg.u, &mut mg.v, &mut mg.p);
                fgmres(
                    &space,
                    |v, w| apply_operator(comm, c, v, w),
                    |r, z| precondition(comm, c, mg_u, mg_v, mg_p, r, z),
                    &b,
                    x,
                    &self.params,
                )
            }
        };
        let pm = mac::mean(comm, &x.p);
        x.p.raw_mut().iter_mut().for_each(|v| *v -= pm);
        let mut beta = 0.0;
        if self.net_flux == NetFlux::Zero {
            let q = mac::mean_flux(comm, &x.u);
            let q0: f64 = self.poiseuille.iter().sum();
            beta = -q / q0;
            for i in x.u.owned_x() {
                let col = x.u.column_mut(i as isize);
                for (j, p0) in self.poiseuille.iter().enumerate() {
                    col[GHOST + j] += beta * p0;
                }
            }
        }
        StokesReport {
            krylov,
            mean_body_force: beta,
        }
    }
}

/// `y = A x` with shift `c` (copies x to fill its halos).
fn apply_operator(comm: &Comm, c: f64, x: &StokesVec, y: &mut StokesVec) {
    let mut x = x.clone();
    x.u.fill_halo(comm);
    x.v.fill_halo(comm);
    x.p.fill_halo(comm);
    mac::apply_neg_laplacian(ColumnBc::DirichletHalf, &x.u, &mut y.u);
    mac::apply_neg_laplacian(ColumnBc::DirichletNode, &x.v, &mut y.v);
    if c != 0.0 {
        // The wall rows of v hold zero, so the shift leaves their identity rows alone.
        for (a, b) in [(&mut y.u, &x.u), (&mut y.v, &x.v)] {
            let (g, n) = (b.layout().ghost, b.ny());
            for i in b.owned_x() {
                let xc = &b.column(i as isize)[g..g + n];
                let yc = &mut a.column_mut(i as isize)[g..g + n];
                yc.iter_mut().zip(xc).for_each(|(yv, xv)| *yv += c * xv);
            }
        }
    }
    mac::add_gradient(&x.p, &mut y.u, &mut y.v, 1.0);
    mac::divergence(&x.u, &x.v, &mut y.p);
    y.p.raw_mut().iter_mut().for_each(|d| *d = -*d);
}

/// The projection preconditioner `z ≈ A⁻¹ r`.
fn precondition(
    comm: &Comm,
    c: f64,
    mg_u: &mut LineMultigrid,
    mg_v: &mut LineMultigrid,
    mg_p: &mut LineMultigrid,
    r: &StokesVec,
    z: &mut StokesVec,
) {
    z.u.fill(0.0);
    z.v.fill(0.0);
    mg_u.vcycle(comm, &r.u, &mut z.u);
    mg_v.vcycle(comm, &r.v, &mut z.v);
    z.u.fill_halo(comm);
    let mut minus_d = Field::zeros(r.p.layout().clone());
    mac::divergence(&z.u, &z.v, &mut minus_d);
    for (dv, rv) in minus_d.raw_mut().iter_mut().zip(r.p.raw()) {
        *dv = -(*dv + rv);
    }
    let mut phi = Field::zeros(r.p.layout().clone());
    mg_p.vcycle(comm, &minus_d, &mut phi);
    phi.fill_halo(comm);
    mac::add_gradient(&phi, &mut z.u, &mut z.v, -1.0);
    // Unsteady form (Cahouet–Chabard): p = −d + c φ.
    for ((zp, d), f) in z.p.raw_mut().iter_mut().zip(minus_d.raw()).zip(phi.raw()) {
        *zp = d + c * f;
    }
}

/// A plain cell-centred Poisson problem `−Δ_h x = b`, periodic in x with Dirichlet walls,
/// solved by V-cycles of the line multigrid the Stokes solver preconditions with: the unit of
/// cost `depsim bench hydro` compares a rigid-body velocity solve with.
#[derive(Debug)]
pub struct PlainPoisson {
    mg: LineMultigrid,
    layout: Arc<Layout>,
}

impl PlainPoisson {
    pub fn new(slab: &SlabGrid) -> Result<Self, DecompositionError> {
        let layout = slab.layout(Stagger::Cell, GHOST, true)?;
        Ok(Self {
            mg: LineMultigrid::new(layout.clone(), ColumnBc::DirichletHalf, 0.0),
            layout,
        })
    }

    /// The layout of `b` and `x`.
    pub fn layout(&self) -> &Arc<Layout> {
        &self.layout
    }

    /// V-cycles from `x` until `|b − A x| ≤ rtol |b|` (at most `max_cycles`); the cycles taken.
    pub fn solve(
        &mut self,
        comm: &Comm,
        b: &Field,
        x: &mut Field,
        rtol: f64,
        max_cycles: usize,
    ) -> usize {
        self.mg.solve(comm, b, x, rtol, max_cycles).0
    }
}

/// Wall rows of v (j = 0 and j = ny) are fixed at zero.
pub fn zero_wall_rows(v: &mut Field) {
    let (g, ny) = (v.layout().ghost, v.ny());
    for i in v.owned_x() {
        let c = v.column_mut(i as isize);
        c[g] = 0.0;
        c[g + ny - 1] = 0.0;
    }
}

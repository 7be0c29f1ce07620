//! Distributed geometric multigrid for the cell-centred 5-point Laplacian
//! `Δ_h u = f` on `[0, W] x [0, H]`, Dirichlet at x = 0, W, Neumann (or Dirichlet) at y = 0, H
//! (homogeneous: inhomogeneous data belong in `f`).
//!
//! Hierarchy: cells are halved in both directions while both counts are even and the level
//! has more than 64 cells. A coarse level stays slab-distributed (coarse slab = the fine
//! slab's columns halved, rounded up) while every rank keeps at least two coarse columns.
//! The levels below are *agglomerated* onto one rank, [`AGGLOMERATION_RANK`] (rank 0): the
//! last slab level's restricted residual is gathered there, that rank alone runs the
//! agglomerated levels (whole, as one rank would) and the coarsest level's dense LU (faer, at
//! most [`MAX_COARSE`] cells, factorised once), and it sends every rank only the columns of
//! the coarse correction that its prolongation reads: its own coarse columns and one more on
//! each side ([`prolongation_reads`]). When the coarsest level is itself a slab level, its
//! right-hand side is gathered to that rank and each rank gets back its own columns of the
//! solution. No other rank allocates an agglomerated level or the LU:
//!
//! ```text
//!   slab levels (every rank)        ── restrict, gather_f64_to(0) ──▶ rank 0: agglomerated
//!   prolong from the received window ◀── scatter_f64_from(0) ───────   levels and coarse LU
//! ```
//!
//! Per V-cycle a rank other than 0 sends its part of the coarsest slab level's restriction
//! (8 B per coarse cell it owns) and receives its window; rank 0 sends every other rank's
//! window. V(2,2) cycles with red–black Gauss–Seidel ([`level`]). [`Multigrid::solve`]
//! wraps V-cycles as the preconditioner of the distributed FGMRES of [`crate::solvers::krylov`];
//! iteration counts are independent of the grid (about 6–8 for a 1e-10 relative residual).
//! Every operation is independent of the decomposition (rank 0 does, on the gathered
//! residual, the arithmetic one rank does on the whole grid), so results are bitwise the same
//! for any rank count. On one rank the same path runs, its gather and scatter being copies.

mod level;

pub use level::{prolongation_reads, CoarseValues, Extent, Level, Window, YBoundary};

use crate::solvers::krylov::{fgmres, FieldSpace, KrylovParams, KrylovReport};
use decomposition::{Comm, Field, Layout, Partition, Stagger};
use faer::linalg::solvers::Solve;
use faer::Mat;
use std::sync::Arc;

/// Largest coarsest level factorised densely.
pub const MAX_COARSE: usize = 4096;

#[derive(Debug, thiserror::Error)]
pub enum MultigridError {
    #[error(
        "multigrid: the grid {nx} x {ny} halves down to {cx} x {cy} cells, more than the {max} a \
         direct coarse solve takes; choose cell counts with more factors of 2"
    )]
    CoarseTooLarge {
        nx: usize,
        ny: usize,
        cx: usize,
        cy: usize,
        max: usize,
    },
    #[error("multigrid: {0}")]
    Layout(#[from] decomposition::DecompositionError),
    #[error("multigrid: the fine layout needs at least one ghost column")]
    NoGhost,
}

/// Size of the coarsest level the hierarchy reaches from `nx x ny` cells: levels halve while
/// both counts are even and the level has more than 64 cells.
pub fn coarsest(mut nx: usize, mut ny: usize) -> (usize, usize) {
    while nx % 2 == 0 && ny % 2 == 0 && nx * ny > 64 {
        (nx, ny) = (nx / 2, ny / 2);
    }
    (nx, ny)
}

/// Whether a direct coarse solve can take the coarsest level of `nx x ny` cells.
pub fn check_coarsening(nx: usize, ny: usize) -> Result<(), MultigridError> {
    let (cx, cy) = coarsest(nx, ny);
    if cx * cy > MAX_COARSE {
        return Err(MultigridError::CoarseTooLarge {
            nx,
            ny,
            cx,
            cy,
            max: MAX_COARSE,
        });
    }
    Ok(())
}

pub struct Multigrid {
    /// The slab-distributed levels, finest first, on every rank.
    levels: Vec<Level>,
    /// The first agglomerated level's extent (the same on every rank), when the hierarchy goes
    /// on below the slab levels.
    below: Option<Extent>,
    /// Number of agglomerated levels.
    agglomerated: usize,
    /// The agglomerated levels and the coarse LU: on [`AGGLOMERATION_RANK`] only.
    root: Option<Agglomerated>,
    pub pre_sweeps: usize,
    pub post_sweeps: usize,
}

/// The rank that holds the agglomerated coarse levels and the coarse LU.
pub const AGGLOMERATION_RANK: usize = 0;

/// What only the agglomeration rank holds.
struct Agglomerated {
    /// The levels below the slab levels, whole, coarsest last; empty when the coarsest level
    /// is a slab level.
    levels: Vec<Level>,
    /// Dense LU of the coarsest level, and its order (the level's cells).
    lu: faer::linalg::solvers::PartialPivLu<f64>,
    order: usize,
}

impl std::fmt::Debug for Multigrid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Multigrid")
            .field("slab_levels", &self.levels.len())
            .field("agglomerated", &self.agglomerated)
            .field("holds_coarse", &self.root.is_some())
            .finish()
    }
}

impl Multigrid {
    /// Builds the hierarchy under the fine cell-centred `layout` of spacing `h`.
    pub fn new(layout: Arc<Layout>, h: f64, y_bc: YBoundary) -> Result<Self, MultigridError> {
        if layout.ghost == 0 {
            return Err(MultigridError::NoGhost);
        }
        let (nx0, ny0) = (layout.nx, layout.ny);
        check_coarsening(nx0, ny0)?;
        let mut levels = vec![Level {
            layout: layout.clone(),
            nx: nx0,
            ny: ny0,
            h,
            y_bc,
        }];
        // Sizes and spacings of the agglomerated levels.
        let mut below: Vec<(usize, usize, f64)> = Vec::new();
        let mut starts: Vec<usize> = (0..=layout.ranks())
            .map(|r| {
                if r == layout.ranks() {
                    nx0
                } else {
                    layout.owned_x_of(r).start
                }
            })
            .collect();
        let (mut nx, mut ny, mut hl) = (nx0, ny0, h);
        while nx % 2 == 0 && ny % 2 == 0 && nx * ny > 64 {
            (nx, ny, hl) = (nx / 2, ny / 2, 2.0 * hl);
            let coarse_starts: Vec<usize> = starts.iter().map(|s| s.div_ceil(2)).collect();
            let wide = coarse_starts.windows(2).all(|w| w[1] >= w[0] + 2);
            if below.is_empty() && wide {
                starts = coarse_starts.clone();
                let part = Partition::from_starts(coarse_starts);
                let lay = Arc::new(Layout::new(
                    &part,
                    layout.rank,
                    ny,
                    Stagger::Cell,
                    1,
                    false,
                )?);
                levels.push(Level {
                    layout: lay,
                    nx,
                    ny,
                    h: hl,
                    y_bc,
                });
            } else {
                below.push((nx, ny, hl));
            }
        }
        let extent = |(nx, ny, _): (usize, usize, f64)| Extent { nx, ny, y_bc };
        let root = if layout.rank == AGGLOMERATION_RANK {
            let whole = below
                .iter()
                .map(|&(nx, ny, h)| {
                    let part = Partition::from_starts(vec![0, nx]);
                    Ok(Level {
                        layout: Arc::new(Layout::new(&part, 0, ny, Stagger::Cell, 1, false)?),
                        nx,
                        ny,
                        h,
                        y_bc,
                    })
                })
                .collect::<Result<Vec<_>, MultigridError>>()?;
            let c = whole.last().unwrap_or_else(|| levels.last().unwrap());
            let lu = dense_operator(c).partial_piv_lu();
            let order = c.nx * c.ny;
            Some(Agglomerated {
                levels: whole,
                lu,
                order,
            })
        } else {
            None
        };
        Ok(Self {
            levels,
            below: below.first().copied().map(extent),
            agglomerated: below.len(),
            root,
            pre_sweeps: 2,
            post_sweeps: 2,
        })
    }

    /// Number of levels, finest included (the same on every rank).
    pub fn depth(&self) -> usize {
        self.levels.len() + self.agglomerated
    }

    /// The finest level.
    pub fn fine(&self) -> &Level {
        &self.levels[0]
    }

    /// The slab-distributed levels, finest first (on every rank).
    pub fn slab_levels(&self) -> &[Level] {
        &self.levels
    }

    /// The agglomerated levels this rank holds: all of them on [`AGGLOMERATION_RANK`], none
    /// elsewhere.
    pub fn agglomerated_levels_held(&self) -> usize {
        self.root.as_ref().map_or(0, |a| a.levels.len())
    }

    /// Order of the coarse LU this rank holds (the coarsest level's cells), if it holds it:
    /// on [`AGGLOMERATION_RANK`] only.
    pub fn coarse_lu_order(&self) -> Option<usize> {
        self.root.as_ref().map(|a| a.order)
    }

    /// `out = Δ_h u` (homogeneous boundary conditions) on the finest level.
    pub fn apply(&self, comm: &Comm, u: &Field, out: &mut Field) {
        let mut u = u.clone();
        u.fill_halo(comm);
        self.levels[0].apply(&u, out);
    }

    /// One V-cycle for `Δ_h u = f` from the current `u`.
    pub fn vcycle(&self, comm: &Comm, u: &mut Field, f: &Field) {
        self.cycle(comm, 0, u, f);
    }

    /// `z ≈ Δ_h⁻¹ r`: one V-cycle from zero (the preconditioner).
    pub fn precondition(&self, comm: &Comm, r: &Field, z: &mut Field) {
        z.fill(0.0);
        self.cycle(comm, 0, z, r);
    }

    /// Solves `Δ_h u = f` by FGMRES preconditioned with V-cycles; `u` is the initial guess.
    pub fn solve(&self, comm: &Comm, f: &Field, u: &mut Field, p: &KrylovParams) -> KrylovReport {
        let space = FieldSpace { comm };
        fgmres(
            &space,
            |x, y| self.apply(comm, x, y),
            |r, z| self.precondition(comm, r, z),
            f,
            u,
            p,
        )
    }

    /// The V-cycle from slab level `l` down.
    fn cycle(&self, comm: &Comm, l: usize, u: &mut Field, f: &Field) {
        let lev = &self.levels[l];
        let last = l + 1 == self.levels.len();
        if last && self.below.is_none() {
            self.coarse_solve(comm, lev, u, f);
            return;
        }
        lev.smooth(comm, u, f, self.pre_sweeps, false);
        let mut r = Field::zeros(lev.layout.clone());
        lev.residual(comm, u, f, &mut r);
        r.fill_halo(comm);
        let own = lev.layout.owned_x();
        let local =
            Level::restrict_owned(&r, own.start.div_ceil(2)..own.end.div_ceil(2), lev.ny / 2);
        match self.below.filter(|_| last) {
            Some(extent) => {
                let ec = self.agglomerated_correction(comm, lev, extent, &local);
                extent.prolong_add(&ec, u, lev.ny);
            }
            None => {
                let c = &self.levels[l + 1];
                let mut fc = Field::zeros(c.layout.clone());
                fc.set_owned_values(&local);
                let mut ec = Field::zeros(c.layout.clone());
                self.cycle(comm, l + 1, &mut ec, &fc);
                ec.fill_halo(comm);
                c.prolong_add(&ec, u, lev.ny);
            }
        }
        lev.smooth(comm, u, f, self.post_sweeps, true);
    }

    /// The correction of the agglomerated levels for the last slab level `lev`, whose
    /// restricted residual on this rank's coarse columns is `local`: gathered to the
    /// agglomeration rank, cycled there, and the columns this rank's prolongation reads sent
    /// back.
    fn agglomerated_correction(
        &self,
        comm: &Comm,
        lev: &Level,
        extent: Extent,
        local: &[f64],
    ) -> Window {
        let fine = &lev.layout;
        let window = |r: usize| prolongation_reads(fine.owned_x_of(r), extent.nx);
        let gathered = comm.gather_f64_to(AGGLOMERATION_RANK, local);
        let (blocks, counts) = match &self.root {
            Some(a) => {
                let e = a.correction(comm, &gathered, self.pre_sweeps, self.post_sweeps);
                let ny = extent.ny;
                let blocks: Vec<f64> = (0..fine.ranks())
                    .flat_map(|r| {
                        let w = window(r);
                        e[w.start * ny..w.end * ny].iter().copied()
                    })
                    .collect();
                let counts = (0..fine.ranks()).map(|r| window(r).len() * ny).collect();
                (blocks, counts)
            }
            None => (Vec::new(), Vec::new()),
        };
        Window {
            x0: window(fine.rank).start,
            ny: extent.ny,
            values: comm.scatter_f64_from(AGGLOMERATION_RANK, &blocks, &counts),
        }
    }

    /// Direct solve on the coarsest level when it is a slab level: its right-hand side
    /// gathered to the agglomeration rank, solved there, each rank's columns sent back.
    fn coarse_solve(&self, comm: &Comm, lev: &Level, u: &mut Field, f: &Field) {
        let gathered = comm.gather_f64_to(AGGLOMERATION_RANK, &f.owned_values());
        let (sol, counts) = match &self.root {
            Some(a) => {
                let counts = (0..lev.layout.ranks())
                    .map(|r| lev.layout.owned_x_of(r).len() * lev.ny)
                    .collect();
                (a.solve(lev.h, &gathered), counts)
            }
            None => (Vec::new(), Vec::new()),
        };
        u.set_owned_values(&comm.scatter_f64_from(AGGLOMERATION_RANK, &sol, &counts));
    }
}

impl Agglomerated {
    /// The correction (x-major, every cell) of one V-cycle from zero on the agglomerated
    /// levels for the right-hand side `f` (x-major) of the first of them.
    fn correction(&self, comm: &Comm, f: &[f64], pre: usize, post: usize) -> Vec<f64> {
        let c = &self.levels[0];
        let mut fc = Field::zeros(c.layout.clone());
        fc.set_owned_from_global(f);
        let mut ec = Field::zeros(c.layout.clone());
        self.cycle(comm, 0, &mut ec, &fc, pre, post);
        ec.owned_values()
    }

    /// The V-cycle from agglomerated level `k` down: every level whole on this rank, so the
    /// halo fills are the physical sides' (no messages).
    fn cycle(&self, comm: &Comm, k: usize, u: &mut Field, f: &Field, pre: usize, post: usize) {
        let lev = &self.levels[k];
        if k + 1 == self.levels.len() {
            u.set_owned_from_global(&self.solve(lev.h, &f.owned_values()));
            return;
        }
        lev.smooth(comm, u, f, pre, false);
        let mut r = Field::zeros(lev.layout.clone());
        lev.residual(comm, u, f, &mut r);
        r.fill_halo(comm);
        let c = &self.levels[k + 1];
        let mut fc = Field::zeros(c.layout.clone());
        fc.set_owned_values(&Level::restrict_owned(&r, 0..c.nx, c.ny));
        let mut ec = Field::zeros(c.layout.clone());
        self.cycle(comm, k + 1, &mut ec, &fc, pre, post);
        ec.fill_halo(comm);
        c.prolong_add(&ec, u, lev.ny);
        lev.smooth(comm, u, f, post, true);
    }

    /// The coarsest level's solution (x-major) for the right-hand side `f` (x-major) on
    /// spacing `h`.
    fn solve(&self, h: f64, f: &[f64]) -> Vec<f64> {
        let h2 = h * h;
        let mut rhs = Mat::<f64>::from_fn(f.len(), 1, |k, _| f[k] * h2);
        self.lu.solve_in_place(rhs.as_mut());
        (0..f.len()).map(|k| rhs[(k, 0)]).collect()
    }
}

/// The level's stencil times h², as a dense matrix over x-major cell indices.
fn dense_operator(lev: &Level) -> Mat<f64> {
    let (nx, ny) = (lev.nx, lev.ny);
    let n = nx * ny;
    let refl = match lev.y_bc {
        YBoundary::Neumann => 1.0,
        YBoundary::Dirichlet => -1.0,
    };
    let mut a = Mat::<f64>::zeros(n, n);
    for i in 0..nx {
        for j in 0..ny {
            let k = i * ny + j;
            let mut d = -4.0;
            if i > 0 {
                a[(k, k - ny)] = 1.0;
            } else {
                d -= 1.0;
            }
            if i + 1 < nx {
                a[(k, k + ny)] = 1.0;
            } else {
                d -= 1.0;
            }
            if j > 0 {
                a[(k, k - 1)] = 1.0;
            } else {
                d += refl;
            }
            if j + 1 < ny {
                a[(k, k + 1)] = 1.0;
            } else {
                d += refl;
            }
            a[(k, k)] = d;
        }
    }
    a
}

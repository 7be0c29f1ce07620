//! Distributed geometric multigrid for the cell-centred 5-point Laplacian
//! `Δ_h u = f` on `[0, W] x [0, H]`, Dirichlet at x = 0, W, Neumann (or Dirichlet) at y = 0, H
//! (homogeneous: inhomogeneous data belong in `f`).
//!
//! Hierarchy: cells are halved in both directions while both counts are even and the level
//! has more than 64 cells. A coarse level stays slab-distributed (coarse slab = the fine
//! slab's columns halved, rounded up) while every rank keeps at least two coarse columns;
//! below that the level is gathered onto every rank and processed redundantly. The coarsest
//! level (at most [`MAX_COARSE`] cells) is factorised once by a dense LU (faer) and solved on
//! every rank. V(2,2) cycles with red–black Gauss–Seidel ([`level`]). [`Multigrid::solve`]
//! wraps V-cycles as the preconditioner of the distributed FGMRES of [`crate::solvers::krylov`];
//! iteration counts are independent of the grid (about 6–8 for a 1e-10 relative residual).
//! Every operation is independent of the decomposition, so results are bitwise the same for
//! any rank count.

mod level;

pub use level::{Level, YBoundary};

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
    levels: Vec<Level>,
    coarse_lu: faer::linalg::solvers::PartialPivLu<f64>,
    pub pre_sweeps: usize,
    pub post_sweeps: usize,
}

impl std::fmt::Debug for Multigrid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Multigrid")
            .field("levels", &self.levels.len())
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
            replicated: false,
            y_bc,
        }];
        let mut starts: Vec<usize> = (0..=layout.ranks())
            .map(|r| {
                if r == layout.ranks() {
                    nx0
                } else {
                    layout.owned_x_of(r).start
                }
            })
            .collect();
        loop {
            let l = levels.last().unwrap();
            if l.nx % 2 != 0 || l.ny % 2 != 0 || l.nx * l.ny <= 64 {
                break;
            }
            let (nx, ny, hc) = (l.nx / 2, l.ny / 2, 2.0 * l.h);
            let coarse_starts: Vec<usize> = starts.iter().map(|s| s.div_ceil(2)).collect();
            let wide = coarse_starts.windows(2).all(|w| w[1] >= w[0] + 2);
            let (replicated, part, rank) = if !l.replicated && wide {
                starts = coarse_starts.clone();
                (false, Partition::from_starts(coarse_starts), layout.rank)
            } else {
                starts = vec![0, nx];
                (true, Partition::from_starts(vec![0, nx]), 0)
            };
            let lay = Arc::new(Layout::new(&part, rank, ny, Stagger::Cell, 1, false)?);
            levels.push(Level {
                layout: lay,
                nx,
                ny,
                h: hc,
                replicated,
                y_bc,
            });
        }
        let c = levels.last().unwrap();
        let coarse_lu = dense_operator(c).partial_piv_lu();
        Ok(Self {
            levels,
            coarse_lu,
            pre_sweeps: 2,
            post_sweeps: 2,
        })
    }

    /// Number of levels, finest included.
    pub fn depth(&self) -> usize {
        self.levels.len()
    }

    /// The finest level.
    pub fn fine(&self) -> &Level {
        &self.levels[0]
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

    fn cycle(&self, comm: &Comm, l: usize, u: &mut Field, f: &Field) {
        let lev = &self.levels[l];
        if l + 1 == self.levels.len() {
            self.coarse_solve(comm, lev, u, f);
            return;
        }
        lev.smooth(comm, u, f, self.pre_sweeps, false);
        let mut r = Field::zeros(lev.layout.clone());
        lev.residual(comm, u, f, &mut r);
        r.fill_halo(comm);
        let c = &self.levels[l + 1];
        let mut fc = Field::zeros(c.layout.clone());
        let range = if lev.replicated {
            0..c.nx
        } else {
            let own = lev.layout.owned_x();
            own.start.div_ceil(2)..own.end.div_ceil(2)
        };
        let local = Level::restrict_owned(&r, range, c.ny);
        if c.replicated && !lev.replicated {
            fc.set_owned_from_global(&comm.all_gather_f64(&local));
        } else {
            set_owned(&mut fc, &local);
        }
        let mut ec = Field::zeros(c.layout.clone());
        self.cycle(comm, l + 1, &mut ec, &fc);
        ec.fill_halo(comm);
        c.prolong_add(&ec, u, lev.ny);
        lev.smooth(comm, u, f, self.post_sweeps, true);
    }

    fn coarse_solve(&self, comm: &Comm, lev: &Level, u: &mut Field, f: &Field) {
        let global = if lev.replicated {
            f.owned_values()
        } else {
            f.gather_global(comm)
        };
        let h2 = lev.h * lev.h;
        let mut rhs = Mat::<f64>::from_fn(global.len(), 1, |k, _| global[k] * h2);
        self.coarse_lu.solve_in_place(rhs.as_mut());
        let sol: Vec<f64> = (0..global.len()).map(|k| rhs[(k, 0)]).collect();
        u.set_owned_from_global(&sol);
    }
}

/// Sets owned values from a local x-major array.
fn set_owned(f: &mut Field, local: &[f64]) {
    let (ny, g) = (f.ny(), f.layout().ghost);
    let x0 = f.owned_x().start;
    for i in f.owned_x() {
        let k = (i - x0) * ny;
        f.column_mut(i as isize)[g..g + ny].copy_from_slice(&local[k..k + ny]);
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

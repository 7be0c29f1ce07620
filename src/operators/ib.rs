//! Immersed-boundary transfer between markers and the MAC velocity grid, with the 4-point
//! kernel of [`super::delta`]:
//!
//! ```text
//!   interpolation  U(X_m) = Σ_ij u_ij φ(X_m/h − i) φ(Y_m/h − j − ½)        (u at (i, j+½) h)
//!   spreading      f_ij  = Σ_m F_m  φ(X_m/h − i) φ(Y_m/h − j − ½)          (grid units)
//! ```
//!
//! and likewise for v at `(i+½, j) h`. Spreading is the transpose of interpolation (`S = Jᵀ`),
//! walls included: interpolation reads no-slip images (`u(−1−k) = −u(k)` for u half a cell
//! from the wall, `v(−k) = −v(k)` with `v(0) = 0` on it) and spreading folds image
//! contributions back with the opposite sign.
//!
//! A cloud holds only the markers this rank owns: the marker at `X_m` belongs to the rank
//! whose slab holds its cell column `⌊X_m/h⌋` (periodic wrap). Owners spread into their owned
//! and ghost columns and `accumulate_halo` adds the ghosts to their owners; interpolation
//! reads the owned and ghost columns after `fill_halo`. The fields' ghost layer covers the
//! kernel's reach, so no marker needs a ghost copy. To make the spread sum independent of the
//! addition order, every contribution is rounded to a multiple of
//! `q = 2^(⌈log2 B⌉ − 50)`, `B = Σ_m |F_m|` over all markers (an exact sum over the ranks;
//! the kernel weights sum to one, so `B` bounds any grid value): all partial sums are then
//! exact in f64 and the spread field is bitwise the same on any rank count. Interpolated
//! values stay with their markers' owner: nothing here grows with the total marker count.

use super::delta::{stencil, SUPPORT};
use crate::geometry::Vec2;
use crate::grid::SlabGrid;
use decomposition::{Comm, Field};

/// The markers this rank owns, in the caller's order.
#[derive(Debug, Clone)]
pub struct MarkerCloud {
    /// Positions, metres.
    pub pos: Vec<Vec2>,
    h: f64,
    width: f64,
}

/// The cell column that owns a marker at x (metres), periodic wrap.
pub fn owner_column(slab: &SlabGrid, x: f64) -> usize {
    let (h, nx) = (slab.grid.h, slab.grid.nx as isize);
    ((x / h).floor() as isize).rem_euclid(nx) as usize
}

impl MarkerCloud {
    /// The markers of `pos` (a list every rank holds) that this rank owns, and their indices
    /// in `pos`.
    pub fn owned_of(slab: &SlabGrid, pos: &[Vec2]) -> (Self, Vec<usize>) {
        let mine = slab.partition.range(slab.rank);
        let owned: Vec<usize> = (0..pos.len())
            .filter(|&m| mine.contains(&owner_column(slab, pos[m][0])))
            .collect();
        let cloud = Self::from_owned(slab, owned.iter().map(|&m| pos[m]).collect());
        (cloud, owned)
    }

    /// A cloud of markers this rank owns (each `owner_column` in its slab).
    pub fn from_owned(slab: &SlabGrid, pos: Vec<Vec2>) -> Self {
        debug_assert!(pos.iter().all(|p| slab
            .partition
            .range(slab.rank)
            .contains(&owner_column(slab, p[0]))));
        Self {
            pos,
            h: slab.grid.h,
            width: slab.grid.width,
        }
    }

    pub fn len(&self) -> usize {
        self.pos.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Grid coordinates of marker m for u (`dx = 0, dy = ½`) or v (`dx = ½, dy = 0`), with x
    /// kept next to the owner's cell column.
    fn coords(&self, m: usize, dx: f64, dy: f64) -> (f64, f64) {
        let x = self.pos[m][0].rem_euclid(self.width);
        (x / self.h - dx, self.pos[m][1] / self.h - dy)
    }

    /// `(fu, fv) = S F` in grid units (force per cell, N/m), walls folded; fields overwritten.
    /// `forces` are those of this rank's markers. Collective.
    pub fn spread(&self, comm: &Comm, forces: &[Vec2], fu: &mut Field, fv: &mut Field) {
        assert_eq!(forces.len(), self.pos.len());
        let abs: Vec<f64> = forces
            .iter()
            .flat_map(|f| [f[0].abs(), f[1].abs()])
            .collect();
        let bounds = comm.exact_sums(&abs, 2);
        for (c, (field, dx, dy)) in [(fu, 0.0, 0.5), (fv, 0.5, 0.0)].into_iter().enumerate() {
            field.fill(0.0);
            let bound = bounds[c];
            if bound > 0.0 && bound.is_finite() {
                let q = 2f64.powi(bound.log2().ceil() as i32 + 1 - 50);
                let inv_q = 1.0 / q;
                for (m, f) in forces.iter().enumerate() {
                    let (sx, sy) = self.coords(m, dx, dy);
                    let ((bx, wx), (by, wy)) = (stencil(sx), stencil(sy));
                    let fm = f[c];
                    for a in 0..SUPPORT {
                        for b in 0..SUPPORT {
                            let w = (fm * wx[a] * wy[b] * inv_q).round() * q;
                            field[(bx + a as isize, by + b as isize)] += w;
                        }
                    }
                }
            }
            field.accumulate_halo(comm);
            fold_walls(field, c == 1);
        }
    }

    /// Velocities at this rank's markers (fills the fields' wall images and halos).
    pub fn interpolate(&self, comm: &Comm, u: &mut Field, v: &mut Field) -> Vec<Vec2> {
        let mut vals = vec![[0.0; 2]; self.pos.len()];
        for (c, (field, dx, dy)) in [(u, 0.0, 0.5), (v, 0.5, 0.0)].into_iter().enumerate() {
            fill_wall_images(field, c == 1);
            field.fill_halo(comm);
            for (m, val) in vals.iter_mut().enumerate() {
                let (sx, sy) = self.coords(m, dx, dy);
                let ((bx, wx), (by, wy)) = (stencil(sx), stencil(sy));
                let mut s = 0.0;
                for a in 0..SUPPORT {
                    for b in 0..SUPPORT {
                        s += field[(bx + a as isize, by + b as isize)] * wx[a] * wy[b];
                    }
                }
                val[c] = s;
            }
        }
        vals
    }
}

/// Writes the no-slip images into the y-ghost rows of the owned columns.
pub fn fill_wall_images(f: &mut Field, node: bool) {
    let (g, ny) = (f.layout().ghost as isize, f.ny() as isize);
    for i in f.owned_x() {
        let col = f.column_mut(i as isize);
        let at = |j: isize| (j + g) as usize;
        for k in 1..=g {
            if node {
                // Rows 0 and ny - 1 are the walls (ny counts the v rows).
                col[at(-k)] = -col[at(k)];
                col[at(ny - 1 + k)] = -col[at(ny - 1 - k)];
            } else {
                col[at(-k)] = -col[at(k - 1)];
                col[at(ny - 1 + k)] = -col[at(ny - k)];
            }
        }
    }
}

/// Adjoint of [`fill_wall_images`]: folds ghost-row values back with the opposite sign and
/// clears the ghosts (and, for v, the wall rows).
fn fold_walls(f: &mut Field, node: bool) {
    let (g, ny) = (f.layout().ghost as isize, f.ny() as isize);
    for i in f.owned_x() {
        let col = f.column_mut(i as isize);
        let at = |j: isize| (j + g) as usize;
        for k in 1..=g {
            if node {
                col[at(k)] -= col[at(-k)];
                col[at(ny - 1 - k)] -= col[at(ny - 1 + k)];
            } else {
                col[at(k - 1)] -= col[at(-k)];
                col[at(ny - k)] -= col[at(ny - 1 + k)];
            }
            col[at(-k)] = 0.0;
            col[at(ny - 1 + k)] = 0.0;
        }
        if node {
            col[at(0)] = 0.0;
            col[at(ny - 1)] = 0.0;
        }
    }
}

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
//! Markers are regenerated from the replicated particle state each evaluation; the marker with
//! global index m belongs to the rank whose slab holds its cell column `⌊X_m/h⌋` (periodic
//! wrap). Owners spread into their owned and ghost columns and `accumulate_halo` adds the
//! ghosts to their owners. To make that sum independent of the addition order, every
//! contribution is rounded to a multiple of `q = 2^(⌈log2 B⌉ − 50)`, `B = Σ_m |F_m|` (the
//! kernel weights sum to one, so `B` bounds any grid value): all partial sums are then exact
//! in f64 and the spread field is bitwise the same on any rank count. Interpolated values are
//! gathered into global index order on every rank.

use super::delta::{stencil, SUPPORT};
use crate::geometry::Vec2;
use crate::grid::SlabGrid;
use decomposition::{Comm, Field};

/// Markers (global list, replicated) and those this rank owns.
#[derive(Debug, Clone)]
pub struct MarkerCloud {
    /// Positions, metres, in global index order.
    pub pos: Vec<Vec2>,
    owned: Vec<usize>,
    h: f64,
    width: f64,
}

impl MarkerCloud {
    pub fn new(slab: &SlabGrid, pos: Vec<Vec2>) -> Self {
        let (h, nx) = (slab.grid.h, slab.grid.nx as isize);
        let mine = slab.partition.range(slab.rank);
        let width = slab.grid.width;
        let owned = (0..pos.len())
            .filter(|&m| {
                let c = ((pos[m][0] / h).floor() as isize).rem_euclid(nx) as usize;
                mine.contains(&c)
            })
            .collect();
        Self {
            pos,
            owned,
            h,
            width,
        }
    }

    pub fn len(&self) -> usize {
        self.pos.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Indices of the markers owned here.
    pub fn owned(&self) -> &[usize] {
        &self.owned
    }

    /// Grid coordinates of marker m for u (`dx = 0, dy = ½`) or v (`dx = ½, dy = 0`), with x
    /// kept next to the owner's cell column.
    fn coords(&self, m: usize, dx: f64, dy: f64) -> (f64, f64) {
        let x = self.pos[m][0].rem_euclid(self.width);
        (x / self.h - dx, self.pos[m][1] / self.h - dy)
    }

    /// `(fu, fv) = S F` in grid units (force per cell, N/m), walls folded; fields overwritten.
    pub fn spread(&self, comm: &Comm, forces: &[Vec2], fu: &mut Field, fv: &mut Field) {
        assert_eq!(forces.len(), self.pos.len());
        for (c, (field, dx, dy)) in [(fu, 0.0, 0.5), (fv, 0.5, 0.0)].into_iter().enumerate() {
            field.fill(0.0);
            let bound: f64 = forces.iter().map(|f| f[c].abs()).sum();
            if bound > 0.0 && bound.is_finite() {
                let q = 2f64.powi(bound.log2().ceil() as i32 + 1 - 50);
                let inv_q = 1.0 / q;
                for &m in &self.owned {
                    let (sx, sy) = self.coords(m, dx, dy);
                    let ((bx, wx), (by, wy)) = (stencil(sx), stencil(sy));
                    let fm = forces[m][c];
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

    /// Velocities at the markers, in global index order on every rank (fills the fields'
    /// wall images and halos).
    pub fn interpolate(&self, comm: &Comm, u: &mut Field, v: &mut Field) -> Vec<Vec2> {
        let mut local = Vec::with_capacity(3 * self.owned.len());
        let mut vals = vec![[0.0; 2]; self.owned.len()];
        for (c, (field, dx, dy)) in [(u, 0.0, 0.5), (v, 0.5, 0.0)].into_iter().enumerate() {
            fill_wall_images(field, c == 1);
            field.fill_halo(comm);
            for (k, &m) in self.owned.iter().enumerate() {
                let (sx, sy) = self.coords(m, dx, dy);
                let ((bx, wx), (by, wy)) = (stencil(sx), stencil(sy));
                let mut s = 0.0;
                for a in 0..SUPPORT {
                    for b in 0..SUPPORT {
                        s += field[(bx + a as isize, by + b as isize)] * wx[a] * wy[b];
                    }
                }
                vals[k][c] = s;
            }
        }
        for (k, &m) in self.owned.iter().enumerate() {
            local.extend_from_slice(&[m as f64, vals[k][0], vals[k][1]]);
        }
        let all = comm.all_gather_f64(&local);
        let mut out = vec![[0.0; 2]; self.pos.len()];
        for t in all.chunks_exact(3) {
            out[t[0] as usize] = [t[1], t[2]];
        }
        out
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

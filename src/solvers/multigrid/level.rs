//! One multigrid level: the 5-point Laplacian on cell centres with homogeneous boundary
//! conditions folded into the stencil, red–black Gauss–Seidel, and the grid transfers.
//!
//! ```text
//!   Δ_h u(i,j) = (u(i-1,j) + u(i+1,j) + u(i,j-1) + u(i,j+1) - 4 u(i,j)) / h²
//! ```
//! A Dirichlet face (x = 0, W; y = 0, H when asked) has ghost `u_g = -u` (zero on the face),
//! a Neumann face `u_g = u`, so boundary cells see diagonal `-5` or `-3` instead of `-4`.
//! The stencil is symmetric negative definite (at least one Dirichlet side).
//!
//! Transfers (cell-centred, Wesseling 1992 §5): restriction is the 4-cell average; prolongation
//! is bilinear (weights 9/16, 3/16, 3/16, 1/16) with boundary ghosts by the same reflection.
//! Red–black ordering by global `(i + j) mod 2` makes each half-sweep independent of the
//! slab decomposition, so a V-cycle is bitwise the same on any number of ranks.

use decomposition::{Comm, Field, Layout};
use std::ops::Range;
use std::sync::Arc;

/// Boundary type of the y = 0 and y = H walls (x = 0 and x = W are always Dirichlet).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum YBoundary {
    Neumann,
    Dirichlet,
}

#[derive(Debug, Clone)]
pub struct Level {
    pub layout: Arc<Layout>,
    pub nx: usize,
    pub ny: usize,
    pub h: f64,
    pub y_bc: YBoundary,
}

/// Values of a coarse level that a prolongation reads, by global cell index: a slab field
/// (its halo filled) or a [`Window`].
pub trait CoarseValues {
    /// Rows `0..ny` of column `i`.
    fn column_rows(&self, i: isize, ny: usize) -> &[f64];
}

impl CoarseValues for Field {
    #[inline(always)]
    fn column_rows(&self, i: isize, ny: usize) -> &[f64] {
        let g = self.layout().ghost;
        &self.column(i)[g..g + ny]
    }
}

/// Whole columns `x0..x0 + values.len() / ny` of a level, x-major: the part of an
/// agglomerated level's correction that one rank's prolongation reads.
#[derive(Debug, Clone)]
pub struct Window {
    pub x0: usize,
    pub ny: usize,
    pub values: Vec<f64>,
}

impl CoarseValues for Window {
    #[inline(always)]
    fn column_rows(&self, i: isize, ny: usize) -> &[f64] {
        let s = (i as usize - self.x0) * self.ny;
        &self.values[s..s + ny]
    }
}

/// The coarse columns that prolongation onto the fine columns `fine` reads (the coarse level
/// has `nx_c` columns): fine column i reads coarse columns `(i - 1) div 2 ..= (i + 1) div 2`,
/// within the level.
pub fn prolongation_reads(fine: Range<usize>, nx_c: usize) -> Range<usize> {
    if fine.is_empty() {
        return 0..0;
    }
    fine.start.saturating_sub(1) / 2..(fine.end / 2 + 1).min(nx_c)
}

impl Level {
    /// Coefficient that a missing neighbour across a boundary face adds to the diagonal.
    #[inline]
    fn y_reflect(&self) -> f64 {
        self.extent().y_reflect()
    }

    /// Sum of the existing neighbours and the diagonal coefficient of cell `(i, j)`.
    #[inline(always)]
    fn neighbours(&self, u: &Field, i: isize, j: isize) -> (f64, f64) {
        let (nx, ny) = (self.nx as isize, self.ny as isize);
        let mut s = 0.0;
        let mut diag = -4.0;
        if i > 0 {
            s += u[(i - 1, j)];
        } else {
            diag -= 1.0;
        }
        if i < nx - 1 {
            s += u[(i + 1, j)];
        } else {
            diag -= 1.0;
        }
        if j > 0 {
            s += u[(i, j - 1)];
        } else {
            diag += self.y_reflect();
        }
        if j < ny - 1 {
            s += u[(i, j + 1)];
        } else {
            diag += self.y_reflect();
        }
        (s, diag)
    }

    /// `out = Δ_h u` on owned cells; `u` must have its halo filled.
    pub fn apply(&self, u: &Field, out: &mut Field) {
        let h2 = 1.0 / (self.h * self.h);
        let (len, g, ny) = (u.layout().column_len(), u.layout().ghost, self.ny);
        for i in u.owned_x() {
            let i = i as isize;
            if i == 0 || i + 1 == self.nx as isize || ny < 3 {
                for j in 0..ny as isize {
                    let (s, d) = self.neighbours(u, i, j);
                    out[(i, j)] = (s + d * u[(i, j)]) * h2;
                }
                continue;
            }
            for j in [0, ny as isize - 1] {
                let (s, d) = self.neighbours(u, i, j);
                out[(i, j)] = (s + d * u[(i, j)]) * h2;
            }
            let (c, data) = (u.column_offset(i) + g, u.raw());
            let oc = &mut out.column_mut(i)[g..];
            for (j, o) in oc.iter_mut().enumerate().take(ny - 1).skip(1) {
                let k = c + j;
                let s = data[k - len] + data[k + len] + data[k - 1] + data[k + 1];
                *o = (s - 4.0 * data[k]) * h2;
            }
        }
    }

    /// `r = f - Δ_h u` on owned cells, then its halo filled.
    pub fn residual(&self, comm: &Comm, u: &mut Field, f: &Field, r: &mut Field) {
        u.fill_halo(comm);
        self.apply(u, r);
        for i in u.owned_x() {
            let i = i as isize;
            for j in 0..self.ny as isize {
                r[(i, j)] = f[(i, j)] - r[(i, j)];
            }
        }
    }

    /// Red–black Gauss–Seidel sweeps for `Δ_h u = f`; `reverse` does black before red
    /// (the adjoint order, for post-smoothing).
    pub fn smooth(&self, comm: &Comm, u: &mut Field, f: &Field, sweeps: usize, reverse: bool) {
        let h2 = self.h * self.h;
        for _ in 0..sweeps {
            for half in 0..2 {
                let colour = if reverse { 1 - half } else { half };
                u.fill_halo(comm);
                let (len, g) = (u.layout().column_len(), u.layout().ghost);
                let ny = self.ny as isize;
                for i in u.owned_x() {
                    let i = i as isize;
                    let j0 = (i + colour as isize).rem_euclid(2);
                    if i == 0 || i + 1 == self.nx as isize || ny < 3 {
                        let mut j = j0;
                        while j < ny {
                            let (s, d) = self.neighbours(u, i, j);
                            u[(i, j)] = (h2 * f[(i, j)] - s) / d;
                            j += 2;
                        }
                        continue;
                    }
                    // Interior column: the boundary rows by the general stencil, the rest
                    // on the raw column storage (neighbours ± 1 in y, ± column_len in x).
                    for j in [0, ny - 1] {
                        if (j - j0) % 2 == 0 {
                            let (s, d) = self.neighbours(u, i, j);
                            u[(i, j)] = (h2 * f[(i, j)] - s) / d;
                        }
                    }
                    let (c, fc) = (u.column_offset(i) + g, &f.column(i)[g..]);
                    let data = u.raw_mut();
                    let first = if j0 == 0 { 2 } else { 1 } as usize;
                    for j in (first..self.ny - 1).step_by(2) {
                        let k = c + j;
                        let s = data[k - len] + data[k + len] + data[k - 1] + data[k + 1];
                        data[k] = (s - h2 * fc[j]) * 0.25;
                    }
                }
            }
        }
    }

    /// Coarse cells `range` (x) of the 4-cell average of `fine` (halo filled), x-major.
    pub fn restrict_owned(fine: &Field, range: Range<usize>, ny_c: usize) -> Vec<f64> {
        let mut out = Vec::with_capacity(range.len() * ny_c);
        for ic in range {
            let i = 2 * ic as isize;
            for jc in 0..ny_c as isize {
                let j = 2 * jc;
                out.push(
                    0.25 * (fine[(i, j)]
                        + fine[(i + 1, j)]
                        + fine[(i, j + 1)]
                        + fine[(i + 1, j + 1)]),
                );
            }
        }
        out
    }

    /// The level's size and y-boundary.
    pub fn extent(&self) -> Extent {
        Extent {
            nx: self.nx,
            ny: self.ny,
            y_bc: self.y_bc,
        }
    }

    /// `fine += P coarse` (bilinear): [`Extent::prolong_add`] of this (coarse) level.
    pub fn prolong_add(&self, coarse: &impl CoarseValues, fine: &mut Field, ny_f: usize) {
        self.extent().prolong_add(coarse, fine, ny_f);
    }
}

/// A level's size and y-boundary: all that prolongation from it needs, so that a rank can
/// prolong a correction of a level it does not hold (an agglomerated level).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Extent {
    pub nx: usize,
    pub ny: usize,
    pub y_bc: YBoundary,
}

impl Extent {
    #[inline]
    fn y_reflect(&self) -> f64 {
        match self.y_bc {
            YBoundary::Neumann => 1.0,
            YBoundary::Dirichlet => -1.0,
        }
    }

    /// Coarse value at `(ic, jc)` with boundary reflection for one cell outside the level
    /// (the pointwise definition that [`Self::prolong_add`] evaluates column by column).
    #[cfg(test)]
    fn coarse_value(&self, c: &impl CoarseValues, ic: isize, jc: isize) -> f64 {
        let (nx, ny) = (self.nx as isize, self.ny as isize);
        let mut sign = 1.0;
        let mut i = ic;
        let mut j = jc;
        if i < 0 {
            i = 0;
            sign = -sign;
        } else if i >= nx {
            i = nx - 1;
            sign = -sign;
        }
        if j < 0 || j >= ny {
            j = j.clamp(0, ny - 1);
            sign *= self.y_reflect();
        }
        sign * c.column_rows(i, self.ny)[j as usize]
    }

    /// `fine += P coarse` (bilinear) on the fine field's owned cells; `self` is the coarse
    /// level and `coarse` must hold every coarse cell the owned fine cells touch
    /// ([`prolongation_reads`]). Column by column: the two coarse columns a fine column reads
    /// are taken once, with their reflection signs (the values and their order are those of
    /// [`Self::coarse_value`], so the result is the same to the bit).
    pub fn prolong_add(&self, coarse: &impl CoarseValues, fine: &mut Field, ny_f: usize) {
        let (nx, ny) = (self.nx as isize, self.ny as isize);
        assert!(
            ny_f <= 2 * self.ny,
            "prolongation onto more than twice the rows"
        );
        let ys = self.y_reflect();
        // A column one cell outside the level in x is the negated edge column.
        let column = |ic: isize| -> (&[f64], f64) {
            if ic < 0 {
                (coarse.column_rows(0, self.ny), -1.0)
            } else if ic >= nx {
                (coarse.column_rows(nx - 1, self.ny), -1.0)
            } else {
                (coarse.column_rows(ic, self.ny), 1.0)
            }
        };
        let g = fine.layout().ghost;
        for i in fine.owned_x() {
            let i = i as isize;
            let ic = i.div_euclid(2);
            let io = if i % 2 == 0 { ic - 1 } else { ic + 1 };
            let ((a, sa), (b, sb)) = (column(ic), column(io));
            let out = &mut fine.column_mut(i)[g..g + ny_f];
            for (j, f) in out.iter_mut().enumerate() {
                let jc = j / 2;
                let jo = if j % 2 == 0 {
                    jc as isize - 1
                } else {
                    jc as isize + 1
                };
                let (jo, s) = if jo < 0 {
                    (0, ys)
                } else if jo >= ny {
                    (ny as usize - 1, ys)
                } else {
                    (jo as usize, 1.0)
                };
                let v = 0.5625 * (sa * a[jc])
                    + 0.1875 * ((sb * b[jc]) + (sa * s) * a[jo])
                    + 0.0625 * ((sb * s) * b[jo]);
                *f += v;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use decomposition::{Partition, Stagger};
    use std::sync::Arc;

    /// The column-wise prolongation adds exactly (to the bit) the pointwise bilinear
    /// interpolation with the reflections of `coarse_value`, on every fine cell, edge columns
    /// and rows included, for both y-boundaries and from a field or a window.
    #[test]
    fn prolongation_by_columns_is_the_pointwise_one() {
        let (nx, ny) = (6, 5);
        let coarse_part = Partition::new(nx, 1, 1).unwrap();
        let fine_part = Partition::new(2 * nx, 1, 1).unwrap();
        let lc = Arc::new(Layout::new(&coarse_part, 0, ny, Stagger::Cell, 1, false).unwrap());
        let lf = Arc::new(Layout::new(&fine_part, 0, 2 * ny, Stagger::Cell, 1, false).unwrap());
        let mut coarse = Field::zeros(lc);
        for i in 0..nx as isize {
            for j in 0..ny as isize {
                coarse[(i, j)] = ((7 * i + 3 * j) as f64 * 0.37).sin() + 0.1 * (i * j) as f64;
            }
        }
        let window = Window {
            x0: 0,
            ny,
            values: (0..nx as isize)
                .flat_map(|i| (0..ny as isize).map(move |j| (i, j)))
                .map(|(i, j)| coarse[(i, j)])
                .collect(),
        };
        for y_bc in [YBoundary::Neumann, YBoundary::Dirichlet] {
            let e = Extent { nx, ny, y_bc };
            let mut by_field = Field::zeros(lf.clone());
            by_field
                .raw_mut()
                .iter_mut()
                .enumerate()
                .for_each(|(k, v)| *v = k as f64 * 1e-3);
            let mut by_window = by_field.clone();
            let start = by_field.clone();
            e.prolong_add(&coarse, &mut by_field, 2 * ny);
            e.prolong_add(&window, &mut by_window, 2 * ny);
            for i in 0..2 * nx as isize {
                let ic = i.div_euclid(2);
                let io = if i % 2 == 0 { ic - 1 } else { ic + 1 };
                for j in 0..2 * ny as isize {
                    let jc = j.div_euclid(2);
                    let jo = if j % 2 == 0 { jc - 1 } else { jc + 1 };
                    let v = 0.5625 * e.coarse_value(&coarse, ic, jc)
                        + 0.1875
                            * (e.coarse_value(&coarse, io, jc) + e.coarse_value(&coarse, ic, jo))
                        + 0.0625 * e.coarse_value(&coarse, io, jo);
                    let want = start[(i, j)] + v;
                    assert_eq!(
                        by_field[(i, j)].to_bits(),
                        want.to_bits(),
                        "{y_bc:?} ({i}, {j})"
                    );
                    assert_eq!(
                        by_window[(i, j)].to_bits(),
                        want.to_bits(),
                        "{y_bc:?} ({i}, {j})"
                    );
                }
            }
        }
    }
}

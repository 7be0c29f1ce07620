//! A rank's slab of a 2D field with ghost layers, indexed by *global* point indices.
//!
//! Storage is column-major (x slow, y fast) so that a column, the unit of halo exchange along
//! the decomposed x axis, is contiguous:
//!
//! ```text
//!   data = [ col x0-g | ... | col x0 | ... | col x1-1 | ... | col x1+g-1 ]
//!   col  = [ y = -g, ..., -1 | 0, ..., ny-1 | ny, ..., ny+g-1 ]
//! ```

use crate::{Comm, Layout};
use std::ops::{Index, IndexMut, Range};
use std::sync::Arc;

#[derive(Debug, Clone)]
pub struct Field {
    layout: Arc<Layout>,
    data: Vec<f64>,
    x0: isize,
}

impl Field {
    /// A field of zeros, ghosts included.
    pub fn zeros(layout: Arc<Layout>) -> Self {
        let n = (layout.local_nx() + 2 * layout.ghost) * layout.column_len();
        let x0 = layout.owned_x().start as isize;
        Self {
            layout,
            data: vec![0.0; n],
            x0,
        }
    }

    /// A field whose owned points are `f(i, j)` (global indices); ghosts zero.
    pub fn from_fn(layout: Arc<Layout>, mut f: impl FnMut(usize, usize) -> f64) -> Self {
        let mut field = Self::zeros(layout);
        let ny = field.layout.ny;
        for i in field.owned_x() {
            for j in 0..ny {
                field[(i as isize, j as isize)] = f(i, j);
            }
        }
        field
    }

    pub fn layout(&self) -> &Arc<Layout> {
        &self.layout
    }

    /// Owned global x-point indices.
    pub fn owned_x(&self) -> Range<usize> {
        self.layout.owned_x()
    }

    /// Global x-point indices stored here, ghosts included.
    pub fn stored_x(&self) -> Range<isize> {
        let g = self.layout.ghost as isize;
        self.x0 - g..self.x0 + self.layout.local_nx() as isize + g
    }

    pub fn ny(&self) -> usize {
        self.layout.ny
    }

    #[inline(always)]
    fn offset(&self, i: isize, j: isize) -> usize {
        let g = self.layout.ghost as isize;
        debug_assert!(
            self.stored_x().contains(&i),
            "x index {i} outside {:?}",
            self.stored_x()
        );
        debug_assert!(
            (-g..self.layout.ny as isize + g).contains(&j),
            "y index {j} outside"
        );
        ((i - self.x0 + g) as usize) * self.layout.column_len() + (j + g) as usize
    }

    /// Position in [`Field::raw`] of column `i`'s first (ghost) value: columns are stored
    /// one after the other, `column_len` values each, so neighbours are `± column_len` away.
    pub fn column_offset(&self, i: isize) -> usize {
        self.offset(i, -(self.layout.ghost as isize))
    }

    /// Column `i` (global), from y = -ghost to y = ny + ghost - 1.
    pub fn column(&self, i: isize) -> &[f64] {
        let s = self.offset(i, -(self.layout.ghost as isize));
        &self.data[s..s + self.layout.column_len()]
    }

    pub fn column_mut(&mut self, i: isize) -> &mut [f64] {
        let s = self.offset(i, -(self.layout.ghost as isize));
        let n = self.layout.column_len();
        &mut self.data[s..s + n]
    }

    /// All stored values, ghosts included, in storage order.
    pub fn raw(&self) -> &[f64] {
        &self.data
    }

    pub fn raw_mut(&mut self) -> &mut [f64] {
        &mut self.data
    }

    pub fn fill(&mut self, v: f64) {
        self.data.fill(v);
    }

    /// Owned values, x-major (`(i - x0) * ny + j`).
    pub fn owned_values(&self) -> Vec<f64> {
        let ny = self.layout.ny;
        let g = self.layout.ghost;
        let mut out = Vec::with_capacity(self.layout.local_nx() * ny);
        for i in self.owned_x() {
            out.extend_from_slice(&self.column(i as isize)[g..g + ny]);
        }
        out
    }

    /// Sets the owned points from this rank's values, x-major (as [`Field::owned_values`]).
    pub fn set_owned_values(&mut self, local: &[f64]) {
        let (ny, g) = (self.layout.ny, self.layout.ghost);
        assert_eq!(
            local.len(),
            self.layout.local_nx() * ny,
            "owned values have the wrong length"
        );
        let x0 = self.owned_x().start;
        for i in self.owned_x() {
            let k = i - x0;
            self.column_mut(i as isize)[g..g + ny].copy_from_slice(&local[k * ny..(k + 1) * ny]);
        }
    }

    /// The whole field's owned values, x-major (`i * ny + j`), on every rank.
    pub fn gather_global(&self, comm: &Comm) -> Vec<f64> {
        comm.all_gather_f64(&self.owned_values())
    }

    /// Sets the owned points from a global x-major array (as from [`Field::gather_global`]).
    pub fn set_owned_from_global(&mut self, global: &[f64]) {
        let (ny, g) = (self.layout.ny, self.layout.ghost);
        assert_eq!(
            global.len(),
            self.layout.nx * ny,
            "global array has the wrong length"
        );
        for i in self.owned_x() {
            self.column_mut(i as isize)[g..g + ny].copy_from_slice(&global[i * ny..(i + 1) * ny]);
        }
    }

    /// Per-column sums of `f(value, i, j)` over owned points, for [`Comm::ordered_sum`]:
    /// the parts do not depend on the decomposition.
    pub fn column_sums(&self, mut f: impl FnMut(f64, usize, usize) -> f64) -> Vec<f64> {
        let (ny, g) = (self.layout.ny, self.layout.ghost);
        self.owned_x()
            .map(|i| {
                let col = &self.column(i as isize)[g..g + ny];
                col.iter()
                    .enumerate()
                    .fold(0.0, |s, (j, &v)| s + f(v, i, j))
            })
            .collect()
    }
}

impl Index<(isize, isize)> for Field {
    type Output = f64;
    #[inline(always)]
    fn index(&self, (i, j): (isize, isize)) -> &f64 {
        &self.data[self.offset(i, j)]
    }
}

impl IndexMut<(isize, isize)> for Field {
    #[inline(always)]
    fn index_mut(&mut self, (i, j): (isize, isize)) -> &mut f64 {
        let o = self.offset(i, j);
        &mut self.data[o]
    }
}

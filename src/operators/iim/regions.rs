//! Which region each cell centre lies in: 0 for the fluid, `k + 1` inside particle `k`.
//!
//! Labels cover the cells a rank stores (owned columns plus the ghost columns inside the
//! domain), so stencils and fits near slab edges see the same labels on every rank.

use crate::geometry::Body;
use crate::grid::Grid;
use std::ops::Range;

#[derive(Debug, Clone)]
pub struct Regions {
    /// Global columns covered.
    pub columns: Range<isize>,
    pub nx: usize,
    pub ny: usize,
    labels: Vec<u32>,
}

impl Regions {
    /// Labels of columns `columns` (clipped to the domain).
    pub fn new(grid: &Grid, bodies: &[impl AsRef<Body>], columns: Range<isize>) -> Self {
        let columns = columns.start.max(0)..columns.end.min(grid.nx as isize);
        let ny = grid.ny;
        let mut labels = vec![0u32; columns.len() * ny];
        for (k, p) in bodies.iter().map(AsRef::as_ref).enumerate() {
            let r = p.shape.bounding_radius();
            let c = p.pose.center;
            let lo = |v: f64| ((v - r) / grid.h - 1.0).floor() as isize;
            let hi = |v: f64| ((v + r) / grid.h + 1.0).ceil() as isize;
            let i0 = lo(c[0]).max(columns.start);
            let i1 = hi(c[0]).min(columns.end - 1);
            let j0 = lo(c[1]).max(0);
            let j1 = hi(c[1]).min(ny as isize - 1);
            for i in i0..=i1 {
                for j in j0..=j1 {
                    if p.level_set(grid.cell_center(i, j)) < 0.0 {
                        labels[(i - columns.start) as usize * ny + j as usize] = k as u32 + 1;
                    }
                }
            }
        }
        Self {
            columns,
            nx: grid.nx,
            ny,
            labels,
        }
    }

    /// Label of cell `(i, j)`; `None` outside the covered columns or the domain.
    #[inline]
    pub fn get(&self, i: isize, j: isize) -> Option<u32> {
        if !self.columns.contains(&i) || j < 0 || j >= self.ny as isize {
            return None;
        }
        Some(self.labels[(i - self.columns.start) as usize * self.ny + j as usize])
    }
}

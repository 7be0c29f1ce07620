//! The uniform Cartesian grid of the domain `[0, W] x [0, H]` and its slab layouts.
//!
//! Cells are `h x h` (square: the scene's `cells` must give equal spacing in x and y, up to
//! round-off). Cell `(i, j)` has centre `((i + 1/2) h, (j + 1/2) h)`.

use decomposition::{Comm, DecompositionError, Layout, Partition, Stagger};
use std::sync::Arc;

#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Domain width and height, metres.
    pub width: f64,
    pub height: f64,
    /// Cells in x and y.
    pub nx: usize,
    pub ny: usize,
    /// Cell size, metres.
    pub h: f64,
}

impl Grid {
    pub fn new(width: f64, height: f64, nx: usize, ny: usize) -> Self {
        Self {
            width,
            height,
            nx,
            ny,
            h: width / nx as f64,
        }
    }

    /// Centre of cell `(i, j)`.
    pub fn cell_center(&self, i: isize, j: isize) -> [f64; 2] {
        [(i as f64 + 0.5) * self.h, (j as f64 + 0.5) * self.h]
    }
}

/// The grid cut into slabs on the ranks of `comm`, with layouts for each staggering.
#[derive(Debug, Clone)]
pub struct SlabGrid {
    pub grid: Grid,
    pub partition: Partition,
    pub rank: usize,
}

impl SlabGrid {
    /// Splits the grid's columns evenly; every rank needs at least `min_width` columns.
    pub fn new(grid: Grid, comm: &Comm, min_width: usize) -> Result<Self, DecompositionError> {
        let partition = Partition::new(grid.nx, comm.size(), min_width)?;
        Ok(Self {
            grid,
            partition,
            rank: comm.rank(),
        })
    }

    /// Layout of a field with the given staggering, ghost width and x-periodicity.
    pub fn layout(
        &self,
        stagger: Stagger,
        ghost: usize,
        periodic_x: bool,
    ) -> Result<Arc<Layout>, DecompositionError> {
        Layout::new(
            &self.partition,
            self.rank,
            self.grid.ny,
            stagger,
            ghost,
            periodic_x,
        )
        .map(Arc::new)
    }
}

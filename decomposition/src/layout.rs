//! Where a field's points sit (staggering) and which of them this rank owns.
//!
//! MAC staggering on a grid of `nx x ny` cells of size `h`:
//!
//! ```text
//!   FaceY v(i,j+1)
//!      +-----^-----+
//!      |           |
//!  u(i,j)> Cell p(i,j) >u(i+1,j)      Cell : (i+1/2, j+1/2) h, nx x ny points
//!      |           |                  FaceX: (i, j+1/2) h, nx+1 x ny (nx if periodic in x)
//!      +-----^-----+                  FaceY: (i+1/2, j) h, nx x ny+1
//!          v(i,j)
//! ```
//!
//! The x-points of a staggered field are owned by the rank owning the cell to their right
//! (the last rank also owns the face on the right end when x is not periodic).

use crate::{DecompositionError, Partition};
use std::ops::Range;

/// Where the points of a field sit within a cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stagger {
    Cell,
    FaceX,
    FaceY,
}

/// What lies beyond one x-side of a slab.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// The domain boundary: ghosts are the physics' to fill (Dirichlet, Neumann, ...).
    Physical,
    /// Periodic wrap onto this same rank (one rank, periodic axis).
    Periodic,
    /// Another rank's slab (possibly through the periodic wrap).
    Neighbour(usize),
}

impl Side {
    /// The rank whose values fill the ghosts on this side, if any.
    pub fn source(self, me: usize) -> Option<usize> {
        match self {
            Side::Physical => None,
            Side::Periodic => Some(me),
            Side::Neighbour(r) => Some(r),
        }
    }
}

/// Global shape of a field, its owned x-range on this rank, and its ghost width.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    pub stagger: Stagger,
    /// Global number of points along x and y.
    pub nx: usize,
    pub ny: usize,
    /// Ghost layers on every side (x and y).
    pub ghost: usize,
    pub periodic_x: bool,
    pub rank: usize,
    /// Owned x-point starts of every rank (`ranks + 1` entries).
    starts: Vec<usize>,
    pub left: Side,
    pub right: Side,
}

impl Layout {
    /// Layout of a field on the cells partitioned by `cells`, `ny_cells` cells high.
    pub fn new(
        cells: &Partition,
        rank: usize,
        ny_cells: usize,
        stagger: Stagger,
        ghost: usize,
        periodic_x: bool,
    ) -> Result<Self, DecompositionError> {
        let ranks = cells.ranks();
        if cells.min_width() < ghost.max(1) {
            return Err(DecompositionError::TooManyRanks {
                ranks,
                columns: cells.columns(),
                min_width: ghost.max(1),
            });
        }
        let mut starts = cells.starts().to_vec();
        let (mut nx, mut ny) = (cells.columns(), ny_cells);
        match stagger {
            Stagger::Cell => {}
            Stagger::FaceX if !periodic_x => {
                nx += 1;
                *starts.last_mut().unwrap() += 1;
            }
            Stagger::FaceX => {}
            Stagger::FaceY => ny += 1,
        }
        let side = |neighbour: Option<usize>, wrap: usize| match neighbour {
            Some(r) => Side::Neighbour(r),
            None if !periodic_x => Side::Physical,
            None if ranks == 1 => Side::Periodic,
            None => Side::Neighbour(wrap),
        };
        let left = side(rank.checked_sub(1), ranks - 1);
        let right = side((rank + 1 < ranks).then_some(rank + 1), 0);
        Ok(Self {
            stagger,
            nx,
            ny,
            ghost,
            periodic_x,
            rank,
            starts,
            left,
            right,
        })
    }

    /// Owned global x-point indices of this rank.
    pub fn owned_x(&self) -> Range<usize> {
        self.starts[self.rank]..self.starts[self.rank + 1]
    }

    /// Owned global x-point indices of any rank.
    pub fn owned_x_of(&self, rank: usize) -> Range<usize> {
        self.starts[rank]..self.starts[rank + 1]
    }

    pub fn ranks(&self) -> usize {
        self.starts.len() - 1
    }

    /// Number of owned x-points.
    pub fn local_nx(&self) -> usize {
        self.owned_x().len()
    }

    /// Stored length of one column (y points plus both ghost layers).
    pub fn column_len(&self) -> usize {
        self.ny + 2 * self.ghost
    }
}

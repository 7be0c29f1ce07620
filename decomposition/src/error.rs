//! Errors of the decomposition layer; every message names the quantity at fault.

use std::fmt;

#[derive(Debug, Clone, PartialEq)]
pub enum DecompositionError {
    /// More ranks than the grid has columns, or slabs thinner than the ghost width.
    TooManyRanks {
        ranks: usize,
        columns: usize,
        min_width: usize,
    },
    /// A point moved farther than one neighbouring slab in one migration.
    PointTooFar {
        id: u64,
        x: f64,
        owner: usize,
        rank: usize,
    },
    /// A point's position is not finite.
    PointNotFinite { id: u64 },
    /// Another rank's points could not migrate (that rank reports which and why).
    PeerFailed,
    /// MPI could not be initialised (or was initialised twice).
    MpiInit,
}

impl fmt::Display for DecompositionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::TooManyRanks {
                ranks,
                columns,
                min_width,
            } => write!(
                f,
                "{ranks} ranks cannot share {columns} grid columns: every rank needs at least \
                 {min_width} column(s); use at most {} ranks or more cells in x",
                columns / min_width.max(&1)
            ),
            Self::PointTooFar { id, x, owner, rank } => write!(
                f,
                "point {id} at x = {x} moved from rank {rank} to rank {owner}, farther than one \
                 neighbouring slab in one step"
            ),
            Self::PointNotFinite { id } => write!(f, "point {id} has a non-finite position"),
            Self::PeerFailed => write!(f, "points on another rank could not migrate"),
            Self::MpiInit => write!(f, "MPI could not be initialised"),
        }
    }
}

impl std::error::Error for DecompositionError {}

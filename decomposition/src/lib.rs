//! Slab domain decomposition over MPI, free of physics.
//!
//! The global `nx x ny` grid is cut into contiguous slabs of whole columns (x is the
//! decomposed axis), one slab per rank, uneven splits allowed:
//!
//! ```text
//!   y ^   rank 0     rank 1     rank 2
//!     |  +--------+----------+--------+
//!     |  | cols   |  cols    | cols   |
//!     |  | 0..3   |  3..7    | 7..10  |
//!     |  +--------+----------+--------+--> x
//! ```
//!
//! Each ghosted [`Field`] owns its columns plus `ghost` columns (and rows) on every side.
//! A side of a slab is [`Side::Physical`], [`Side::Periodic`] or [`Side::Neighbour`]; numerics
//! call one [`Field::fill_halo`] / [`Field::accumulate_halo`] and never ask how many ranks
//! there are. Reductions ([`Comm::ordered_sum`]) add partial sums in a fixed global order, so
//! their result is bitwise the same for any rank count. [`SharedFile`] is the one door to
//! MPI-IO: every rank writes and reads its own byte ranges of one shared file.

mod comm;
mod error;
mod exact;
mod field;
mod file;
mod gather;
mod halo;
mod layout;
mod owners;
mod partition;
mod points;

pub use comm::{Comm, CommTimes, Environment};
pub use error::DecompositionError;
pub use exact::ExactSum;
pub use field::Field;
pub use file::{FileError, SharedFile};
pub use layout::{Layout, Side, Stagger};
pub use owners::GhostPlan;
pub use partition::Partition;
pub use points::PointSet;

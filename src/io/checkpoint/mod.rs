//! Checkpoints: everything a run needs to continue bitwise as if never stopped, written
//! collectively by every rank and read back by slab on any rank count.
//!
//! File `checkpoint_NNNNNNNN.bin` (N = step count), format version 2 ([`format`]):
//!
//! ```text
//!   ┌──────────┬──────────────────────────────────────────────┬──────────────────────┐
//!   │ preamble │ arrays: f64 little-endian, one after another  │ JSON header          │
//!   │ 48 bytes │ force.phi   [ rank 0 cols │ rank 1 cols ]     │ time, step, schedule │
//!   │ magic,   │ mobility.lambda [ points by global index ]    │ scene text           │
//!   │ version, │ …                                            │ replicated: states,  │
//!   │ H, L,    │ each rank writes its own byte ranges          │   stepper, per body  │
//!   │ FNV-1a × 2│ (MPI-IO, decomposition::SharedFile)          │ arrays: name, kind,  │
//!   │          │                                              │   shape, offset,     │
//!   │          │ checksum chunks of 4096 values, fixed by the  │   chunk sums         │
//!   │          │ global index, not by the ranks                │ (FNV-1a in preamble) │
//!   └──────────┴──────────────────────────────────────────────┴──────────────────────┘
//!   0          48                                             H                 H + L
//! ```
//!
//! Why a flat file and MPI-IO rather than parallel HDF5: every byte a reader uses is checked
//! by this module before anything interprets it. libhdf5 parses its own metadata first and
//! checks no contiguous raw data: of 300 single bit flips outside the raw data of an HDF5 file
//! shaped like a checkpoint, `h5dump` refused 22, ran past 10 s on 3 and read 275 without
//! notice; of 100 in the raw data it noticed none (`scripts/hdf5_bitflips.py`,
//! docs/robustness.md).
//!
//! Writing: [`write`]; reading: [`CheckpointFile::open`] (header) then
//! [`CheckpointFile::load`] (this rank's slabs); [`verify_file`] checks a whole file on one
//! process, for tools and tests. The layout is documented in docs/output.md.

mod checksum;
mod contents;
pub mod format;
mod read;
mod write;

pub use checksum::CHUNK;
pub use contents::{PointValues, Restored, SaveSet, Saved, Scope, SlabValues};
pub use format::{ArrayEntry, ArrayKind, Header, Schedule, VERSION};
pub use read::{list, list_agreed, verify_bytes, verify_file, Checkpoint, CheckpointFile};
pub use write::{file_name, write, Stamp};

use std::path::PathBuf;

/// A checkpoint that cannot be used or written; the message names the file and the fault
/// (which array, which chunk, which value).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CheckpointError {
    /// No checkpoint file in the directory.
    #[error("no checkpoint_*.bin in {}", .0.display())]
    NoCheckpoint(PathBuf),
    /// The file is not a readable, intact checkpoint of this format (a reader may fall back
    /// to an older one).
    #[error("checkpoint {}: {reason}", path.display())]
    Unusable { path: PathBuf, reason: String },
    /// Writing failed; the previous checkpoints are untouched.
    #[error("checkpoint {} not written: {reason}", path.display())]
    Write { path: PathBuf, reason: String },
}

//! Files: parallel HDF5 snapshots, their XDMF index, PNG pictures, the trajectory CSV
//! ([`trajectory`]) and the checkpoint format ([`checkpoint`]).
//!
//! - [`write_snapshot`] / [`OutputSeries`]: every rank writes its column block of each
//!   [`decomposition::Field`] collectively (MPI-IO) into one file per output time, plus the
//!   replicated particle states, the markers (sorted by global id) and the scene metadata.
//!   Files are bitwise identical, dataset by dataset and attribute by attribute, for any rank
//!   count, except for the group `/run` (rank count, date): compare with
//!   `h5diff --exclude-path /run`. Files appear atomically (`.tmp`, then rename).
//! - [`xdmf_document`]: the XDMF 3 file over a series (ParaView: open `fields.xmf`).
//! - [`plot_field`], [`plot_lines`]: PNG figures (colour map with bar, particle outlines,
//!   arrows; line plots) from global data; [`plot_cell_field`] resamples a distributed cell
//!   field to pixels on the ranks that own it, and rank 0 draws from the pixels, the contour
//!   segments and the arrows it receives.
//!
//! File layout, units and comparisons are documented in `docs/output.md`.

pub mod checkpoint;
mod colormap;
mod error;
mod figure;
mod h5file;
mod lineplot;
mod markers;
mod picture;
mod raster;
mod resume;
mod series;
mod snapshot;
pub mod trajectory;
mod xdmf;

pub use colormap::{viridis, Colormap};
pub use error::OutputError;
pub use figure::{plot_field, Arrow, FieldPlot, Outline, PlotArea};
pub use h5file::{temporary_path, Attributes, ParallelFile, TRANSFER_VARIABLE};
pub use lineplot::{plot_lines, LinePlot, Series};
pub use markers::{GatheredMarkers, MarkerData, MarkerQuantity};
pub use picture::{gather_arrows, plot_cell_field};
pub use resume::read_layout;
pub use series::{snapshot_name, write_atomic, OutputSeries, XDMF_NAME};
pub use snapshot::{
    stagger_name, write_snapshot, FieldData, ParticleRecord, RunInfo, Snapshot, SnapshotLayout,
};
pub use xdmf::{xdmf_document, SeriesEntry};

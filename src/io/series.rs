//! A time series of snapshots in one directory, with its XDMF index kept current.
//!
//! ```text
//!   DIR/fields_000000.h5, fields_000001.h5, ...   one file per output time (see snapshot)
//!   DIR/fields.xmf                                 XDMF over all of them (open in ParaView)
//! ```
//!
//! Both are replaced atomically (written as `.tmp`, then renamed by rank 0), so a reader or a
//! crash never sees a half-written file, and `fields.xmf` only lists finished files.

use super::error::OutputError;
use super::h5file::temporary_path;
use super::resume::read_layout;
use super::snapshot::{write_snapshot, RunInfo, Snapshot, SnapshotLayout};
use super::xdmf::{xdmf_document, SeriesEntry};
use crate::grid::Grid;
use decomposition::Comm;
use std::path::{Path, PathBuf};

/// Writer of `DIR/fields_NNNNNN.h5` and `DIR/fields.xmf`.
#[derive(Debug, Clone)]
pub struct OutputSeries {
    dir: PathBuf,
    grid: Grid,
    run: RunInfo,
    entries: Vec<SeriesEntry>,
}

/// Name of the XDMF index in a series directory.
pub const XDMF_NAME: &str = "fields.xmf";

/// File name of snapshot `index`.
pub fn snapshot_name(index: usize) -> String {
    format!("fields_{index:06}.h5")
}

impl OutputSeries {
    /// Starts a series in `dir` (created if missing). Collective.
    pub fn new(comm: &Comm, dir: &Path, grid: &Grid, run: RunInfo) -> Result<Self, OutputError> {
        let made = if comm.is_root() {
            std::fs::create_dir_all(dir).map_err(|e| OutputError::io("create directory", dir, e))
        } else {
            Ok(())
        };
        comm.agree(made, || {
            OutputError::OtherRank(format!("creating {}", dir.display()))
        })?;
        Ok(Self {
            dir: dir.to_path_buf(),
            grid: grid.clone(),
            run,
            entries: Vec::new(),
        })
    }

    /// Continues the series in `dir` after a restart from simulated time `time`: the files
    /// `fields_000000.h5, ...` with output times up to `time` stay in the index (their layouts
    /// read back from the files); later files are dropped from it and are overwritten by the
    /// next steps, so the directory ends up as an uninterrupted run's. Collective.
    pub fn resume(
        comm: &Comm,
        dir: &Path,
        grid: &Grid,
        run: RunInfo,
        time: f64,
    ) -> Result<Self, OutputError> {
        let mut series = Self::new(comm, dir, grid, run)?;
        // Every rank reads the (small) metadata itself: no state to broadcast.
        let mut read = Ok(());
        for index in 0.. {
            let name = snapshot_name(index);
            let path = dir.join(&name);
            if !path.exists() {
                break;
            }
            match read_layout(&path) {
                Ok(layout) if layout.time <= time => {
                    series.entries.push(SeriesEntry { file: name, layout })
                }
                Ok(_) => break,
                Err(e) => {
                    read = Err(e);
                    break;
                }
            }
        }
        comm.agree(read, || {
            OutputError::OtherRank(format!("reading the series in {}", dir.display()))
        })?;
        series.write_index(comm)?;
        Ok(series)
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The files written so far, in time order.
    pub fn entries(&self) -> &[SeriesEntry] {
        &self.entries
    }

    /// Writes the next snapshot and rewrites `fields.xmf`. Collective; returns the file path.
    pub fn write_step(&mut self, comm: &Comm, snap: &Snapshot) -> Result<PathBuf, OutputError> {
        if let Some(last) = self.entries.last() {
            // A NaN time compares as unordered and is refused too.
            if snap.time.partial_cmp(&last.layout.time) != Some(std::cmp::Ordering::Greater) {
                return Err(OutputError::invalid(format!(
                    "output time {} s does not follow the previous output time {} s",
                    snap.time, last.layout.time
                )));
            }
        }
        let name = snapshot_name(self.entries.len());
        let path = self.dir.join(&name);
        let layout: SnapshotLayout = write_snapshot(comm, &path, &self.grid, &self.run, snap)?;
        self.entries.push(SeriesEntry { file: name, layout });
        self.write_index(comm)?;
        Ok(path)
    }

    /// Rewrites `fields.xmf` over the current entries (rank 0, atomically). Collective.
    fn write_index(&self, comm: &Comm) -> Result<(), OutputError> {
        let xmf = self.dir.join(XDMF_NAME);
        let written = if comm.is_root() {
            write_atomic(&xmf, xdmf_document(&self.entries).as_bytes())
        } else {
            Ok(())
        };
        comm.agree(written, || {
            OutputError::OtherRank(format!("writing {}", xmf.display()))
        })
    }
}

/// Writes `bytes` to `path` through `path.tmp` and a rename (one process).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let tmp = temporary_path(path);
    std::fs::write(&tmp, bytes).map_err(|e| OutputError::io("write", &tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        OutputError::io("rename the finished file to", path, e)
    })
}

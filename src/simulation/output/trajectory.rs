//! `trajectories.csv`: particle states over time in long format, one row per particle per
//! output time, SI units:
//!
//! ```text
//! time,particle,x,y,angle,vx,vy,omega,fx,fy,torque
//! 0,0,6.722e-5,6.722e-5,0,...
//! ```
//!
//! `particle` counts from 0 in scene order. Numbers are printed with Rust's shortest
//! round-trip formatting, so the file reproduces the f64 values exactly and is identical for
//! identical states. Rank 0 writes; rows are flushed at every output time so a crash loses at
//! most the time being written.

use super::error::OutputError;
use super::snapshot::ParticleRecord;
use decomposition::Comm;
use std::fs::File;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

/// The exact header line.
pub const TRAJECTORY_HEADER: &str = "time,particle,x,y,angle,vx,vy,omega,fx,fy,torque";

/// Appends rows to `trajectories.csv` (rank 0 only; the other ranks hold no file).
#[derive(Debug)]
pub struct TrajectoryCsv {
    path: PathBuf,
    file: Option<File>,
}

impl TrajectoryCsv {
    /// Creates (truncates) the file and writes the header. Collective.
    pub fn create(comm: &Comm, path: &Path) -> Result<Self, OutputError> {
        Self::open(comm, path, None)
    }

    /// Reopens the file after a restart from time `time`: rows of later times are dropped
    /// (rewritten atomically), so continuing gives the uninterrupted run's file. Collective.
    pub fn resume(comm: &Comm, path: &Path, time: f64) -> Result<Self, OutputError> {
        Self::open(comm, path, Some(time))
    }

    fn open(comm: &Comm, path: &Path, keep_until: Option<f64>) -> Result<Self, OutputError> {
        let opened = if comm.is_root() {
            Self::open_root(path, keep_until).map(Some)
        } else {
            Ok(None)
        };
        let failed = comm.any(opened.is_err());
        match opened {
            Err(e) => Err(e),
            Ok(_) if failed => Err(OutputError::OtherRank(format!(
                "opening {}",
                path.display()
            ))),
            Ok(file) => Ok(Self {
                path: path.to_path_buf(),
                file,
            }),
        }
    }

    fn open_root(path: &Path, keep_until: Option<f64>) -> Result<File, OutputError> {
        let mut text = format!("{TRAJECTORY_HEADER}\n");
        if let Some(t) = keep_until {
            let old = File::open(path).map_err(|e| OutputError::io("open", path, e))?;
            for (n, line) in BufReader::new(old).lines().enumerate().skip(1) {
                let line = line.map_err(|e| OutputError::io("read", path, e))?;
                let time: f64 = line
                    .split(',')
                    .next()
                    .and_then(|v| v.parse().ok())
                    .ok_or_else(|| {
                        OutputError::invalid(format!(
                            "{} line {}: no time in the first column",
                            path.display(),
                            n + 1
                        ))
                    })?;
                if time <= t {
                    text.push_str(&line);
                    text.push('\n');
                }
            }
        }
        super::series::write_atomic(path, text.as_bytes())?;
        std::fs::OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(|e| OutputError::io("open", path, e))
    }

    /// Appends one row per particle at `time` (rank 0 writes; call on every rank).
    pub fn append(&mut self, time: f64, particles: &[ParticleRecord]) -> Result<(), OutputError> {
        let Some(file) = self.file.as_mut() else {
            return Ok(());
        };
        let mut rows = String::new();
        for (k, p) in particles.iter().enumerate() {
            let v = [
                p.center[0],
                p.center[1],
                p.angle,
                p.velocity[0],
                p.velocity[1],
                p.angular_velocity,
                p.force[0],
                p.force[1],
                p.torque,
            ];
            rows.push_str(&format!("{time:?},{k}"));
            for x in v {
                rows.push_str(&format!(",{x:?}"));
            }
            rows.push('\n');
        }
        file.write_all(rows.as_bytes())
            .and_then(|()| file.flush())
            .map_err(|e| OutputError::io("append to", &self.path, e))
    }
}

//! Reading a checkpoint back by slab, on any rank count, trusting nothing unverified.
//!
//! ```text
//!   rank 0      size, preamble (FNV-1a), header (FNV-1a, structure) ── agree ── broadcast
//!   every rank  for each grid array: its slab of columns, widened to whole chunks
//!                 (at most one chunk more on each side), every chunk's sum and every
//!                 value's finiteness checked; point arrays whole; close ── agree
//! ```
//!
//! The slabs of all ranks cover every array, so together the ranks check every chunk; a
//! fault one rank finds is agreed on ([`Comm::agree_reason`]), so every rank gives up on
//! that file together and the caller may try an older one. No rank holds more than its slab
//! plus two chunks of any grid array.

use super::checksum::{chunk_sum, CHUNK};
use super::contents::{Restored, SlabValues};
use super::format::{decode_values, ArrayEntry, ArrayKind, Header, Preamble, PREAMBLE};
use super::CheckpointError;
use decomposition::{Comm, Partition, SharedFile};
use std::ops::Range;
use std::path::{Path, PathBuf};

/// A checkpoint read back on this rank: the header and this rank's part of the arrays.
#[derive(Debug, Clone, PartialEq)]
pub struct Checkpoint {
    pub path: PathBuf,
    pub header: Header,
    pub data: Restored,
}

/// A checkpoint file open on every rank, its header verified.
pub struct CheckpointFile<'c> {
    file: SharedFile<'c>,
    path: PathBuf,
    header: Header,
}

/// Values `[a, b)` of `entry`, covering whole chunks (b may be the array's end), verified:
/// every chunk's sum, and every value finite where the entry says so.
fn verify(entry: &ArrayEntry, a: usize, values: &[f64]) -> Result<(), String> {
    let sums = entry.sums();
    let b = a + values.len();
    let first = a / CHUNK;
    for (c, &sum) in sums.iter().enumerate().take(b.div_ceil(CHUNK)).skip(first) {
        let (lo, hi) = (c * CHUNK, ((c + 1) * CHUNK).min(entry.len()));
        if chunk_sum(lo, &values[lo - a..hi - a]) != sum {
            return Err(format!(
                "array {}, chunk {c} (values {lo}..{hi}): checksum mismatch",
                entry.name
            ));
        }
    }
    if entry.finite {
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            return Err(format!(
                "array {}: value {} is not finite",
                entry.name,
                a + k
            ));
        }
    }
    Ok(())
}

/// `want` widened to whole chunks of an array of `len` values.
fn aligned(want: &Range<usize>, len: usize) -> Range<usize> {
    (want.start / CHUNK) * CHUNK..(want.end.div_ceil(CHUNK) * CHUNK).min(len)
}

/// The x-point columns of a grid array of `nx` x-points that `rank` owns on `cells`: its
/// cells, and the last rank also the point past the last cell (a non-periodic x-face array),
/// as [`decomposition::Layout`] assigns them.
fn columns(cells: &Partition, rank: usize, nx: usize, name: &str) -> Result<Range<usize>, String> {
    let n = cells.columns();
    if nx != n && nx != n + 1 {
        return Err(format!(
            "array {name} has {nx} columns of points; the grid has {n} columns of cells"
        ));
    }
    let r = cells.range(rank);
    let end = if rank + 1 == cells.ranks() { nx } else { r.end };
    Ok(r.start..end)
}

impl<'c> CheckpointFile<'c> {
    /// Opens `path` on every rank and verifies its preamble and header (rank 0 reads them
    /// and broadcasts the header). Collective; the outcome is the same on every rank.
    pub fn open(comm: &'c Comm, path: &Path) -> Result<Self, CheckpointError> {
        let unusable = |reason: String| CheckpointError::Unusable {
            path: path.to_path_buf(),
            reason,
        };
        let file = SharedFile::open(comm, path).map_err(|e| e.message);
        let file = comm.agree_reason(file).map_err(unusable)?;
        let local = if comm.is_root() {
            read_header(&file)
        } else {
            Ok(Vec::new())
        };
        let bytes = match comm.agree_reason(local) {
            Ok(b) => b,
            Err(e) => {
                let _ = file.close();
                return Err(unusable(e));
            }
        };
        let bytes = comm.broadcast_bytes(0, &bytes);
        // Rank 0 has checked these very bytes.
        let header: Header = serde_json::from_slice(&bytes).expect("a checked header");
        Ok(Self {
            file,
            path: path.to_path_buf(),
            header,
        })
    }

    pub fn header(&self) -> &Header {
        &self.header
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Closes the file without reading the arrays. Collective.
    pub fn close(self) {
        let _ = self.file.close();
    }

    /// Reads this rank's part of every array for a run whose grid columns are split as
    /// `cells` (its slab of each grid array, every point), verifying each, and closes the
    /// file. Collective; the outcome is the same on every rank.
    pub fn load(self, comm: &Comm, cells: &Partition) -> Result<Checkpoint, CheckpointError> {
        let local = self.read_arrays(comm.rank(), cells);
        let closed = self.file.close().map_err(|e| e.to_string());
        let data = comm
            .agree_reason(local.and_then(|d| closed.map(|()| d)))
            .map_err(|reason| CheckpointError::Unusable {
                path: self.path.clone(),
                reason,
            })?;
        Ok(Checkpoint {
            path: self.path,
            header: self.header,
            data,
        })
    }

    fn read_range(&self, entry: &ArrayEntry, want: Range<usize>) -> Result<Vec<f64>, String> {
        let span = aligned(&want, entry.len());
        let mut bytes = vec![0u8; 8 * span.len()];
        self.file
            .read_at(entry.offset + 8 * span.start as u64, &mut bytes)
            .map_err(|e| e.to_string())?;
        let values = decode_values(&bytes);
        verify(entry, span.start, &values)?;
        Ok(values[want.start - span.start..want.end - span.start].to_vec())
    }

    fn read_arrays(&self, rank: usize, cells: &Partition) -> Result<Restored, String> {
        let mut out = Restored {
            replicated: self.header.replicated.clone(),
            ..Restored::default()
        };
        for e in &self.header.arrays {
            match e.kind {
                ArrayKind::Grid => {
                    let [nx, ny] = e.shape;
                    let cols = columns(cells, rank, nx, &e.name)?;
                    let values = self.read_range(e, cols.start * ny..cols.end * ny)?;
                    out.grids.insert(
                        e.name.clone(),
                        SlabValues {
                            shape: e.shape,
                            columns: cols,
                            values,
                        },
                    );
                }
                ArrayKind::Points => {
                    let values = self.read_range(e, 0..e.len())?;
                    out.points.insert(e.name.clone(), (e.shape[1], values));
                }
            }
        }
        Ok(out)
    }
}

/// The checked header bytes of an open file (rank 0).
fn read_header(file: &SharedFile) -> Result<Vec<u8>, String> {
    let size = file.size().map_err(|e| e.to_string())?;
    let mut pre = vec![0u8; (size as usize).min(PREAMBLE)];
    file.read_at(0, &mut pre).map_err(|e| e.to_string())?;
    let p = Preamble::decode(&pre, size)?;
    let mut bytes = vec![0u8; p.header_len as usize];
    file.read_at(p.header_offset, &mut bytes)
        .map_err(|e| e.to_string())?;
    Header::decode(&bytes, &p)?;
    Ok(bytes)
}

/// Verifies a whole checkpoint file on this process alone (no MPI; it holds every array at
/// once, so it is for tools and tests, not for runs) and returns its header.
pub fn verify_file(path: &Path) -> Result<Header, CheckpointError> {
    let unusable = |reason: String| CheckpointError::Unusable {
        path: path.to_path_buf(),
        reason,
    };
    let bytes = std::fs::read(path).map_err(|e| unusable(e.to_string()))?;
    verify_bytes(&bytes).map_err(unusable)
}

/// [`verify_file`] of the file's bytes: the checks a run makes, all of them, on one process.
pub fn verify_bytes(bytes: &[u8]) -> Result<Header, String> {
    let size = bytes.len() as u64;
    let p = Preamble::decode(&bytes[..bytes.len().min(PREAMBLE)], size)?;
    let h = Header::decode(&bytes[p.header_offset as usize..], &p)?;
    for e in &h.arrays {
        let at = e.offset as usize;
        verify(e, 0, &decode_values(&bytes[at..at + 8 * e.len()]))?;
    }
    Ok(h)
}

/// Step of a checkpoint file name (`checkpoint_NNNNNNNN.bin`).
fn step_of(path: &Path) -> Option<u64> {
    let name = path.file_name()?.to_str()?;
    name.strip_prefix("checkpoint_")?
        .strip_suffix(".bin")?
        .parse()
        .ok()
}

/// The checkpoint files of `dir`, newest (highest step) first.
pub fn list(dir: &Path) -> Result<Vec<PathBuf>, CheckpointError> {
    let entries = std::fs::read_dir(dir).map_err(|e| CheckpointError::Unusable {
        path: dir.to_path_buf(),
        reason: e.to_string(),
    })?;
    let mut found: Vec<(u64, PathBuf)> = entries
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter_map(|p| step_of(&p).map(|s| (s, p)))
        .collect();
    found.sort_by_key(|(s, _)| std::cmp::Reverse(*s));
    Ok(found.into_iter().map(|(_, p)| p).collect())
}

/// [`list`] on rank 0, shared with every rank (one view of a shared directory).
pub fn list_agreed(comm: &Comm, dir: &Path) -> Result<Vec<PathBuf>, CheckpointError> {
    let local = if comm.is_root() {
        list(dir).map_err(|e| e.to_string())
    } else {
        Ok(Vec::new())
    };
    let paths = comm
        .agree_reason(local)
        .map_err(|reason| CheckpointError::Unusable {
            path: dir.to_path_buf(),
            reason,
        })?;
    let text: Vec<String> = paths
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    let text = comm.broadcast_bytes(0, text.join("\n").as_bytes());
    let text = String::from_utf8_lossy(&text);
    Ok(text
        .split('\n')
        .filter(|s| !s.is_empty())
        .map(PathBuf::from)
        .collect())
}

#[cfg(test)]
mod tests {
    use super::super::checksum::fnv1a;
    use super::super::format::{encode_values, Schedule, FORMAT, VERSION};
    use super::*;
    use std::collections::BTreeMap;

    /// A whole checkpoint file holding one grid array `values` (3 x-columns) with checksums
    /// that match them, whatever they are: what a writer that skipped its own checks leaves.
    fn file(values: &[f64], replicated: BTreeMap<String, Vec<f64>>) -> Vec<u8> {
        let sums = (0..values.len().div_ceil(CHUNK))
            .map(|c| {
                let hi = ((c + 1) * CHUNK).min(values.len());
                format!("{:016x}", chunk_sum(c * CHUNK, &values[c * CHUNK..hi]))
            })
            .collect();
        let header = Header {
            format: FORMAT.into(),
            version: VERSION,
            time: 0.5,
            step: 7,
            schedule: Schedule {
                end: 1.0,
                output_every: 0.1,
                checkpoint_every: Some(0.5),
                next_output: 6,
                outputs: 6,
                next_checkpoint: 2,
            },
            ranks: 1,
            scene: "[domain]".into(),
            replicated,
            arrays: vec![ArrayEntry {
                name: "force.phi".into(),
                kind: ArrayKind::Grid,
                stagger: Some("cell".into()),
                shape: [3, values.len() / 3],
                offset: PREAMBLE as u64,
                chunk: CHUNK,
                checksums: sums,
                finite: true,
            }],
        };
        let json = serde_json::to_vec(&header).unwrap();
        let offset = (PREAMBLE + 8 * values.len()) as u64;
        let pre = Preamble {
            header_offset: offset,
            header_len: json.len() as u64,
            header_sum: fnv1a(&json),
        };
        let mut bytes = pre.encode().to_vec();
        bytes.extend(encode_values(values));
        bytes.extend(json);
        bytes
    }

    /// Checksums prove that the bytes are those written, not that the values are usable:
    /// a non-finite value is refused in a distributed array and in a replicated one.
    #[test]
    fn a_non_finite_value_is_refused_even_with_matching_checksums() {
        let values: Vec<f64> = (0..3 * 5000).map(|i| i as f64 * 0.25).collect();
        let states = || BTreeMap::from([("bodies.state".to_string(), vec![1.0, 2.0, 0.0])]);
        let h = verify_bytes(&file(&values, states())).expect("an intact file");
        assert_eq!((h.step, h.arrays[0].checksums.len()), (7, 4));
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut v = values.clone();
            v[9000] = bad;
            let e = verify_bytes(&file(&v, states())).unwrap_err();
            assert_eq!(e, "array force.phi: value 9000 is not finite");
        }
        let mut r = states();
        r.insert("stepper.next_step".into(), vec![f64::INFINITY]);
        let e = verify_bytes(&file(&values, r)).unwrap_err();
        assert!(e.contains("not valid") || e.contains("non-finite"), "{e}");
    }

    /// The header's times read back to the bit: a restart compares them with output times
    /// `k · every` (19 · 0.05 = 0.9500000000000001 came back one ulp low with serde_json's
    /// default float parsing, and a restart dropped that output's rows).
    #[test]
    fn header_times_read_back_bitwise() {
        let bytes = file(&[1.0, 2.0, 3.0], BTreeMap::new());
        let mut h = verify_bytes(&bytes).unwrap();
        for k in 0..400u64 {
            h.time = k as f64 * 0.05;
            h.schedule.end = 0.05 * (1.0 + k as f64 / 7.0);
            let back: Header = serde_json::from_slice(&serde_json::to_vec(&h).unwrap()).unwrap();
            assert_eq!(back.time.to_bits(), h.time.to_bits(), "{k}");
            assert_eq!(back.schedule.end.to_bits(), h.schedule.end.to_bits(), "{k}");
        }
    }
}

//! Writing a checkpoint collectively: every rank writes its own byte ranges of one file
//! (its slab of each grid array, the points it owns), the chunk sums are added up across
//! the ranks, and rank 0 writes the header and the preamble.
//!
//! ```text
//!   all ranks   check finite ─ agree ─ create NAME.tmp ─ write own ranges ─ Σ chunk sums
//!   rank 0                                                      header, preamble
//!   all ranks   set_size ─ sync ─ close ─ agree ─ (rank 0) rename NAME.tmp → NAME, sync dir
//! ```
//!
//! A crash at any moment leaves at most `NAME.tmp` (never read, overwritten by the next
//! write of that name): the newest complete checkpoint stays as it was.

use super::checksum::{add_terms, chunks, CHUNK};
use super::contents::{SaveSet, Saved};
use super::format::{
    encode_values, ArrayEntry, ArrayKind, Header, Preamble, Schedule, FORMAT, PREAMBLE, VERSION,
};
use super::CheckpointError;
use crate::io::snapshot::stagger_name;
use crate::io::temporary_path;
use decomposition::{Comm, SharedFile};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The run's position at the checkpoint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stamp {
    pub time: f64,
    pub step: u64,
    pub schedule: Schedule,
}

/// The file name of the checkpoint of step `step`.
pub fn file_name(step: u64) -> String {
    format!("checkpoint_{step:08}.bin")
}

/// One distributed array's part on this rank: (first value index, values) ranges.
struct Part {
    entry: ArrayEntry,
    ranges: Vec<(usize, Vec<f64>)>,
    /// Whether this rank's ranges go in one collective call (a grid slab).
    collective: bool,
}

/// The replicated arrays by name, and this rank's parts of the distributed ones.
type Plan = (BTreeMap<String, Vec<f64>>, Vec<Part>);

/// Lays out the arrays of `set` (the same on every rank) and this rank's parts of them.
fn plan(set: &SaveSet) -> Result<Plan, String> {
    let mut replicated = BTreeMap::new();
    let mut parts = Vec::new();
    let mut at = PREAMBLE as u64;
    for (name, saved) in &set.entries {
        let (kind, stagger, shape, ranges, collective) = match saved {
            Saved::Replicated(v) => {
                if replicated.insert(name.clone(), v.clone()).is_some() {
                    return Err(format!("array {name} saved twice"));
                }
                continue;
            }
            Saved::Grid(f) => {
                let l = f.layout();
                let x0 = l.owned_x().start;
                let range = (x0 * l.ny, f.owned_values());
                (
                    ArrayKind::Grid,
                    Some(stagger_name(l.stagger).to_string()),
                    [l.nx, l.ny],
                    vec![range],
                    true,
                )
            }
            Saved::Points(p) => {
                if p.components == 0 {
                    return Err(format!("points of {name}: no components"));
                }
                let mut next = 0;
                for (first, v) in &p.runs {
                    let n = v.len() / p.components;
                    if *first < next || first + n > p.count || v.len() % p.components != 0 {
                        return Err(format!(
                            "points of {name}: runs out of order or beyond its {} points",
                            p.count
                        ));
                    }
                    next = first + n;
                }
                let ranges = p
                    .runs
                    .iter()
                    .map(|(first, v)| (first * p.components, v.clone()))
                    .collect();
                (
                    ArrayKind::Points,
                    None,
                    [p.count, p.components],
                    ranges,
                    false,
                )
            }
        };
        let len = shape[0] * shape[1];
        let entry = ArrayEntry {
            name: name.clone(),
            kind,
            stagger,
            shape,
            offset: at,
            chunk: CHUNK,
            checksums: Vec::new(),
            finite: true,
        };
        at += 8 * len as u64;
        parts.push(Part {
            entry,
            ranges,
            collective,
        });
    }
    Ok((replicated, parts))
}

/// Checks that must pass on every rank before a byte is written: finite values, and every
/// value of each distributed array written by exactly one rank (counted across the ranks).
fn check(
    comm: &Comm,
    replicated: &BTreeMap<String, Vec<f64>>,
    parts: &[Part],
) -> Result<(), String> {
    let mut bad = None;
    for (name, v) in replicated {
        if !v.iter().all(|x| x.is_finite()) {
            bad.get_or_insert_with(|| format!("array {name} holds a non-finite value"));
        }
    }
    for p in parts {
        if !p
            .ranges
            .iter()
            .all(|(_, v)| v.iter().all(|x| x.is_finite()))
        {
            bad.get_or_insert_with(|| format!("array {} holds a non-finite value", p.entry.name));
        }
    }
    let local = bad.map_or(Ok(()), Err);
    comm.agree_reason(local)?;
    for p in parts {
        let mine: usize = p.ranges.iter().map(|(_, v)| v.len()).sum();
        let all = comm.sum_u64(mine as u64);
        if all != p.entry.len() as u64 {
            return Err(format!(
                "array {}: the ranks hold {all} of its {} values",
                p.entry.name,
                p.entry.len()
            ));
        }
    }
    Ok(())
}

/// Writes the checkpoint of `stamp` into `dir`, collectively; returns its path. `scene` is
/// the scene text the run was started with.
pub fn write(
    comm: &Comm,
    dir: &Path,
    stamp: &Stamp,
    scene: &str,
    set: &SaveSet,
) -> Result<PathBuf, CheckpointError> {
    let path = dir.join(file_name(stamp.step));
    let tmp = temporary_path(&path);
    let fail = |reason: String| CheckpointError::Write {
        path: path.clone(),
        reason,
    };
    let (replicated, mut parts) = plan(set).map_err(fail)?;
    check(comm, &replicated, &parts).map_err(fail)?;
    let file = SharedFile::create(comm, &tmp).map_err(|e| e.to_string());
    let file = comm.agree_reason(file).map_err(fail)?;
    // From here every rank makes every collective call, whatever failed on it; the first
    // error of each rank is agreed on after the close.
    let mut first: Result<(), String> = Ok(());
    let mut keep = |r: Result<(), decomposition::FileError>| {
        if let (Err(e), Ok(())) = (r, &first) {
            first = Err(e.to_string());
        }
    };
    let mut sums = Vec::new();
    for p in &parts {
        let mut own = vec![0u64; chunks(p.entry.len())];
        for (at, values) in &p.ranges {
            add_terms(&mut own, *at, values);
        }
        sums.extend(own);
        if p.collective {
            let (at, values) = p.ranges.first().map_or((0, &[][..]), |(a, v)| (*a, &v[..]));
            keep(file.write_at_all(p.entry.offset + 8 * at as u64, &encode_values(values)));
        } else {
            for (at, values) in &p.ranges {
                keep(file.write_at(p.entry.offset + 8 * *at as u64, &encode_values(values)));
            }
        }
    }
    let sums = comm.wrapping_sums(&sums);
    let mut k = 0;
    for p in &mut parts {
        let n = chunks(p.entry.len());
        p.entry.checksums = sums[k..k + n].iter().map(|s| format!("{s:016x}")).collect();
        k += n;
    }
    let header_offset = parts.last().map_or(PREAMBLE as u64, |p| {
        p.entry.offset + 8 * p.entry.len() as u64
    });
    let header = Header {
        format: FORMAT.into(),
        version: VERSION,
        time: stamp.time,
        step: stamp.step,
        schedule: stamp.schedule,
        ranks: comm.size(),
        scene: scene.to_string(),
        replicated,
        arrays: parts.into_iter().map(|p| p.entry).collect(),
    };
    let json = serde_json::to_vec_pretty(&header).expect("the header serialises");
    if comm.is_root() {
        let pre = Preamble {
            header_offset,
            header_len: json.len() as u64,
            header_sum: super::checksum::fnv1a(&json),
        };
        keep(file.write_at(header_offset, &json));
        keep(file.write_at(0, &pre.encode()));
    }
    keep(file.set_size(header_offset + json.len() as u64));
    keep(file.sync());
    keep(file.close());
    comm.agree_reason(first).map_err(fail)?;
    let renamed = if comm.is_root() {
        std::fs::rename(&tmp, &path)
            .and_then(|()| sync_directory(dir))
            .map_err(|e| format!("renaming {} to it: {e}", tmp.display()))
    } else {
        Ok(())
    };
    comm.agree_reason(renamed).map_err(fail)?;
    Ok(path)
}

/// Makes a rename in `dir` durable (POSIX: fsync of the directory).
fn sync_directory(dir: &Path) -> std::io::Result<()> {
    let d = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    std::fs::File::open(d)?.sync_all()
}

//! Checkpoints: everything a run needs to continue bitwise as if never stopped.
//!
//! File `checkpoint_NNNNNNNN.bin` (N = step count), written by rank 0 only:
//!
//! ```text
//!   b"DEPSIMCK" | u32 format version | u64 header length | JSON header | f64 arrays (LE)
//! ```
//!
//! The JSON header holds the time, step, next dt, the scene's fingerprint and the name and
//! length of each array (particle states, solver warm-start fields as global arrays, so a
//! restart may use another rank count). Writes go to a `.tmp` file that is synced and then
//! renamed, so a crash mid-write never spoils the last good checkpoint. Reading checks the
//! magic, the version, the scene fingerprint and every length, and says which is wrong.

use serde::{Deserialize, Serialize};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

const MAGIC: &[u8; 8] = b"DEPSIMCK";
pub const VERSION: u32 = 1;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header {
    pub time: f64,
    pub step: u64,
    pub next_dt: f64,
    /// Index of the next output time (`index x every`) and next checkpoint time.
    pub next_output: u64,
    pub next_checkpoint: u64,
    /// FNV-1a hash of the scene text, hex.
    pub scene: String,
    pub arrays: Vec<(String, usize)>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Checkpoint {
    pub header: Header,
    pub arrays: Vec<Vec<f64>>,
}

#[derive(Debug)]
pub enum CheckpointError {
    Io(PathBuf, std::io::Error),
    NotACheckpoint(PathBuf),
    Version { path: PathBuf, found: u32 },
    OtherScene { path: PathBuf },
    Truncated { path: PathBuf, what: String },
    NoCheckpoint(PathBuf),
}

impl std::fmt::Display for CheckpointError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Io(p, e) => write!(f, "checkpoint {}: {e}", p.display()),
            Self::NotACheckpoint(p) => write!(f, "{} is not a depsim checkpoint", p.display()),
            Self::Version { path, found } => write!(
                f,
                "checkpoint {} has format version {found}; this depsim reads version {VERSION}",
                path.display()
            ),
            Self::OtherScene { path } => {
                write!(f, "checkpoint {} was written for a different scene; restart with the scene it came from", path.display())
            }
            Self::Truncated { path, what } => write!(
                f,
                "checkpoint {} is truncated or corrupt ({what})",
                path.display()
            ),
            Self::NoCheckpoint(d) => write!(f, "no checkpoint_*.bin in {}", d.display()),
        }
    }
}

impl std::error::Error for CheckpointError {}

/// Stable 64-bit FNV-1a fingerprint of a scene text.
pub fn fingerprint(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

impl Checkpoint {
    /// Writes atomically into `dir`; returns the final path.
    pub fn write(&self, dir: &Path) -> Result<PathBuf, CheckpointError> {
        let path = dir.join(format!("checkpoint_{:08}.bin", self.header.step));
        let tmp = path.with_extension("bin.tmp");
        let io = |e| CheckpointError::Io(tmp.clone(), e);
        let header = serde_json::to_vec(&self.header).expect("header serialises");
        let mut buf = Vec::with_capacity(
            24 + header.len() + 8 * self.arrays.iter().map(Vec::len).sum::<usize>(),
        );
        buf.extend_from_slice(MAGIC);
        buf.extend_from_slice(&VERSION.to_le_bytes());
        buf.extend_from_slice(&(header.len() as u64).to_le_bytes());
        buf.extend_from_slice(&header);
        for a in &self.arrays {
            for v in a {
                buf.extend_from_slice(&v.to_le_bytes());
            }
        }
        let mut f = std::fs::File::create(&tmp).map_err(io)?;
        f.write_all(&buf).map_err(io)?;
        f.sync_all().map_err(io)?;
        std::fs::rename(&tmp, &path).map_err(|e| CheckpointError::Io(path.clone(), e))?;
        Ok(path)
    }

    /// Reads and checks a checkpoint written for the scene with fingerprint `scene`.
    pub fn read(path: &Path, scene: &str) -> Result<Self, CheckpointError> {
        let mut bytes = Vec::new();
        std::fs::File::open(path)
            .and_then(|mut f| f.read_to_end(&mut bytes))
            .map_err(|e| CheckpointError::Io(path.to_path_buf(), e))?;
        let p = || path.to_path_buf();
        let truncated = |what: &str| CheckpointError::Truncated {
            path: p(),
            what: what.into(),
        };
        if bytes.len() < 20 || &bytes[..8] != MAGIC {
            return Err(CheckpointError::NotACheckpoint(p()));
        }
        let version = u32::from_le_bytes(bytes[8..12].try_into().unwrap());
        if version != VERSION {
            return Err(CheckpointError::Version {
                path: p(),
                found: version,
            });
        }
        let hlen = u64::from_le_bytes(bytes[12..20].try_into().unwrap()) as usize;
        let hbytes = bytes
            .get(20..20usize.saturating_add(hlen))
            .ok_or_else(|| truncated("header"))?;
        let header: Header =
            serde_json::from_slice(hbytes).map_err(|e| truncated(&format!("header: {e}")))?;
        if header.scene != scene {
            return Err(CheckpointError::OtherScene { path: p() });
        }
        let mut at = 20 + hlen;
        let mut arrays = Vec::with_capacity(header.arrays.len());
        for (name, len) in &header.arrays {
            let end = len
                .checked_mul(8)
                .and_then(|n| n.checked_add(at))
                .filter(|&e| e <= bytes.len());
            let end = end.ok_or_else(|| truncated(&format!("array {name}")))?;
            arrays.push(
                bytes[at..end]
                    .chunks_exact(8)
                    .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
                    .collect(),
            );
            at = end;
        }
        if at != bytes.len() {
            return Err(truncated("trailing bytes"));
        }
        Ok(Self { header, arrays })
    }

    /// The array called `name`.
    pub fn array(&self, name: &str) -> Option<&[f64]> {
        self.header
            .arrays
            .iter()
            .position(|(n, _)| n == name)
            .map(|i| self.arrays[i].as_slice())
    }

    /// The checkpoint with the highest step in `dir`.
    pub fn newest(dir: &Path) -> Result<PathBuf, CheckpointError> {
        let entries =
            std::fs::read_dir(dir).map_err(|e| CheckpointError::Io(dir.to_path_buf(), e))?;
        let step = |p: &Path| -> Option<u64> {
            let name = p.file_name()?.to_str()?;
            name.strip_prefix("checkpoint_")?
                .strip_suffix(".bin")?
                .parse()
                .ok()
        };
        entries
            .filter_map(Result::ok)
            .map(|e| e.path())
            .filter_map(|p| step(&p).map(|s| (s, p)))
            .max_by_key(|(s, _)| *s)
            .map(|(_, p)| p)
            .ok_or_else(|| CheckpointError::NoCheckpoint(dir.to_path_buf()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(step: u64) -> Checkpoint {
        Checkpoint {
            header: Header {
                time: 0.25,
                step,
                next_dt: 0.01,
                next_output: 3,
                next_checkpoint: 1,
                scene: fingerprint("scene text"),
                arrays: vec![("states".into(), 3), ("phi".into(), 2)],
            },
            arrays: vec![vec![1.0, -2.5e-7, f64::MIN_POSITIVE], vec![3.0, 4.0]],
        }
    }

    /// The header's times must read back to the bit: a restart compares them with output
    /// times `k · every` (0.95 = 19 · 0.05 = 0.9500000000000001 came back one ulp low with
    /// serde_json's default float parsing, and the restart dropped that output's rows).
    #[test]
    fn header_times_read_back_bitwise() {
        let dir = std::env::temp_dir().join(format!("depsim-ck-bits-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for k in 0..400u64 {
            let mut ck = sample(k);
            ck.header.time = k as f64 * 0.05;
            ck.header.next_dt = 0.05 * (1.0 + k as f64 / 7.0);
            let back = Checkpoint::read(&ck.write(&dir).unwrap(), &ck.header.scene).unwrap();
            assert_eq!(back.header.time.to_bits(), ck.header.time.to_bits(), "{k}");
            assert_eq!(back.header.next_dt.to_bits(), ck.header.next_dt.to_bits());
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn round_trip_and_every_kind_of_bad_file_is_named() {
        let dir = std::env::temp_dir().join(format!("depsim-ck-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p1 = sample(3).write(&dir).unwrap();
        let p2 = sample(12).write(&dir).unwrap();
        assert_eq!(Checkpoint::newest(&dir).unwrap(), p2);
        let fp = fingerprint("scene text");
        assert_eq!(Checkpoint::read(&p1, &fp).unwrap(), sample(3));
        assert!(matches!(
            Checkpoint::read(&p1, &fingerprint("other")),
            Err(CheckpointError::OtherScene { .. })
        ));
        let bytes = std::fs::read(&p1).unwrap();
        let cut = dir.join("cut.bin");
        std::fs::write(&cut, &bytes[..bytes.len() - 3]).unwrap();
        let e = Checkpoint::read(&cut, &fp).unwrap_err();
        assert!(
            matches!(e, CheckpointError::Truncated { .. }) && e.to_string().contains("phi"),
            "{e}"
        );
        let mut v = bytes.clone();
        v[8] = 9;
        std::fs::write(&cut, &v).unwrap();
        assert!(matches!(
            Checkpoint::read(&cut, &fp),
            Err(CheckpointError::Version { found: 9, .. })
        ));
        std::fs::write(&cut, b"hello").unwrap();
        assert!(matches!(
            Checkpoint::read(&cut, &fp),
            Err(CheckpointError::NotACheckpoint(_))
        ));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

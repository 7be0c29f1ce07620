//! The bytes of a checkpoint file: the preamble, the JSON header and the array entries it
//! describes, and the checks a reader makes on them before it trusts any offset or length.
//!
//! ```text
//!   offset 0    "DEPSIMCK"                       magic, 8 bytes
//!          8    u32  format version (2)          little-endian throughout
//!         12    u32  preamble length (48)
//!         16    u64  header offset  H
//!         24    u64  header length  L
//!         32    u64  FNV-1a of the header bytes
//!         40    u64  FNV-1a of bytes 0..40
//!         48    array 0: f64 values             each at its header `offset`, contiguous,
//!               array 1 …                       8 · shape[0] · shape[1] bytes
//!          H    JSON header, L bytes            file length = H + L exactly
//! ```
//!
//! Every byte is covered: the preamble and the header by FNV-1a, the arrays by their chunk
//! sums (stored in the header), and the length by `H + L`. The header comes last so that its
//! checksums can be those of the data all ranks wrote.

use super::checksum::{chunks, fnv1a};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

pub const MAGIC: &[u8; 8] = b"DEPSIMCK";
pub const VERSION: u32 = 2;
pub const PREAMBLE: usize = 48;
/// The header's `format` field.
pub const FORMAT: &str = "depsim checkpoint";

/// Where the output and checkpoint schedules stand: output `k` is at `min(k · output_every,
/// end)`, checkpoint `j` at `min(j · checkpoint_every, end)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Schedule {
    /// The run's end time, s.
    pub end: f64,
    pub output_every: f64,
    pub checkpoint_every: Option<f64>,
    /// Index of the next output time.
    pub next_output: u64,
    /// Outputs written so far (numbers the snapshot files).
    pub outputs: u64,
    /// Index of the next checkpoint time.
    pub next_checkpoint: u64,
}

/// How an array's values are laid out and who writes them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ArrayKind {
    /// A grid field, `shape = [x points, y points]`, x-major (`i · ny + j`): each rank writes
    /// its slab of columns, one contiguous range.
    Grid,
    /// Per-point values keyed by a global index, `shape = [points, components]`: each rank
    /// writes the points it owns.
    Points,
}

/// One distributed array of the file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArrayEntry {
    pub name: String,
    pub kind: ArrayKind,
    /// Staggering of a grid array (`cell`, `face_x`, `face_y`), for tools.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stagger: Option<String>,
    pub shape: [usize; 2],
    /// Byte offset of the first value.
    pub offset: u64,
    /// Values per checksum chunk.
    pub chunk: usize,
    /// Chunk sums, 16 hexadecimal digits each.
    pub checksums: Vec<String>,
    /// Whether every value must be finite (a reader refuses the file otherwise).
    pub finite: bool,
}

impl ArrayEntry {
    pub fn len(&self) -> usize {
        self.shape[0] * self.shape[1]
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The chunk sums as numbers (the header was checked: they parse).
    pub fn sums(&self) -> Vec<u64> {
        self.checksums
            .iter()
            .map(|s| u64::from_str_radix(s, 16).unwrap_or(0))
            .collect()
    }
}

/// The JSON header: the run's position, the scene, per-body and other small replicated
/// arrays by name, and the distributed arrays. Readers ignore fields they do not know;
/// anything a reader must understand changes [`VERSION`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header {
    pub format: String,
    pub version: u32,
    pub time: f64,
    pub step: u64,
    pub schedule: Schedule,
    /// Ranks that wrote the file (for information: any rank count reads it).
    pub ranks: usize,
    /// The scene text the run was started with.
    pub scene: String,
    /// Small arrays, the same on every rank (per-body states, the stepper's state, solver
    /// scalars), kept whole in the header.
    pub replicated: BTreeMap<String, Vec<f64>>,
    pub arrays: Vec<ArrayEntry>,
}

/// The preamble's fields.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Preamble {
    pub header_offset: u64,
    pub header_len: u64,
    pub header_sum: u64,
}

impl Preamble {
    pub fn encode(&self) -> [u8; PREAMBLE] {
        let mut b = [0u8; PREAMBLE];
        b[..8].copy_from_slice(MAGIC);
        b[8..12].copy_from_slice(&VERSION.to_le_bytes());
        b[12..16].copy_from_slice(&(PREAMBLE as u32).to_le_bytes());
        b[16..24].copy_from_slice(&self.header_offset.to_le_bytes());
        b[24..32].copy_from_slice(&self.header_len.to_le_bytes());
        b[32..40].copy_from_slice(&self.header_sum.to_le_bytes());
        let own = fnv1a(&b[..40]);
        b[40..48].copy_from_slice(&own.to_le_bytes());
        b
    }

    /// Reads and checks the first bytes of a file of `size` bytes (at most [`PREAMBLE`]).
    pub fn decode(bytes: &[u8], size: u64) -> Result<Self, String> {
        if bytes.len() < 12 || &bytes[..8] != MAGIC {
            return Err(if size < 8 {
                format!("not a depsim checkpoint ({size} bytes)")
            } else {
                "not a depsim checkpoint (no DEPSIMCK magic)".into()
            });
        }
        let version = u32::from_le_bytes(bytes[8..12].try_into().unwrap());
        if version != VERSION {
            return Err(format!(
                "format version {version}; this depsim reads version {VERSION}"
            ));
        }
        if bytes.len() < PREAMBLE {
            return Err(format!(
                "truncated: {size} bytes, shorter than its preamble"
            ));
        }
        let word = |k: usize| u64::from_le_bytes(bytes[k..k + 8].try_into().unwrap());
        if fnv1a(&bytes[..40]) != word(40) {
            return Err("preamble checksum mismatch".into());
        }
        let p = Self {
            header_offset: word(16),
            header_len: word(24),
            header_sum: word(32),
        };
        let end = p.header_offset.checked_add(p.header_len);
        if end != Some(size) {
            return Err(format!(
                "truncated or extended: {size} bytes, the preamble says {}",
                end.map_or("more than 2^64".into(), |e| e.to_string())
            ));
        }
        if p.header_offset < PREAMBLE as u64 {
            return Err("preamble places the header inside itself".into());
        }
        Ok(p)
    }
}

fn finite_all(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

impl Header {
    /// Parses the header bytes `bytes` described by `p`, and checks that its arrays tile the
    /// file between the preamble and the header exactly.
    pub fn decode(bytes: &[u8], p: &Preamble) -> Result<Self, String> {
        if fnv1a(bytes) != p.header_sum {
            return Err("header checksum mismatch".into());
        }
        let h: Header =
            serde_json::from_slice(bytes).map_err(|e| format!("header is not valid: {e}"))?;
        h.check(p.header_offset)?;
        Ok(h)
    }

    fn check(&self, header_offset: u64) -> Result<(), String> {
        if self.format != FORMAT || self.version != VERSION {
            return Err(format!(
                "header says {:?} version {}, expected {FORMAT:?} version {VERSION}",
                self.format, self.version
            ));
        }
        let s = &self.schedule;
        let positive = |x: f64| x.is_finite() && x > 0.0;
        let non_negative = |x: f64| x.is_finite() && x >= 0.0;
        if !non_negative(self.time)
            || !positive(s.end)
            || !positive(s.output_every)
            || !s.checkpoint_every.is_none_or(positive)
        {
            return Err("header holds a non-finite or negative time or interval".into());
        }
        for (name, v) in &self.replicated {
            if !finite_all(v) {
                return Err(format!("replicated array {name} holds a non-finite value"));
            }
        }
        let mut at = PREAMBLE as u64;
        let mut names = std::collections::BTreeSet::new();
        for a in &self.arrays {
            if !names.insert(a.name.as_str()) || self.replicated.contains_key(&a.name) {
                return Err(format!("array {} appears twice", a.name));
            }
            if a.offset != at {
                return Err(format!(
                    "array {} starts at byte {}, expected {at}",
                    a.name, a.offset
                ));
            }
            if a.chunk == 0 || a.chunk != super::checksum::CHUNK {
                return Err(format!("array {} has chunks of {} values", a.name, a.chunk));
            }
            if a.checksums.len() != chunks(a.len())
                || !a
                    .checksums
                    .iter()
                    .all(|c| c.len() == 16 && u64::from_str_radix(c, 16).is_ok())
            {
                return Err(format!("array {} has malformed checksums", a.name));
            }
            match (a.kind, a.stagger.as_deref()) {
                (ArrayKind::Grid, Some("cell" | "face_x" | "face_y"))
                | (ArrayKind::Points, None) => {}
                _ => return Err(format!("array {} has an unknown layout", a.name)),
            }
            let bytes = (a.len() as u64).checked_mul(8);
            at = bytes
                .and_then(|b| at.checked_add(b))
                .ok_or_else(|| format!("array {} is too long", a.name))?;
        }
        if at != header_offset {
            return Err(format!(
                "arrays end at byte {at}, the header starts at {header_offset}"
            ));
        }
        Ok(())
    }

    /// The small replicated array `name`.
    pub fn replicated(&self, name: &str) -> Option<&[f64]> {
        self.replicated.get(name).map(Vec::as_slice)
    }
}

/// `values` as little-endian bytes.
pub fn encode_values(values: &[f64]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// Little-endian bytes as values (`bytes.len()` a multiple of 8).
pub fn decode_values(bytes: &[u8]) -> Vec<f64> {
    bytes
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

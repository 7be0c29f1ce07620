//! The memory one rank may use: what the machine has available (`MemAvailable` of
//! /proc/meminfo), or less where a cgroup (v2 `memory.max`, v1 `memory.limit_in_bytes`, as
//! a batch system sets per job) limits this process, shared among the ranks on the node;
//! and the `--max-memory` limit when one is given.
//!
//! ```text
//!   per rank = min(MemAvailable, cgroup limit − cgroup usage) / ranks on the node
//!              + this rank's own resident set (already in use, and counted in the estimate)
//!   limit    = min(per rank, --max-memory)
//! ```
//!
//! Linux only; elsewhere (no /proc) only `--max-memory` limits.

use std::fmt;
use std::path::{Path, PathBuf};

/// Where the limit comes from.
#[derive(Debug, Clone, PartialEq)]
pub struct Available {
    /// Bytes this rank may use.
    pub bytes: f64,
    /// How they were found, for messages.
    pub source: String,
}

impl fmt::Display for Available {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} ({})",
            crate::app::memory::Bytes(self.bytes),
            self.source
        )
    }
}

/// A `key value kB` line of a /proc file, in bytes.
fn proc_kb(text: &str, key: &str) -> Option<f64> {
    let line = text.lines().find(|l| l.starts_with(key))?;
    let kb: f64 = line[key.len()..].split_whitespace().next()?.parse().ok()?;
    Some(kb * 1024.0)
}

/// A file holding one number of bytes (`max` and v1's near-2⁶³ value mean no limit).
fn number(path: &Path) -> Option<f64> {
    let text = std::fs::read_to_string(path).ok()?;
    let v: f64 = text.trim().parse().ok()?;
    (v < 1e18).then_some(v)
}

/// The headroom `limit − usage` of the tightest cgroup limit on this process's cgroup and
/// its ancestors (a job's limit is often set on a parent), with the file it came from.
fn cgroup_headroom(proc_cgroup: &str, root: &Path) -> Option<(f64, PathBuf)> {
    let mut best: Option<(f64, PathBuf)> = None;
    let mut consider = |limit: Option<f64>, usage: Option<f64>, path: PathBuf| {
        if let (Some(l), Some(u)) = (limit, usage) {
            let room = (l - u).max(0.0);
            if best.as_ref().is_none_or(|(b, _)| room < *b) {
                best = Some((room, path));
            }
        }
    };
    for line in proc_cgroup.lines() {
        let mut parts = line.splitn(3, ':');
        let (Some(_), Some(controllers), Some(rel)) = (parts.next(), parts.next(), parts.next())
        else {
            continue;
        };
        let rel = rel.trim_start_matches('/');
        let (base, limit_file, usage_file) = if controllers.is_empty() {
            (root.to_path_buf(), "memory.max", "memory.current")
        } else if controllers.split(',').any(|c| c == "memory") {
            (
                root.join("memory"),
                "memory.limit_in_bytes",
                "memory.usage_in_bytes",
            )
        } else {
            continue;
        };
        let mut dir = base.join(rel);
        loop {
            consider(
                number(&dir.join(limit_file)),
                number(&dir.join(usage_file)),
                dir.join(limit_file),
            );
            if dir == base || !dir.pop() {
                break;
            }
        }
    }
    best
}

/// The memory this rank may use, shared with the other `ranks_on_node` ranks of its node;
/// `None` when the machine says nothing (no /proc).
pub fn machine_share(ranks_on_node: usize) -> Option<Available> {
    let meminfo = std::fs::read_to_string("/proc/meminfo").ok()?;
    let mem = proc_kb(&meminfo, "MemAvailable:")?;
    let cgroup = std::fs::read_to_string("/proc/self/cgroup")
        .ok()
        .and_then(|t| cgroup_headroom(&t, Path::new("/sys/fs/cgroup")));
    let (total, what) = match cgroup {
        Some((room, path)) if room < mem => (room, format!("the cgroup limit {}", path.display())),
        _ => (mem, "MemAvailable".to_string()),
    };
    let own = std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|t| proc_kb(&t, "VmRSS:"))
        .unwrap_or(0.0);
    let n = ranks_on_node.max(1);
    let s = if n == 1 { "" } else { "s" };
    Some(Available {
        bytes: total / n as f64 + own,
        source: format!(
            "{what}: {} free, shared by {n} rank{s} on this node",
            crate::app::memory::Bytes(total)
        ),
    })
}

/// Parses a `--max-memory` size: bytes, or a number with `K`, `M`, `G` or `T` (powers of
/// 1024, optionally followed by `iB` or `B`): `512M`, `1.5GiB`, `2G`.
pub fn parse_size(text: &str) -> Result<f64, String> {
    let t = text.trim();
    let split = t.find(|c: char| c.is_ascii_alphabetic()).unwrap_or(t.len());
    let (num, unit) = t.split_at(split);
    let v: f64 = num
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a size (bytes, or a number with K, M, G or T)"))?;
    let scale = match unit.trim().to_ascii_uppercase().as_str() {
        "" | "B" => 1.0,
        "K" | "KB" | "KIB" => 1024.0,
        "M" | "MB" | "MIB" => 1024.0f64.powi(2),
        "G" | "GB" | "GIB" => 1024.0f64.powi(3),
        "T" | "TB" | "TIB" => 1024.0f64.powi(4),
        u => return Err(format!("unknown unit `{u}` in `{text}` (K, M, G or T)")),
    };
    let bytes = v * scale;
    if bytes.is_finite() && bytes > 0.0 && bytes <= 2f64.powi(63) {
        Ok(bytes)
    } else {
        Err(format!(
            "must be a positive size of at most 8 EiB, got `{text}`"
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_with_binary_units() {
        assert_eq!(parse_size("512M").unwrap(), 512.0 * 1048576.0);
        assert_eq!(parse_size("1.5GiB").unwrap(), 1.5 * 1073741824.0);
        assert_eq!(parse_size("2g").unwrap(), 2.0 * 1073741824.0);
        assert_eq!(parse_size("4096").unwrap(), 4096.0);
        for bad in ["", "M", "-1G", "0", "1e30T", "3X", "nan"] {
            assert!(parse_size(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn the_tightest_cgroup_limit_on_the_path_counts() {
        let root = std::env::temp_dir().join(format!("depsim-cgroup-{}", std::process::id()));
        let leaf = root.join("job/step");
        std::fs::create_dir_all(&leaf).unwrap();
        // v2: the job allows 1000 bytes with 400 used, the step has no limit of its own.
        std::fs::write(root.join("job/memory.max"), "1000\n").unwrap();
        std::fs::write(root.join("job/memory.current"), "400\n").unwrap();
        std::fs::write(leaf.join("memory.max"), "max\n").unwrap();
        std::fs::write(leaf.join("memory.current"), "300\n").unwrap();
        let (room, path) = cgroup_headroom("0::/job/step\n", &root).unwrap();
        assert_eq!(room, 600.0);
        assert_eq!(path, root.join("job/memory.max"));
        // v1: the memory controller's own hierarchy; v1's "unlimited" is no limit.
        let v1 = root.join("memory/batch");
        std::fs::create_dir_all(&v1).unwrap();
        std::fs::write(v1.join("memory.limit_in_bytes"), "9223372036854771712\n").unwrap();
        std::fs::write(v1.join("memory.usage_in_bytes"), "5\n").unwrap();
        assert!(cgroup_headroom("7:memory:/batch\n3:cpu:/x\n", &root).is_none());
        std::fs::write(v1.join("memory.limit_in_bytes"), "2048\n").unwrap();
        let (room, _) = cgroup_headroom("7:cpu,memory:/batch\n", &root).unwrap();
        assert_eq!(room, 2043.0);
        std::fs::remove_dir_all(root).unwrap();
    }
}

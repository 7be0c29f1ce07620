//! Outputs of a run, read back and compared.

use crate::bounded::Bounded;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Every file of `dir` (not below it) with its bytes: a directory's state, to compare
/// before and after a command that must change nothing.
pub fn dir_contents(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let p = e.unwrap().path();
            let b = std::fs::read(&p).unwrap();
            (p, b)
        })
        .collect()
}

/// Makes `to` a copy of the files of `from` (replacing whatever `to` held).
pub fn copy_dir(from: &Path, to: &Path) {
    let _ = std::fs::remove_dir_all(to);
    std::fs::create_dir_all(to).unwrap();
    for (p, b) in dir_contents(from) {
        std::fs::write(to.join(p.file_name().unwrap()), b).unwrap();
    }
}

/// The numbers of every row of `out/trajectories.csv` below the header.
pub fn trajectory_rows(dir: &Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(dir.join("out/trajectories.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

/// Asserts that two HDF5 files hold the same data (`h5diff`), the run record `/run` (wall
/// times, host) aside.
pub fn same_h5(a: &Path, b: &Path) {
    let out = Command::new("h5diff")
        .args(["--exclude-path", "/run"])
        .arg(a)
        .arg(b)
        .bounded_output()
        .expect("h5diff (hdf5-tools)");
    assert!(
        out.status.success(),
        "{} and {} differ: {}",
        a.display(),
        b.display(),
        String::from_utf8_lossy(&out.stdout)
    );
}

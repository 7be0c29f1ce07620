//! Outputs of a run, read back and compared.

use crate::bounded::Bounded;
use std::path::Path;
use std::process::Command;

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

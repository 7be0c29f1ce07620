//! A series resumed after a restart rebuilds its index from the files and, continued with the
//! same data, ends up as the uninterrupted run: same `fields.xmf`, same files (`h5diff`).

use testing::Bounded;

use decomposition::{Environment, Field, Stagger};
use depsim::grid::{Grid, SlabGrid};
use depsim::io::{
    FieldData, MarkerData, MarkerQuantity, OutputSeries, ParticleRecord, RunInfo, Snapshot,
};
use std::process::Command;

#[test]
fn resumed_series_matches_the_uninterrupted_one() {
    let env = Environment::init().unwrap();
    let comm = env.comm();
    let base = std::env::temp_dir().join(format!("depsim_output_resume_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let dir = base.join("run");
    let grid = Grid::new(80e-6, 40e-6, 16, 8);
    let slabs = SlabGrid::new(grid.clone(), comm, 2).unwrap();
    let phi = Field::from_fn(slabs.layout(Stagger::Cell, 1, false).unwrap(), |i, j| {
        (i as f64).sin() + j as f64
    });
    let u = Field::from_fn(slabs.layout(Stagger::FaceX, 1, true).unwrap(), |i, j| {
        (i * j) as f64
    });
    let fields = [
        FieldData::new("phi", "V", &phi),
        FieldData::new("u", "m/s", &u),
    ];
    let particles = [ParticleRecord::default(); 3];
    let (ids, pos, t) = (
        [2u64, 0, 1],
        [1e-6, 2e-6, 3e-6, 4e-6, 5e-6, 6e-6],
        [1.0, 2.0, 3.0],
    );
    let markers = MarkerData {
        ids: &ids,
        positions: &pos,
        quantities: vec![MarkerQuantity {
            name: "p",
            unit: "Pa",
            components: 1,
            values: &t,
        }],
    };
    let snap = |time: f64, step: u64| Snapshot {
        time,
        step,
        fields: &fields,
        particles: &particles,
        markers: Some(&markers),
    };
    let run = RunInfo::new("scene text");
    let mut series = OutputSeries::new(comm, &dir, &grid, run.clone()).unwrap();
    for (k, time) in [0.0, 0.5, 1.0].into_iter().enumerate() {
        series.write_step(comm, &snap(time, k as u64)).unwrap();
    }
    let full = series.entries().to_vec();
    let xmf = std::fs::read_to_string(dir.join("fields.xmf")).unwrap();
    let last = base.join("last.h5");
    std::fs::copy(dir.join("fields_000002.h5"), &last).unwrap();

    // Restart from t = 0.5: the index holds the first two files, read back from disk.
    let mut resumed = OutputSeries::resume(comm, &dir, &grid, run.clone(), 0.5).unwrap();
    assert_eq!(resumed.entries(), &full[..2]);
    let partial = std::fs::read_to_string(dir.join("fields.xmf")).unwrap();
    assert!(
        !partial.contains("fields_000002.h5"),
        "index still lists a dropped file"
    );
    resumed.write_step(comm, &snap(1.0, 2)).unwrap();
    assert_eq!(resumed.entries(), &full[..]);
    assert_eq!(
        std::fs::read_to_string(dir.join("fields.xmf")).unwrap(),
        xmf
    );
    let status = Command::new("h5diff")
        .args(["--exclude-path", "/run"])
        .arg(&last)
        .arg(dir.join("fields_000002.h5"))
        .bounded_status()
        .unwrap_or_else(|e| panic!("cannot start h5diff (install hdf5-tools): {e}"));
    assert_eq!(status.code(), Some(0), "rewritten snapshot differs");

    // A damaged file in the series is reported by name.
    std::fs::write(dir.join("fields_000001.h5"), b"not hdf5").unwrap();
    let e = OutputSeries::resume(comm, &dir, &grid, run, 1.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("fields_000001.h5"), "{e}");
    let _ = std::fs::remove_dir_all(&base);
}

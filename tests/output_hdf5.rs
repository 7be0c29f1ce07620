//! Parallel HDF5 output: the `write_field` example run on 1, 2 and 3 ranks writes files that
//! `h5diff` finds identical (all but `/run`), holding the analytic fields it sampled, and
//! draws the same PNG files.
//!
//! `cargo test --release` builds the examples first; when selecting this test alone, build
//! them first: `cargo build --release --examples && cargo test --release --test output_hdf5`.

use testing::Bounded;

use hdf5::types::VarLenUnicode;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::Command;

// Odd sizes: slabs are uneven on 2 and 3 ranks (24 + 23, 16 + 16 + 15 columns).
const NX: usize = 47;
const NY: usize = 31;

/// Runs the example on `p` ranks; `transfer`: the DEPSIM_HDF5_TRANSFER value, `None` unset.
fn run_ranks(p: usize, dir: &Path, transfer: Option<&str>) {
    let mut cmd = testing::mpirun(p, &testing::example("write_field"));
    cmd.arg(dir)
        .args(["--cells", &NX.to_string(), &NY.to_string(), "--png"]);
    match transfer {
        Some(t) => cmd.env("DEPSIM_HDF5_TRANSFER", t),
        None => cmd.env_remove("DEPSIM_HDF5_TRANSFER"),
    };
    let status = cmd
        .bounded_status()
        .unwrap_or_else(|e| panic!("cannot start mpirun (install OpenMPI): {e}"));
    assert!(
        status.success(),
        "write_field on {p} ranks failed: {status}"
    );
}

/// `h5diff` exit code: 0 identical, 1 different.
fn h5diff(args: &[&str], a: &Path, b: &Path) -> i32 {
    Command::new("h5diff")
        .args(args)
        .arg(a)
        .arg(b)
        .bounded_output()
        .unwrap_or_else(|e| panic!("cannot start h5diff (install hdf5-tools): {e}"))
        .status
        .code()
        .expect("h5diff exited by a signal")
}

fn analytic(x: f64, y: f64, step: u64) -> f64 {
    let (w, h) = (150e-6, 150e-6 / NX as f64 * NY as f64);
    ((2.0 * PI * x / w).sin() * (PI * y / h).cos() + x / w) * (1.0 + step as f64)
}

fn check_contents(path: &Path, ranks: u64, step: u64) {
    let file = hdf5::File::open(path).unwrap();
    let run = file.group("run").unwrap();
    assert_eq!(
        run.attr("ranks").unwrap().read_scalar::<u64>().unwrap(),
        ranks
    );
    let time: f64 = file.attr("time").unwrap().read_scalar().unwrap();
    assert_eq!(time, 0.1 * step as f64);
    let h = 150e-6 / NX as f64;
    // (name, stagger, x offset, y offset, points in x, points in y), offsets in cells.
    let cases = [
        ("cell_f", "cell", 0.5, 0.5, NX, NY),
        ("u", "face_x", 0.0, 0.5, NX + 1, NY),
        ("u_periodic", "face_x", 0.0, 0.5, NX, NY),
        ("v", "face_y", 0.5, 0.0, NX, NY + 1),
    ];
    for (name, stagger, ox, oy, nx, ny) in cases {
        let ds = file.dataset(&format!("fields/{name}")).unwrap();
        assert_eq!(ds.shape(), vec![ny, nx], "{name}: [ny, nx] layout");
        let s: VarLenUnicode = ds.attr("stagger").unwrap().read_scalar().unwrap();
        assert_eq!(s.as_str(), stagger);
        let origin = ds.attr("origin").unwrap().read_raw::<f64>().unwrap();
        assert_eq!(origin, vec![ox * h, oy * h]);
        let v = ds.read_raw::<f64>().unwrap();
        let mut worst: f64 = 0.0;
        for j in 0..ny {
            for i in 0..nx {
                let want = analytic((i as f64 + ox) * h, (j as f64 + oy) * h, step);
                worst = worst.max((v[j * nx + i] - want).abs());
            }
        }
        // The same formula evaluated in the same order: equal to round-off at most.
        assert!(worst <= 1e-15, "{name}: max deviation {worst}");
    }
    // Markers sorted by id; id (17 k) mod 40 sits at angle 2πk/40 on the circle.
    let ids = file
        .dataset("markers/id")
        .unwrap()
        .read_raw::<u64>()
        .unwrap();
    assert_eq!(ids, (0..40).collect::<Vec<u64>>());
    let pos = file
        .dataset("markers/position")
        .unwrap()
        .read_raw::<f64>()
        .unwrap();
    let tr = file
        .dataset("markers/traction")
        .unwrap()
        .read_raw::<f64>()
        .unwrap();
    for k in 0..40u64 {
        let id = ((k * 17) % 40) as usize;
        let t = 2.0 * PI * k as f64 / 40.0;
        let want = [
            0.4 * 150e-6 + 20e-6 * t.cos(),
            0.5 * NY as f64 * h + 20e-6 * t.sin(),
        ];
        assert!((pos[2 * id] - want[0]).abs() < 1e-18 && (pos[2 * id + 1] - want[1]).abs() < 1e-18);
        assert_eq!([tr[2 * id], tr[2 * id + 1]], [t.cos(), t.sin()]);
    }
    let center = file
        .dataset("particles/center")
        .unwrap()
        .read_raw::<f64>()
        .unwrap();
    assert_eq!(center.len(), 4);
    assert_eq!(center[0], 0.4 * 150e-6);
}

#[test]
fn files_from_1_2_3_ranks_are_identical_and_hold_the_analytic_fields() {
    let base = std::env::temp_dir().join(format!("depsim_output_hdf5_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let mut dirs: Vec<PathBuf> = (1..=3).map(|p| base.join(format!("ranks{p}"))).collect();
    for (p, dir) in (1..=3).zip(&dirs) {
        run_ranks(p, dir, None);
    }
    // Independent transfers write the same bytes.
    dirs.push(base.join("ranks2_independent"));
    run_ranks(2, &dirs[3], Some("independent"));
    for name in ["fields_000000.h5", "fields_000001.h5"] {
        let one = dirs[0].join(name);
        for (p, dir) in [2, 3, 2].into_iter().zip(&dirs[1..]) {
            let other = dir.join(name);
            assert_eq!(
                h5diff(&["--exclude-path", "/run"], &one, &other),
                0,
                "{name}: 1 and {p} ranks differ (h5diff -v --exclude-path /run {} {})",
                one.display(),
                other.display()
            );
            // The comparison is not vacuous: /run records the rank count and differs.
            assert_eq!(h5diff(&[], &one, &other), 1, "{name}: /run should differ");
        }
    }
    // Pictures are drawn by rank 0 from gathered data: the same PNG bytes for any rank count.
    for png in ["cell_f.png", "angle.png"] {
        let one = std::fs::read(dirs[0].join(png)).unwrap();
        for dir in &dirs[1..] {
            assert!(
                one == std::fs::read(dir.join(png)).unwrap(),
                "{png} differs in {}",
                dir.display()
            );
        }
    }
    for (p, dir) in [1, 2, 3, 2u64].into_iter().zip(&dirs) {
        for step in 0..2 {
            check_contents(&dir.join(format!("fields_{step:06}.h5")), p, step);
        }
        let xmf = std::fs::read_to_string(dir.join("fields.xmf")).unwrap();
        for s in [
            "fields_000000.h5:/fields/cell_f",
            "fields_000001.h5:/fields/v",
        ] {
            assert!(xmf.contains(s), "fields.xmf does not reference {s}");
        }
        assert_eq!(xmf.matches("CollectionType=\"Spatial\"").count(), 2);
        let leftovers: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
            .collect();
        assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
    }
    let _ = std::fs::remove_dir_all(&base);
}

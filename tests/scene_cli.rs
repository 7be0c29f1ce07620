//! The `depsim` binary: `check` lists every problem and exits 2; `bench` measures (a bad
//! benchmark name or grid exits 2) and writes nothing; under
//! `mpirun` only rank 0 speaks.

use testing::Bounded;

use std::path::{Path, PathBuf};
use std::process::Output;

fn depsim(args: &[&str], dir: &Path) -> Output {
    testing::depsim(1, dir, args).bounded_output().unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("depsim-scene-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn input(rel: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("inputs")
        .join(rel)
        .display()
        .to_string()
}

/// Five independent problems, one per section, and an output directory that must not appear.
const BAD: &str = r#"
[domain]
cells = [256, 128]

[fluid]
viscosity = 0.0
colour = "blue"

[[particles]]
shape = "ellipse"
semi_axes = [9.0, 0.0]
center = [75.0, 75.0]
conductivity = 1e-5

[time]
end = -5.0

[output]
directory = "must-not-exist"
"#;

#[test]
fn check_lists_every_problem_and_writes_nothing() {
    let dir = scratch("bad");
    std::fs::write(dir.join("bad.toml"), BAD).unwrap();
    for cmd in ["check", "forces", "velocities", "run"] {
        let out = depsim(&[cmd, "bad.toml"], &dir);
        assert_eq!(out.status.code(), Some(2), "{cmd}");
        assert!(out.stdout.is_empty(), "{cmd}");
        let err = text(&out.stderr);
        for (path, words) in [
            ("domain.cells", "square"),
            ("fluid.viscosity", "must be positive"),
            ("fluid.colour", "unknown key"),
            ("particles[0].semi_axes", "degenerate ellipse"),
            ("time.end", "must be positive"),
        ] {
            let line = err
                .lines()
                .find(|l| l.contains(path))
                .unwrap_or_else(|| panic!("{cmd}: no line for {path}:\n{err}"));
            assert!(
                line.starts_with("error: ") && line.contains(words),
                "{line}"
            );
        }
        assert!(err.contains("5 problems found"), "{cmd}:\n{err}");
        assert!(!dir.join("must-not-exist").exists());
    }
}

#[test]
fn check_accepts_a_valid_scene() {
    let dir = scratch("ok");
    let out = depsim(&["check", &input("paper/3c.toml")], &dir);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let so = text(&out.stdout);
    assert!(so.starts_with("ok: ") && so.contains("2 particles"), "{so}");
    assert!(so.contains("256 x 256 cells"), "{so}");
    let out = depsim(&["check", "--ranks", "65", &input("paper/3c.toml")], &dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("65 ranks"));
}

#[test]
fn bench_measures_and_refuses_bad_arguments() {
    let dir = scratch("bench");
    for (args, key) in [
        (vec!["bench", "frobnicate"], "WHAT"),
        (vec!["bench", "hydro", "--cells", "20"], "--cells"),
        (vec!["bench", "hydro", "--cells", "36"], "--cells"),
    ] {
        let out = depsim(&args, &dir);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(
            text(&out.stderr).contains(key),
            "{args:?}: {}",
            text(&out.stderr)
        );
    }
    // The cheapest real measurement: the drag at 64² is within 2% of Faxén's series
    // (docs/hydrodynamics.md: +1.10% at 64²).
    let out = depsim(&["bench", "hydro", "--cells", "64"], &dir);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let so = text(&out.stdout);
    let row = so
        .lines()
        .find(|l| l.starts_with("| 64²"))
        .expect("a 64² row");
    let err: f64 = row
        .split('|')
        .nth(6)
        .unwrap()
        .trim()
        .trim_end_matches('%')
        .parse()
        .unwrap();
    assert!(err.abs() < 2.0, "drag error {err}% at 64²: {row}");
    // One coupled evaluation of case 2c converges under refinement: against 256², the
    // velocity error at 192² is below that at 128² (1.7% against 1024², docs/performance.md).
    let out = depsim(&["bench", "coupled", "--cells", "128,192,256"], &dir);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let so = text(&out.stdout);
    let error = |grid: &str| -> f64 {
        let row = so
            .lines()
            .find(|l| l.starts_with(&format!("| {grid}")))
            .unwrap_or_else(|| panic!("a {grid} row in {so}"));
        row.split('|').nth(6).unwrap().trim().parse().unwrap()
    };
    let (coarse, finer) = (error("128²"), error("192²"));
    assert!(
        finer < coarse && coarse < 0.05,
        "velocity errors {coarse} (128²), {finer} (192²)"
    );
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        0,
        "bench wrote files"
    );
}

#[test]
fn bad_arguments_exit_2() {
    let dir = scratch("args");
    for args in [
        vec!["frobnicate"],
        vec!["check"],
        vec!["forces", "a.toml", "--jsn"],
        vec!["check", "missing.toml"],
        vec!["run", "--restart", "no-such-dir"],
    ] {
        let out = depsim(&args, &dir);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}",
            text(&out.stderr)
        );
        assert!(text(&out.stderr).contains("error"), "{args:?}");
    }
    let out = depsim(&["--help"], &dir);
    assert_eq!(out.status.code(), Some(0));
    for cmd in ["run", "check", "forces", "velocities", "bench"] {
        assert!(text(&out.stdout).contains(cmd));
    }
}

#[test]
fn only_rank_0_speaks_under_mpirun() {
    let dir = scratch("mpi");
    std::fs::write(dir.join("bad.toml"), BAD).unwrap();
    let mpirun = |args: &[&str]| {
        testing::depsim(3, &dir, args)
            .bounded_output()
            .expect("mpirun")
    };
    let out = mpirun(&["check", &input("paper/9e.toml")]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let so = text(&out.stdout);
    assert_eq!(so.matches("ok: ").count(), 1, "{so}");
    assert!(so.contains("valid for 3 ranks"), "{so}");
    let out = mpirun(&["check", "bad.toml"]);
    assert!(!out.status.success());
    assert_eq!(text(&out.stderr).matches("fluid.colour").count(), 1);
}

/// The loosest tolerances validation accepts (just below 1) are solved, not a panic: the
/// inner solves' relaxation range used to be empty when the outer tolerance asked for more
/// than its fixed upper bound (fluid_tolerance > 1e-4, electric_tolerance > 0.1).
#[test]
fn the_loosest_accepted_tolerances_solve() {
    for (electric, fluid) in [(0.5, 1e-7), (1e-7, 0.5), (0.9, 0.9)] {
        let scene = format!(
            r#"
[domain]
width = 75.0
height = 75.0
cells = [64, 64]
[[particles]]
shape = "circle"
radius = 6.0
center = [31.5, 31.5]
conductivity = 1e-5
[[particles]]
shape = "circle"
radius = 6.0
center = [43.5, 43.5]
conductivity = 1e-5
[solver]
electric_tolerance = {electric}
fluid_tolerance = {fluid}
"#
        );
        let dir = testing::scratch(&format!("loose-{electric}-{fluid}"), &scene);
        let out = depsim(&["velocities", "scene.toml", "--json"], &dir);
        assert!(
            out.status.success(),
            "tolerances ({electric}, {fluid}): {}",
            text(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let u = v["particles"][0]["velocity"][0].as_f64().unwrap();
        assert!(u.is_finite() && u != 0.0, "velocity {u}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}

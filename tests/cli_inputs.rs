//! Inputs that used to crash `depsim`: a `--watchdog` beyond `Duration`'s range (a panic), a
//! grid too large for the machine (SIGABRT a second in), an iteration cap that sized the
//! GMRES basis (killed after a minute). Each is now refused before anything is allocated or
//! written: exit code 2 and a message naming the argument or key. `depsim check` prints the
//! memory estimate per rank, which does not grow with `max_iterations`.

use testing::Bounded;

use std::path::Path;
use std::process::Output;
use std::time::{Duration, Instant};

/// A refusal comes before the first allocation of the grid: well within this.
const PROMPT: Duration = Duration::from_secs(20);

fn depsim(ranks: usize, dir: &Path, args: &[&str]) -> Output {
    testing::depsim(ranks, dir, args)
        .bounded_output()
        .expect("mpirun not found: install OpenMPI (scripts/setup.sh)")
}

/// `args` exits with code 2 promptly, writes nothing, and its error names `key` and `words`.
fn refused(ranks: usize, name: &str, scene: &str, args: &[&str], key: &str, words: &[&str]) {
    let dir = testing::scratch(&format!("cli-inputs-{name}-{ranks}"), scene);
    let start = Instant::now();
    let out = depsim(ranks, &dir, args);
    let took = start.elapsed();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{name} on {ranks}: {err}");
    assert!(took < PROMPT, "{name}: refused only after {took:?}");
    let line = err
        .lines()
        .find(|l| l.contains(key))
        .unwrap_or_else(|| panic!("{name}: no line naming {key}:\n{err}"));
    for w in words {
        assert!(line.contains(w), "{name}: `{w}` missing from\n{line}");
    }
    assert!(out.stdout.is_empty(), "{name}: wrote to stdout");
    let written: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .filter(|f| f != "scene.toml")
        .collect();
    assert!(written.is_empty(), "{name}: wrote {written:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_watchdog_beyond_any_job_is_refused_not_a_panic() {
    let scene = testing::two_circles(&[]);
    for ranks in [1, 2] {
        refused(
            ranks,
            "watchdog",
            &scene,
            &["run", "scene.toml", "--watchdog", "1e20"],
            "--watchdog",
            &["at most 1e7"],
        );
    }
}

#[test]
fn a_grid_beyond_the_memory_is_refused_with_the_estimate() {
    // 2⁴⁰ cells: about 8 TiB for a single field.
    let scene = testing::two_circles(&[("domain.cells", "[1048576, 1048576]")]);
    for ranks in [1, 2] {
        for cmd in ["run", "forces", "velocities"] {
            refused(
                ranks,
                &format!("cells-{cmd}"),
                &scene,
                &[cmd, "scene.toml"],
                "memory",
                &["GiB per rank", "exceeds", "MemAvailable"],
            );
        }
    }
    // Benchmark grids too: every grid asked for is checked before the first runs.
    refused(
        1,
        "bench",
        &scene,
        &["bench", "run", "--cells", "64,16384"],
        "memory",
        &["GiB per rank", "exceeds"],
    );
    // The share is per rank of the node.
    let dir = testing::scratch("cli-inputs-shared", &scene);
    let err = String::from_utf8_lossy(&depsim(2, &dir, &["run", "scene.toml"]).stderr).into_owned();
    assert!(err.contains("shared by 2 ranks on this node"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn max_memory_refuses_below_the_estimate_and_allows_above() {
    // The test scene needs about 40 MiB per rank (base 23 MiB).
    let scene = testing::two_circles(&[]);
    for ranks in [1, 2] {
        refused(
            ranks,
            "max-memory",
            &scene,
            &["forces", "scene.toml", "--max-memory", "10M"],
            "--max-memory",
            &["10.0 MiB", "exceeds"],
        );
        let dir = testing::scratch(&format!("cli-inputs-allowed-{ranks}"), &scene);
        let out = depsim(ranks, &dir, &["forces", "scene.toml", "--max-memory", "1G"]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
    let dir = testing::scratch("cli-inputs-bad-size", &scene);
    let out = depsim(1, &dir, &["forces", "scene.toml", "--max-memory", "12X"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--max-memory"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The `memory: run: … per rank` line of `depsim check`, in MiB.
fn run_estimate(scene: &str, name: &str) -> f64 {
    let dir = testing::scratch(&format!("cli-inputs-check-{name}"), scene);
    let out = depsim(1, &dir, &["check", "scene.toml"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    std::fs::remove_dir_all(&dir).unwrap();
    let line = text
        .lines()
        .find(|l| l.starts_with("memory: run: "))
        .unwrap_or_else(|| panic!("no estimate in\n{text}"));
    line["memory: run: ".len()..]
        .split_whitespace()
        .next()
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("{line}"))
}

#[test]
fn check_prints_an_estimate_that_follows_the_restart_not_the_iteration_cap() {
    let base = run_estimate(&testing::two_circles(&[]), "base");
    let capped = run_estimate(
        &testing::two_circles(&[("solver.max_iterations", "10000")]),
        "capped",
    );
    assert_eq!(base, capped, "the cap sized the basis again");
    // Each electric basis vector is a grid field: 200 of them at 512² hold 200 x 2 MiB. (An
    // ellipse, since a scene of circles is counted at the iterations it needs, not the
    // restart length.)
    let ellipse = |keys: &[(&str, &str)]| {
        testing::two_circles(keys)
            .replacen("radius = 7.0", "semi_axes = [7.0, 5.0]", 1)
            .replacen(
                "shape = \"circle\"\nsemi_axes",
                "shape = \"ellipse\"\nsemi_axes",
                1,
            )
    };
    let cells = [("domain.cells", "[512, 512]")];
    let small = run_estimate(&ellipse(&cells), "small");
    let long = run_estimate(
        &ellipse(&[cells[0], ("solver.electric_restart", "212")]),
        "long",
    );
    assert!(ellipse(&cells).contains("\"ellipse\""));
    let field = (512.0 + 10.0) * (512.0 + 10.0) * 8.0 / 1048576.0;
    let grew = (long - small) / field;
    assert!(
        (grew - 200.0).abs() < 1.0,
        "{small} -> {long} MiB: {grew} fields"
    );
}

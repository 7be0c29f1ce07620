//! Stress test of the adaptive stepping: step limits far too large (max_step 5 s, 40 cells of
//! displacement and 90° of rotation per step, a tolerance of a third of a cell) make the
//! stepper reject and recover rather than blow up, and it lands where the default limits do.

use testing::Bounded;

use std::path::{Path, PathBuf};

/// Two similar circles at 45°, 96² cells (h = 1.5625 µm); outputs only at 1.5 and 3 s.
fn scene(time: &[(&str, &str)]) -> String {
    let mut keys = vec![
        ("time.end", "3.0"),
        ("output.every", "1.5"),
        ("output.checkpoint_every", "1.5"),
        ("output.fields", "false"),
        ("output.png", "false"),
    ];
    keys.extend_from_slice(time);
    testing::two_circles(&keys)
}

fn run(name: &str, time: &[(&str, &str)]) -> (PathBuf, String) {
    let dir = testing::scratch(&format!("stress-steps-{name}"), &scene(time));
    let out = testing::depsim(1, &dir, &["run", "scene.toml"])
        .bounded_output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{name}: {err}");
    (dir, err)
}

/// Final (x, y) per particle, m.
fn final_positions(dir: &Path) -> Vec<[f64; 2]> {
    let rows = testing::trajectory_rows(dir);
    let last = rows.last().unwrap()[0];
    rows.iter()
        .filter(|r| r[0] == last)
        .map(|r| [r[2], r[3]])
        .collect()
}

/// `N steps (R rejected` from the summary.
fn rejected(summary: &str) -> usize {
    let line = summary
        .lines()
        .find(|l| l.starts_with("finished at"))
        .unwrap();
    let s = &line[line.find('(').unwrap() + 1..];
    s.split_whitespace().next().unwrap().parse().unwrap()
}

#[test]
fn far_too_large_steps_are_rejected_and_the_run_recovers() {
    let tolerance_um = 0.5;
    let tolerance = tolerance_um.to_string();
    let (wild, wild_log) = run(
        "wild",
        &[
            ("time.max_step", "5.0"),
            ("time.max_displacement", "40.0"),
            ("time.max_rotation", "90.0"),
            ("time.tolerance", &tolerance),
        ],
    );
    let (tame, _) = run("tame", &[("time.max_step", "0.05")]);
    assert!(rejected(&wild_log) >= 1, "no step was rejected: {wild_log}");
    let (a, b) = (final_positions(&wild), final_positions(&tame));
    let diff = a
        .iter()
        .zip(&b)
        .map(|(p, q)| (p[0] - q[0]).hypot(p[1] - q[1]))
        .fold(0.0, f64::max);
    println!(
        "largest final position difference {:.3e} m; {wild_log}",
        diff
    );
    // Measured 0.089 µm (16 steps, 4 rejected, against 60): the whole run's error stays below one local
    // tolerance.
    assert!(
        diff < tolerance_um * 1e-6,
        "final positions differ by {diff:e} m"
    );
    for p in [&a, &b] {
        let angle = (p[1][1] - p[0][1]).atan2(p[1][0] - p[0][0]).to_degrees();
        assert!(
            angle.abs() < 5.0,
            "the pair did not end parallel to the field: {angle}°"
        );
    }
}

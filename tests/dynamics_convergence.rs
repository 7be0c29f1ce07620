//! Temporal convergence of the coupled run: the scene of `tests/dynamics_pairs.rs` (two
//! similar circles at 45°, 64² cells, real solvers) to t = 0.2 s with fixed steps: the error
//! tolerance and the displacement and rotation bounds are set so loose that `max_step` sets
//! every step. With steps dt = 0.05, 0.025, 0.0125, 0.00625 s, Heun's method (second order)
//! makes the difference of final positions between successive halvings shrink by a ratio
//! 4 (1 + O(dt)).
//!
//! Measured (release, 1 rank): differences 6.31e-2, 1.74e-2, 4.37e-3 µm, ratios 3.63 and 3.98;
//! at dt = 0.05 s a step moves the particles by more than a cell, hence the pre-asymptotic 3.63.
//! Band asserted: 3 … 5.5 for both ratios (first order would give 2, third order 8); the
//! sub-cell noise of the velocities (docs/dynamics.md) would show as a ratio falling away from
//! 4 as dt shrinks. Cost: 4 runs, 124 coupled evaluations, 4 s.

use testing::Bounded;

fn scene(dt: f64) -> String {
    format!(
        r#"
[domain]
width = 75.0
height = 75.0
cells = [64, 64]
[electric]
left_potential = -0.5
right_potential = 0.5
[[particles]]
shape = "circle"
radius = 6.0
center = [31.489592, 31.489592]
conductivity = 1e-5
[[particles]]
shape = "circle"
radius = 6.0
center = [43.510408, 43.510408]
conductivity = 1e-5
[time]
end = 0.2
max_step = {dt}
max_displacement = 100.0
max_rotation = 90.0
tolerance = 100.0
[output]
directory = "out"
every = 0.2
fields = false
png = false
"#
    )
}

/// Final centres (µm) of both particles, and the number of steps taken.
fn final_centres(dt: f64) -> (Vec<[f64; 2]>, String) {
    let dir = testing::scratch(&format!("convergence-{dt}"), &scene(dt));
    let out = testing::depsim(1, &dir, &["run", "scene.toml"])
        .bounded_output()
        .unwrap();
    let log = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(out.status.success(), "dt = {dt}: {log}");
    let text = std::fs::read_to_string(dir.join("out/trajectories.csv")).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 4, "outputs at 0 and 0.2 s, 2 particles");
    let centres = rows[2..]
        .iter()
        .map(|r| {
            assert_eq!(r[0], 0.2);
            [r[2] * 1e6, r[3] * 1e6]
        })
        .collect();
    (centres, log)
}

#[test]
fn halving_the_step_quarters_the_change() {
    let steps = [0.05, 0.025, 0.0125, 0.00625];
    let runs: Vec<_> = steps.iter().map(|&dt| final_centres(dt)).collect();
    for ((_, log), (dt, n)) in runs.iter().zip(steps.iter().zip([4, 8, 16, 32])) {
        assert!(
            log.contains(&format!("{n} steps (0 rejected,")),
            "dt = {dt}: max_step does not set the step: {log}"
        );
    }
    let diff = |a: &[[f64; 2]], b: &[[f64; 2]]| {
        a.iter()
            .zip(b)
            .map(|(p, q)| (p[0] - q[0]).hypot(p[1] - q[1]))
            .fold(0.0, f64::max)
    };
    let d: Vec<f64> = runs.windows(2).map(|w| diff(&w[0].0, &w[1].0)).collect();
    for k in 0..2 {
        let ratio = d[k] / d[k + 1];
        assert!(
            (3.0..=5.5).contains(&ratio),
            "differences {d:?} µm: ratio {ratio:.3} at dt = {} s is not second order",
            steps[k]
        );
    }
}

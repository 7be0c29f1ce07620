//! Temporal convergence of the coupled run: the scene of `tests/dynamics_pairs.rs` (two
//! similar circles at 45°, 64² cells, real solvers) to t = 0.2 s with fixed steps: the error
//! tolerance and the displacement and rotation bounds are set so loose that `max_step` sets
//! every step. Halving the step makes the difference of final positions between successive
//! halvings shrink by a ratio 4 (1 + O(dt)) for the second-order schemes (Heun, Adams–Bashforth 2)
//! and faster for Bogacki–Shampine 3(2).
//!
//! Measured (release, 1 rank; `cargo test --release --test dynamics_convergence`):
//! - heun, dt = 0.05 … 0.00625 s: differences 6.07e-2, 1.47e-2, 4.22e-3 µm, ratios 4.12, 3.49;
//! - adams, dt = 0.025 … 0.003125 s: 6.07e-3, 1.24e-3, 2.63e-4 µm, ratios 4.90, 4.73;
//! - bogacki-shampine, dt = 0.05 s: 2.7e-3 µm, 22x below heun's.
//!
//! Band asserted: 3 … 5.5 (first order would give 2, third order 8); the sub-cell noise of
//! the velocities (docs/dynamics.md, about 1e-4 µm here) would show as a ratio falling away
//! from 4 as dt shrinks. Cost: 10 runs, about 280 coupled evaluations.

use testing::Bounded;

fn scene(dt: f64, scheme: &str) -> String {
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
scheme = "{scheme}"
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
fn final_centres(dt: f64, scheme: &str) -> (Vec<[f64; 2]>, String) {
    let dir = testing::scratch(&format!("convergence-{scheme}-{dt}"), &scene(dt, scheme));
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

/// Differences of the final centres between successive halvings of the step.
fn differences(scheme: &str, steps: &[f64]) -> Vec<f64> {
    let runs: Vec<_> = steps.iter().map(|&dt| final_centres(dt, scheme)).collect();
    for (k, ((_, log), dt)) in runs.iter().zip(steps).enumerate() {
        let n = (0.2 / dt).round() as usize;
        assert!(
            log.contains(&format!("{n} steps (0 rejected,")),
            "{scheme}, dt = {dt} (run {k}): max_step does not set the step: {log}"
        );
    }
    let diff = |a: &[[f64; 2]], b: &[[f64; 2]]| {
        a.iter()
            .zip(b)
            .map(|(p, q)| (p[0] - q[0]).hypot(p[1] - q[1]))
            .fold(0.0, f64::max)
    };
    runs.windows(2).map(|w| diff(&w[0].0, &w[1].0)).collect()
}

/// Both ratios of successive differences in the second-order band.
fn assert_second_order(scheme: &str, steps: &[f64], d: &[f64]) {
    for k in 0..d.len() - 1 {
        let ratio = d[k] / d[k + 1];
        assert!(
            (3.0..=5.5).contains(&ratio),
            "{scheme}: differences {d:?} µm: ratio {ratio:.3} at dt = {} s is not second order",
            steps[k]
        );
    }
}

#[test]
fn halving_the_step_quarters_the_change() {
    let heun_steps = [0.05, 0.025, 0.0125, 0.00625];
    let heun = differences("heun", &heun_steps);
    assert_second_order("heun", &heun_steps, &heun);
    // Adams' first step is Euler's, whose local O(dt²) error still dominates at 4 steps of
    // 0.05 s (ratio 8.7 measured there), so its study starts at 0.025 s.
    let adams_steps = [0.025, 0.0125, 0.00625, 0.003125];
    let adams = differences("adams", &adams_steps);
    assert_second_order("adams", &adams_steps, &adams);
    // Bogacki–Shampine is third order: at dt = 0.05 s its change under halving is far below
    // Heun's (measured 22x smaller; at smaller dt it meets the sub-cell noise of the rates,
    // about 1e-4 µm, so no ratio is asserted).
    let bs = differences("bogacki-shampine", &heun_steps[..2]);
    assert!(
        bs[0] < heun[0] / 4.0,
        "bogacki-shampine: {bs:?} µm against heun's {heun:?} µm: not third order"
    );
}

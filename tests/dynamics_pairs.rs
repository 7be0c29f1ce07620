//! The paper's qualitative result with the real solvers (IIM electric solve, Maxwell stress,
//! rigid-body Stokes), at a coarse grid: from θ = 45°, electrically similar pairs turn
//! clockwise into a chain along the field (two circles both less or both more conductive than
//! the fluid; an ellipse and a circle), a dissimilar pair counter-clockwise into one across it.
//!
//! Made cheap, not small: a 75 µm box of 64² cells (h = 1.17 µm) holds circles of radius 6 µm
//! (5.1 cells) and an ellipse of 8 x 4 µm, centres 17 µm apart; ±0.5 V over 75 µm gives E0 =
//! 13.3 kV/m, four times the paper's E0², and DEP velocities scale as E0², so the rotation the
//! paper's cases take seconds for is done here within a second. Measured (1 rank, release, to
//! t = 1 s): within 5° of the final orientation from t = 0.4 s (circles 1e-5/1e-5: 31 steps,
//! 1.5 s), 0.3 s (1e-3/1e-3: 35 steps, 1.8 s), 0.35 s (dissimilar 1e-3/1e-5: 49 steps, 2.7 s)
//! and 0.65 s (ellipse and circle: 40 steps, 2.3 s); the whole file about 12 s. The step
//! tolerance is loose (0.05 µm, 4% of a cell); the displacement bound (the default ½ cell per
//! step) and `max_step` limit the steps. The runs share a lock so that they never compete for
//! the cores.

use testing::Bounded;

use std::path::Path;
use std::sync::Mutex;

static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

/// Circle r = 6 µm: the second particle, and the first unless an ellipse is asked for.
const CIRCLE: &str = "shape = \"circle\"\nradius = 6.0";
/// Ellipse 8 x 4 µm (6.8 x 3.4 cells), major axis along the field.
const ELLIPSE: &str = "shape = \"ellipse\"\nsemi_axes = [8.0, 4.0]";

/// Two particles at (37.5, 37.5) µm ∓ (8.5 µm)(cos 45°, sin 45°), fluid 1e-4 S/m.
fn scene(first: &str, sigma: [f64; 2]) -> String {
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
{first}
center = [31.489592, 31.489592]
conductivity = {}
[[particles]]
{CIRCLE}
center = [43.510408, 43.510408]
conductivity = {}
[time]
end = 1.0
max_step = 0.05
tolerance = 0.05
[output]
directory = "out"
every = 0.05
fields = false
png = false
"#,
        sigma[0], sigma[1]
    )
}

/// Runs the scene in a scratch directory; the line-of-centres angle (degrees, from +x,
/// particle 0 to 1) at each output time.
fn pair_angles(name: &str, first: &str, sigma: [f64; 2]) -> Vec<(f64, f64)> {
    let _lock = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = testing::scratch(&format!("pairs-{name}"), &scene(first, sigma));
    let out = testing::depsim(1, &dir, &["run", "scene.toml"])
        .bounded_output()
        .unwrap();
    assert!(
        out.status.success(),
        "{name}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let angles = angles(&dir.join("out/trajectories.csv"));
    let _ = std::fs::remove_dir_all(&dir);
    angles
}

fn angles(path: &Path) -> Vec<(f64, f64)> {
    let text = std::fs::read_to_string(path).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    rows.chunks(2)
        .map(|p| {
            assert_eq!((p[0][1], p[1][1]), (0.0, 1.0), "rows per output time");
            let (dx, dy) = (p[1][2] - p[0][2], p[1][3] - p[0][3]);
            (p[0][0], dy.atan2(dx).to_degrees())
        })
        .collect()
}

/// Between outputs the angle may move against the rotation by at most this much (degrees).
/// The sub-cell noise of the velocities is the cause (docs/dynamics.md). With the
/// discrete-charge interface row (docs/electric.md §1) the lattice force is 13x smaller and no
/// longer pins a pair near its end state. The dissimilar pair then drifts across the box
/// centre, an unstable equilibrium of the electrode images (0.6 µm in x by t = 3 s), and
/// wanders by up to 0.1° per 0.05 s output while it crosses sub-cell positions (measured:
/// −0.10° at t = 1 s; 89.4°–90.0° until it settles at 90.0° by t = 2.6 s). Before that row
/// the wander was ±0.02°. A turn the wrong way is degrees per output early on.
const WANDER: f64 = 0.3;

fn report(a: &[(f64, f64)]) -> String {
    a.iter()
        .map(|(t, th)| format!("{t:.2}: {th:.3}°"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn assert_turns_into_the_field(name: &str, first: &str, sigma: [f64; 2]) {
    let a = pair_angles(name, first, sigma);
    assert_eq!(a.len(), 21, "outputs at 0, 0.05, …, 1 s");
    assert!(
        (a[0].1 - 45.0).abs() < 1e-4,
        "starts at 45°: {}",
        report(&a)
    );
    // Clockwise: θ decreases, clearly at first, and never turns back by more than the wander.
    assert!(a[2].1 < 40.0, "not turning clockwise: {}", report(&a));
    for w in a.windows(2) {
        assert!(w[1].1 <= w[0].1 + WANDER, "turns back: {}", report(&a));
    }
    let end = a.last().unwrap().1;
    assert!(end.abs() < 5.0, "ends at {end:.2}°: {}", report(&a));
}

#[test]
fn similar_less_conductive_pair_turns_clockwise_into_the_field_direction() {
    assert_turns_into_the_field("similar-less", CIRCLE, [1e-5, 1e-5]);
}

#[test]
fn similar_more_conductive_pair_turns_clockwise_into_the_field_direction() {
    assert_turns_into_the_field("similar-more", CIRCLE, [1e-3, 1e-3]);
}

#[test]
fn similar_ellipse_and_circle_turn_clockwise_into_the_field_direction() {
    assert_turns_into_the_field("similar-mixed", ELLIPSE, [1e-5, 1e-5]);
}

#[test]
fn dissimilar_pair_turns_counter_clockwise_across_the_field() {
    let a = pair_angles("dissimilar", CIRCLE, [1e-3, 1e-5]);
    assert_eq!(a.len(), 21, "outputs at 0, 0.05, …, 1 s");
    assert!(
        (a[0].1 - 45.0).abs() < 1e-4,
        "starts at 45°: {}",
        report(&a)
    );
    assert!(
        a[2].1 > 50.0,
        "not turning counter-clockwise: {}",
        report(&a)
    );
    for w in a.windows(2) {
        assert!(w[1].1 >= w[0].1 - WANDER, "turns back: {}", report(&a));
    }
    let end = a.last().unwrap().1;
    assert!(
        (end - 90.0).abs() < 5.0,
        "ends at {end:.2}°: {}",
        report(&a)
    );
}

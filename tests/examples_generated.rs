//! The generated files are what their generators write: `inputs/examples/random_suspension.toml`
//! comes out of `examples/random_suspension.rs` byte for byte (seed 1, 30 circles) and keeps its
//! stated gaps; `inputs/examples/chains_256.toml` comes out of `examples/chain_suspension.rs`
//! (seed 1, 256 particles, 3 s) with its stated mix, gaps and field, and the same generator
//! scales to the 1024-particle scene of `scripts/jobscript_1024.sh`; `examples/reproduction_table.rs` reports hand-made trajectories as worked out
//! by hand (angles, rotation sense, time to within 5°, runs not at the scene's grid marked).

use testing::Bounded;

use depsim::dynamics::stepper::{BodyState, Evaluation};
use depsim::io::trajectory;
use depsim::scene::{Limits, Scene};
use std::path::{Path, PathBuf};
use std::process::Command;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("depsim-examples-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn ok(cmd: &mut Command) -> String {
    let out = cmd.bounded_output().unwrap();
    assert!(
        out.status.success(),
        "{cmd:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn random_suspension_is_regenerated_exactly_and_keeps_its_gaps() {
    let dir = scratch("suspension");
    let out = dir.join("s.toml");
    ok(Command::new(testing::example("random_suspension"))
        .arg(&out)
        .args(["1", "30"])
        .current_dir(ROOT));
    let shipped = Path::new(ROOT).join("inputs/examples/random_suspension.toml");
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text == std::fs::read_to_string(&shipped).unwrap(),
        "{} is not what the generator writes",
        shipped.display()
    );
    let scene = Scene::load(&shipped, &Limits::serial()).unwrap();
    assert_eq!(scene.particles.len(), 30);
    let h = scene.grid.h;
    assert!(
        scene.min_gap().unwrap() >= 4.0 * h - 1e-12,
        "gaps below 4 cells"
    );
    for (k, p) in scene.particles.iter().enumerate() {
        let r = p.body.shape.bounding_radius();
        let [x, y] = p.body.pose.center;
        let clear = (x - r)
            .min(y - r)
            .min(scene.grid.width - x - r)
            .min(scene.grid.height - y - r);
        assert!(
            clear >= 10e-6 - 1e-12,
            "particle {k}: {clear:e} m from a wall"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Checks a generated chain scene: count, grid, mix of shapes and conductivities, gaps of at
/// least 4 cells, 10 µm from the walls, and the paper's field 1 V / 150 µm.
fn check_chain_scene(scene: &Scene, count: usize, cells: usize) {
    assert_eq!(scene.particles.len(), count);
    assert_eq!((scene.grid.nx, scene.grid.ny), (cells, cells));
    let h = scene.grid.h;
    assert!((h - 0.8e-6).abs() < 1e-15, "cell {h:e} m");
    assert!(
        scene.min_gap().unwrap() >= 4.0 * h - 1e-12,
        "gaps below 4 cells"
    );
    let (mut small, mut large, mut ellipses, mut less) = (0, 0, 0, 0);
    for (k, p) in scene.particles.iter().enumerate() {
        let r = p.body.shape.bounding_radius();
        if p.body.shape.is_rotation_invariant() {
            if (r - 3e-6).abs() < 1e-12 {
                small += 1;
            } else if (r - 4.5e-6).abs() < 1e-12 {
                large += 1;
            }
        } else if (r - 6e-6).abs() < 1e-12 && (p.body.shape.min_half_width() - 3e-6).abs() < 1e-12 {
            ellipses += 1;
        }
        if p.conductivity < scene.fluid.conductivity {
            less += 1;
        }
        let [x, y] = p.body.pose.center;
        let clear = (x - r)
            .min(y - r)
            .min(scene.grid.width - x - r)
            .min(scene.grid.height - y - r);
        assert!(
            clear >= 10e-6 - 1e-12,
            "particle {k}: {clear:e} m from a wall"
        );
    }
    assert_eq!(
        small + large + ellipses,
        count,
        "shapes outside the stated mix"
    );
    // Probabilities 0.4 / 0.4 / 0.2 and 7/8 less conductive: each share within 5 binomial
    // standard deviations of its expectation.
    let within = |got: usize, p: f64| {
        let n = count as f64;
        (got as f64 - n * p).abs() <= 5.0 * (n * p * (1.0 - p)).sqrt()
    };
    assert!(
        within(small, 0.4) && within(large, 0.4) && within(ellipses, 0.2),
        "mix {small} small, {large} large circles, {ellipses} ellipses"
    );
    assert!(
        within(less, 0.875),
        "{less} of {count} less conductive than the fluid"
    );
    let e0 = (scene.electric.right_potential - scene.electric.left_potential) / scene.grid.width;
    assert!((e0 - 1.0 / 150e-6).abs() < 1e-6 * e0, "field {e0} V/m");
}

#[test]
fn chain_suspension_is_regenerated_exactly_and_scales_to_1024() {
    let dir = scratch("chains");
    let out = dir.join("c.toml");
    ok(Command::new(testing::example("chain_suspension"))
        .arg(&out)
        .args(["1", "256", "3"])
        .current_dir(ROOT));
    let shipped = Path::new(ROOT).join("inputs/examples/chains_256.toml");
    assert!(
        std::fs::read_to_string(&out).unwrap() == std::fs::read_to_string(&shipped).unwrap(),
        "{} is not what the generator writes",
        shipped.display()
    );
    check_chain_scene(&Scene::load(&shipped, &Limits::serial()).unwrap(), 256, 384);
    let big = dir.join("c1024.toml");
    ok(Command::new(testing::example("chain_suspension"))
        .arg(&big)
        .args(["1", "1024", "3"])
        .current_dir(ROOT));
    check_chain_scene(&Scene::load(&big, &Limits::serial()).unwrap(), 1024, 768);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Rows of a pair about (75, 75) µm, 21.25 µm apart, at the given angles (degrees).
fn pair_rows(angles: &[(f64, f64)]) -> String {
    let mut s = format!("{}\n", trajectory::HEADER);
    for &(t, a) in angles {
        let (c, sn) = (a.to_radians().cos(), a.to_radians().sin());
        let d = 0.5 * 21.25e-6;
        let b = |sign: f64| BodyState {
            center: [75e-6 + sign * d * c, 75e-6 + sign * d * sn],
            angle: 0.0,
        };
        let e = Evaluation {
            velocity: [0.0; 2],
            angular_velocity: 0.0,
            force: [0.0; 2],
            torque: 0.0,
        };
        s.push_str(&trajectory::rows(t, &[b(-1.0), b(1.0)], &[e, e]));
    }
    s
}

#[test]
fn reproduction_table_reports_hand_made_runs() {
    let dir = scratch("table");
    let runs = dir.join("runs");
    for (case, angles) in [
        // Similar (2c): clockwise, within 5° of parallel from t = 0.75 s.
        (
            "2c",
            vec![
                (0.0, 45.0),
                (0.25, 20.0),
                (0.5, 8.0),
                (0.75, 4.0),
                (1.0, 2.0),
            ],
        ),
        // Dissimilar (5d): counter-clockwise, not within 5° of perpendicular by the end.
        ("5d", vec![(0.0, 45.0), (0.5, 60.0), (1.0, 80.0)]),
    ] {
        let d = runs.join(case);
        std::fs::create_dir_all(&d).unwrap();
        std::fs::copy(
            Path::new(ROOT).join(format!("inputs/paper/{case}.toml")),
            d.join("scene.toml"),
        )
        .unwrap();
        std::fs::write(d.join("trajectories.csv"), pair_rows(&angles)).unwrap();
    }
    let doc = dir.join("reproduction.md");
    ok(Command::new(testing::example("reproduction_table"))
        .arg(&runs)
        .arg(&doc)
        .arg(dir.join("pictures"))
        .current_dir(ROOT));
    let text = std::fs::read_to_string(&doc).unwrap();
    let row = |case: &str| {
        text.lines()
            .find(|l| l.starts_with(&format!("| {case} |")))
            .unwrap_or_else(|| panic!("no row for {case}:\n{text}"))
            .to_string()
    };
    assert_eq!(
        row("2c"),
        "| 2c | 256², to 1 s (scene: 256², 5 s) | 2, similar | line of centres | 45.0° → 2.0° | 2.0° | clockwise | parallel: 0.75 s |"
    );
    assert_eq!(
        row("5d"),
        "| 5d | 256², to 1 s (scene: 256², 5 s) | 2, dissimilar | line of centres | 45.0° → 80.0° | 80.0° | counter-clockwise | perpendicular: not by 1 s |"
    );
    assert!(row("2d").contains("not run"), "{}", row("2d"));
    assert!(text.contains("not at their scene's grid or end time"));
    let _ = std::fs::remove_dir_all(&dir);
}

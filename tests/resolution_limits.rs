//! At the electric solver's resolution limits (2 cells between particles, 3 cells from the
//! walls), `depsim check` (scene validation) and the electric solver give the same verdict:
//! both measure with `geometry::Body::gap` and `Body::wall_clearance` and compare with the
//! constants of `physics::electrostatics::resolution`.
//!
//! The references are closed forms: two circles at centre distance d have the gap
//! `d − r1 − r2`; a circle at centre height y has the gap `y − r` to the wall y = 0. Gaps a
//! relative 1e-4 (0.23 nm at 128²) above and below each limit are placed along lines of centres
//! at several angles, including angles where no boundary sample of one circle faces the other
//! (the solver's former marker-sampled gap overestimated those by up to ~1e-3 of a cell and
//! accepted pairs that the scene check refused, docs/architecture.md).

use decomposition::Environment;
use depsim::grid::{Grid, SlabGrid};
use depsim::physics::electrostatics::resolution::{validate, MIN_GAP_CELLS, MIN_WALL_CELLS};
use depsim::scene::{Limits, Scene};

const CELLS: usize = 128;
const WIDTH_UM: f64 = 150.0;

fn h_um() -> f64 {
    WIDTH_UM / CELLS as f64
}

/// A scene of circles `(radius µm, centre µm)` on 128² cells of a 150 µm box.
fn scene(circles: &[(f64, [f64; 2])]) -> String {
    let mut s = format!("[domain]\ncells = [{CELLS}, {CELLS}]\n");
    for (r, [x, y]) in circles {
        s += &format!(
            "[[particles]]\nshape = \"circle\"\nradius = {r:?}\ncenter = [{x:?}, {y:?}]\nconductivity = 1e-5\n"
        );
    }
    s
}

/// (scene check passes, electric solver's check passes) for the circles.
fn verdicts(slab: &SlabGrid, circles: &[(f64, [f64; 2])]) -> (bool, bool, String) {
    let text = scene(circles);
    let checked = Scene::from_toml(&text, "<test>", &Limits::serial());
    let scene_ok = checked.is_ok();
    // The solver sees the same particles (built without validation when the scene is refused).
    let particles: Vec<_> = circles
        .iter()
        .map(|(r, [x, y])| depsim::physics::Particle::circle(r * 1e-6, [x * 1e-6, y * 1e-6], 1e-5))
        .collect();
    let solver = validate(slab, &particles);
    let why = match (&checked, &solver) {
        (Err(e), _) => e.to_string(),
        (_, Err(e)) => e.to_string(),
        _ => String::new(),
    };
    (scene_ok, solver.is_ok(), why)
}

#[test]
fn scene_check_and_electric_solver_agree_at_the_limits() {
    let env = Environment::init().unwrap();
    let comm = env.comm();
    let grid = Grid::new(WIDTH_UM * 1e-6, WIDTH_UM * 1e-6, CELLS, CELLS);
    let slab = SlabGrid::new(grid, comm, 5).unwrap();
    let h = h_um();
    let (r1, r2) = (9.0, 4.5);
    let mut cases = 0;
    // Pairs: the gap g = d − r1 − r2 a relative ±1e-4 about 2h.
    for angle in [0.0f64, 7.5, 22.5, 33.0, 45.0, 61.0, 80.0] {
        for (g, expect) in [
            (MIN_GAP_CELLS * h * (1.0 + 1e-4), true),
            (MIN_GAP_CELLS * h * (1.0 - 1e-4), false),
        ] {
            let d = r1 + r2 + g;
            let (c, s) = (angle.to_radians().cos(), angle.to_radians().sin());
            let a = [75.0 - 0.5 * d * c, 75.0 - 0.5 * d * s];
            let b = [75.0 + 0.5 * d * c, 75.0 + 0.5 * d * s];
            let (scene_ok, solver_ok, why) = verdicts(&slab, &[(r1, a), (r2, b)]);
            assert_eq!(
                (scene_ok, solver_ok),
                (expect, expect),
                "pair at {angle}°, gap {:.6} cells: scene {scene_ok}, solver {solver_ok}: {why}",
                g / h
            );
            cases += 1;
        }
    }
    // Walls: a circle whose gap to one side is a relative ±1e-4 about 3h, on each side.
    for side in 0..4 {
        for (g, expect) in [
            (MIN_WALL_CELLS * h * (1.0 + 1e-4), true),
            (MIN_WALL_CELLS * h * (1.0 - 1e-4), false),
        ] {
            let near = r1 + g;
            let far = WIDTH_UM - near;
            let centre = match side {
                0 => [near, 70.0],
                1 => [far, 70.0],
                2 => [70.0, near],
                _ => [70.0, far],
            };
            let (scene_ok, solver_ok, why) = verdicts(&slab, &[(r1, centre)]);
            assert_eq!(
                (scene_ok, solver_ok),
                (expect, expect),
                "wall {side}, gap {:.6} cells: scene {scene_ok}, solver {solver_ok}: {why}",
                g / h
            );
            cases += 1;
        }
    }
    assert_eq!(cases, 22);
}

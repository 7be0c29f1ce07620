//! A lone particle in a uniform field does not drift: no DEP force acts on it (the induced
//! dipole feels none in a uniform field; at the box centre the walls' images cancel by
//! symmetry, and a sub-cell offset changes that only at second order in offset / box size).
//!
//! What remains is the discretisation's sub-cell ("lattice") error: the force and velocity
//! depend on where the particle sits relative to the grid. Measured with `depsim velocities` on
//! the scene below (75 µm box, 64² cells, h = 1.17 µm, circle r = 6 µm, 1e-5 S/m, E0 = 13.3
//! kV/m) at sub-cell offsets (fx, fy) of the centre from (37.5, 37.5) µm. With the
//! discrete-charge interface row (docs/electric.md §1): |F| up to 5.2e-4 of the DEP force scale
//! ε_f E0² a = 7.55e-7 N/m at the 4 offsets below, |U| up to 9.7e-8 m/s = 0.37% of the speed
//! 2.6e-5 m/s of the 45° pair of `tests/dynamics_pairs.rs` on the same grid (before that row:
//! 6.8e-3 and 5.1%). Bounds: |F| < 1e-2 ε_f E0² a and |U| < 10% of the pair's speed, well
//! below a physical force (the pair's is 0.38 ε_f E0² a).
//!
//! What is left at 64² is partly physical: the electrode images make the box centre an
//! unstable equilibrium, and at offset (0.62, 0.44) h the velocity is 3.2e-8 and 4.7e-8 m/s at
//! 128² and 256², against 9.7e-8 at 64². Run from that offset for 2 s, the particle drifts
//! slowly away from the centre: measured 0.22 cells in x, final speed 1.4e-7 m/s = 0.55% of
//! the pair's. (Before, a 13x larger lattice force pinned it after 0.40 cells.) Bounds: less
//! than one cell, final speed below 2% of the pair's. Cost (release, 1 rank): 5 + 1 velocity
//! evaluations and a 2 s run of about 80 evaluations, about 5 s in all.

use testing::Bounded;

use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The tests take turns: one solver process at a time.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());
const H: f64 = 75.0 / 64.0;
const EPS_F: f64 = 80.0 * 8.8541878128e-12;
const E0: f64 = 1.0 / 75e-6;
const RADIUS: f64 = 6e-6;

fn particle(center: [f64; 2], sigma: f64) -> String {
    format!(
        "[[particles]]\nshape = \"circle\"\nradius = 6.0\ncenter = [{}, {}]\nconductivity = {sigma}\n",
        center[0], center[1]
    )
}

fn scene(particles: &str, end: f64) -> String {
    format!(
        r#"
[domain]
width = 75.0
height = 75.0
cells = [64, 64]
[electric]
left_potential = -0.5
right_potential = 0.5
{particles}
[time]
end = {end}
max_step = 0.05
tolerance = 0.05
[output]
directory = "out"
every = 0.1
fields = false
png = false
"#
    )
}

/// Centre at offset (fx, fy) cells from the box centre, µm.
fn at(fx: f64, fy: f64) -> [f64; 2] {
    [37.5 + fx * H, 37.5 + fy * H]
}

fn scratch(name: &str, text: &str) -> PathBuf {
    testing::scratch(&format!("lone-{name}"), text)
}

fn depsim(dir: &Path, args: &[&str]) -> Vec<u8> {
    let out = testing::depsim(1, dir, args)
        .arg("scene.toml")
        .args(if args[0] == "velocities" {
            &["--json"][..]
        } else {
            &[]
        })
        .bounded_output()
        .unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

/// (|DEP force| of particle 0, speeds of all particles) from one coupled evaluation.
fn evaluate(name: &str, particles: &str) -> (f64, Vec<f64>) {
    let dir = scratch(name, &scene(particles, 1.0));
    let v: serde_json::Value = serde_json::from_slice(&depsim(&dir, &["velocities"])).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    let p = v["particles"].as_array().unwrap();
    let norm = |x: &serde_json::Value| x[0].as_f64().unwrap().hypot(x[1].as_f64().unwrap());
    (
        norm(&p[0]["dep_force"]),
        p.iter().map(|q| norm(&q["velocity"])).collect(),
    )
}

#[test]
fn lone_particle_feels_only_lattice_noise() {
    let _lock = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let s = 45f64.to_radians();
    let d = 8.5;
    let pair = particle([37.5 - d * s.cos(), 37.5 - d * s.sin()], 1e-5)
        + &particle([37.5 + d * s.cos(), 37.5 + d * s.sin()], 1e-5);
    let (_, pair_speed) = evaluate("pair", &pair);
    let pair_speed = pair_speed[0];
    let force_scale = EPS_F * E0 * E0 * RADIUS;
    for (fx, fy) in [(0.13, 0.71), (0.37, 0.29), (0.62, 0.44), (0.81, 0.07)] {
        let (f, u) = evaluate("one", &particle(at(fx, fy), 1e-5));
        assert!(
            f < 1e-2 * force_scale,
            "offset ({fx}, {fy}) h: |F| = {f:e} N/m is {:.2e} of ε E0² a",
            f / force_scale
        );
        assert!(
            u[0] < 0.1 * pair_speed,
            "offset ({fx}, {fy}) h: |U| = {:e} m/s is {:.3} of the pair's {pair_speed:e}",
            u[0],
            u[0] / pair_speed
        );
    }
}

#[test]
fn lone_particle_stays_within_a_cell() {
    let _lock = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let s = 45f64.to_radians();
    let d = 8.5;
    let pair = particle([37.5 - d * s.cos(), 37.5 - d * s.sin()], 1e-5)
        + &particle([37.5 + d * s.cos(), 37.5 + d * s.sin()], 1e-5);
    let pair_speed = evaluate("pair-run", &pair).1[0];
    let c = at(0.62, 0.44);
    let dir = scratch("run", &scene(&particle(c, 1e-5), 2.0));
    depsim(&dir, &["run"]);
    let text = std::fs::read_to_string(dir.join("out/trajectories.csv")).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 21, "outputs at 0, 0.1, …, 2 s");
    let speed = |r: &[f64]| r[5].hypot(r[6]);
    let (first, last) = (&rows[0], rows.last().unwrap());
    let moved = (last[2] * 1e6 - c[0]).hypot(last[3] * 1e6 - c[1]) / H;
    assert!(moved < 1.0, "moved {moved:.3} cells");
    assert!(
        speed(last) < 0.02 * pair_speed,
        "speed {:e} m/s at t = 2 s ({:e} at 0), the pair's {pair_speed:e}",
        speed(last),
        speed(first)
    );
}

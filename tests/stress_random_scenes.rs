//! Property-based whole runs. Random valid scenes — 2 to 5 circles and ellipses of random size
//! (3–5 cells across the semi-minor axis, aspect up to 2.5), angle and conductivity (1e-6 to
//! 1e6 times the fluid's), placed at random at least 2 cells apart and 3 cells inside the box,
//! on a 32² to 64² grid — each run `depsim run` to the end of a few steps: exit 0 (every
//! electric and Stokes solve converged; a non-finite value or a failed solve stops a run with
//! an error), and every number in `trajectories.csv` finite; or, the stated limit, the run
//! stops with exit code 1 naming a particle driven closer to a side or another particle than
//! the electric solver resolves (at most a fifth of the cases; 1 in 157 measured). Random invalid scenes — the same
//! with one thing broken (overlap, outside the box, too close to a wall or to another
//! particle, non-positive conductivity or size, bad cells, bad times) — are refused by
//! `depsim check` with exit code 2 and a message naming the field.
//!
//! `PROPTEST_CASES` overrides the case counts (16 valid, 32 invalid by default).

use testing::Bounded;

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::fmt::Write as _;
use std::path::Path;

/// Domain side, µm.
const SIDE: f64 = 150.0;

#[derive(Debug, Clone)]
struct Body {
    ellipse: bool,
    /// Semi-minor axis, cells; aspect a/b; angle, degrees; log10 of σ_p/σ_f.
    b_cells: f64,
    aspect: f64,
    angle: f64,
    contrast: f64,
    /// Position candidates in the unit square (the first that fits is taken).
    spots: Vec<(f64, f64)>,
}

#[derive(Debug, Clone)]
struct Draw {
    cells: usize,
    bodies: Vec<Body>,
}

fn body() -> impl Strategy<Value = Body> {
    (
        any::<bool>(),
        3.2..5.0f64,
        1.0..2.5f64,
        0.0..180.0f64,
        -6.0..6.0f64,
        prop::collection::vec((0.0..1.0f64, 0.0..1.0f64), 40),
    )
        .prop_map(|(ellipse, b_cells, aspect, angle, contrast, spots)| Body {
            ellipse,
            b_cells,
            aspect: if ellipse { aspect } else { 1.0 },
            angle,
            contrast,
            spots,
        })
}

fn draw() -> impl Strategy<Value = Draw> {
    (
        prop::sample::select(vec![32usize, 40, 48, 56, 64]),
        prop::collection::vec(body(), 2..=5),
    )
        .prop_map(|(cells, bodies)| Draw { cells, bodies })
}

/// A placed particle: centre (µm), semi-axes (µm), angle (degrees), conductivity (S/m).
#[derive(Debug, Clone, Copy)]
struct Placed {
    ellipse: bool,
    center: [f64; 2],
    axes: [f64; 2],
    angle: f64,
    sigma: f64,
}

/// Places what fits: each body at its first candidate whose bounding circle stays 3 cells
/// (plus a margin) inside the box and 2 cells (plus a margin) from the others' bounding
/// circles. Fewer than 2 placed: `None`.
fn place(d: &Draw) -> Option<Vec<Placed>> {
    let h = SIDE / d.cells as f64;
    let mut placed: Vec<Placed> = Vec::new();
    for b in &d.bodies {
        let axes = [b.aspect * b.b_cells * h, b.b_cells * h];
        let r = axes[0];
        let wall = r + 3.5 * h;
        let spot = b.spots.iter().find_map(|&(u, v)| {
            let c = [
                wall + u * (SIDE - 2.0 * wall),
                wall + v * (SIDE - 2.0 * wall),
            ];
            let clear = placed
                .iter()
                .all(|p| (p.center[0] - c[0]).hypot(p.center[1] - c[1]) > p.axes[0] + r + 2.5 * h);
            (SIDE > 2.0 * wall && clear).then_some(c)
        });
        if let Some(center) = spot {
            placed.push(Placed {
                ellipse: b.ellipse,
                center,
                axes,
                angle: b.angle,
                sigma: 1e-4 * 10f64.powf(b.contrast),
            });
        }
    }
    (placed.len() >= 2).then_some(placed)
}

fn scene(cells: usize, ps: &[Placed], time: &str) -> String {
    let mut s = format!("[domain]\ncells = [{cells}, {cells}]\n");
    for p in ps {
        s.push_str("[[particles]]\n");
        if p.ellipse {
            let _ = writeln!(
                s,
                "shape = \"ellipse\"\nsemi_axes = [{}, {}]\nangle = {}",
                p.axes[0], p.axes[1], p.angle
            );
        } else {
            let _ = writeln!(s, "shape = \"circle\"\nradius = {}", p.axes[0]);
        }
        let _ = writeln!(
            s,
            "center = [{}, {}]\nconductivity = {:e}",
            p.center[0], p.center[1], p.sigma
        );
    }
    let _ = write!(
        s,
        "{time}\n[output]\ndirectory = \"out\"\nevery = 0.02\nfields = false\npng = false\n"
    );
    s
}

const TIME: &str = "[time]\nend = 0.04\nmax_step = 0.02";

fn cases(default: u32) -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// A runner with a fixed seed: the same scenes on every run (more with `PROPTEST_CASES`).
fn runner(config: Config) -> TestRunner {
    TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha))
}

fn trajectories_finite(dir: &Path) -> Result<usize, TestCaseError> {
    let rows = testing::trajectory_rows(dir);
    for r in &rows {
        prop_assert!(r.iter().all(|v| v.is_finite()), "non-finite row {r:?}");
    }
    Ok(rows.len())
}

#[test]
fn random_valid_scenes_run_to_the_end() {
    let mut runner = runner(Config {
        cases: cases(16),
        max_shrink_iters: 8,
        failure_persistence: None,
        ..Config::default()
    });
    let n = std::cell::Cell::new(0);
    let stopped = std::cell::Cell::new(0);
    runner
        .run(&draw(), |d| {
            let Some(ps) = place(&d) else {
                return Err(TestCaseError::reject("fewer than 2 particles fit"));
            };
            let text = scene(d.cells, &ps, TIME);
            n.set(n.get() + 1);
            let n = n.get();
            let dir = testing::scratch(&format!("random-valid-{n}"), &text);
            let o = testing::depsim(1, &dir, &["run", "scene.toml"])
                .bounded_output()
                .unwrap();
            let err = String::from_utf8_lossy(&o.stderr).into_owned();
            if !o.status.success() {
                // The stated limit: a particle driven to within 3 cells of a side (a conducting
                // one to its image in an electrode, say) or 2 of another, which the electric
                // solver does not resolve and the default repulsion did not hold off. The run
                // must stop there naming the particle, exit code 1 — nothing else.
                let limit = err.contains("must stay 3 grid cells")
                    || err.contains("closer than 2 grid cells");
                prop_assert!(
                    o.status.code() == Some(1) && limit,
                    "scene\n{text}\nfailed: {err}"
                );
                println!(
                    "valid scene {n}: stopped at the solver's limit: {}",
                    err.lines().last().unwrap_or("")
                );
                stopped.set(stopped.get() + 1);
                trajectories_finite(&dir)?;
                std::fs::remove_dir_all(&dir).unwrap();
                return Ok(());
            }
            prop_assert!(err.contains("finished at t = 0.04 s"), "{err}");
            let rows = trajectories_finite(&dir)?;
            // Outputs at 0, 0.02 and 0.04 s for every particle.
            prop_assert_eq!(rows, 3 * ps.len());
            println!(
                "valid scene {n}: {}² cells, {} particles, σp/σf {:?}: {}",
                d.cells,
                ps.len(),
                ps.iter()
                    .map(|p| format!("{:.0e}", p.sigma / 1e-4))
                    .collect::<Vec<_>>(),
                err.lines()
                    .find(|l| l.starts_with("finished"))
                    .unwrap_or("")
            );
            std::fs::remove_dir_all(&dir).unwrap();
            Ok(())
        })
        .unwrap();
    // Measured: 1 of 157 cases in two random sweeps stopped so (an ellipse 1.3e4 times as
    // conductive as the fluid, 3.8 cells from the right electrode and drawn to it): the limit
    // must stay the exception.
    println!(
        "{} of {} valid scenes stopped at the solver's limit",
        stopped.get(),
        n.get()
    );
    assert!(
        5 * stopped.get() <= n.get(),
        "{} of {} runs stopped at the solver's limit",
        stopped.get(),
        n.get()
    );
}

/// One way of breaking a valid scene: (key that the message must name, the text edit).
#[derive(Debug, Clone, Copy)]
enum Break {
    Overlap,
    Outside,
    NearWall,
    NearParticle,
    Conductivity(f64),
    Size,
    Cells(i64),
    EndTime(f64),
}

fn breakage() -> impl Strategy<Value = Break> {
    prop_oneof![
        Just(Break::Overlap),
        Just(Break::Outside),
        Just(Break::NearWall),
        Just(Break::NearParticle),
        prop::sample::select(vec![0.0, -1e-5, -1e3]).prop_map(Break::Conductivity),
        Just(Break::Size),
        prop::sample::select(vec![0i64, -32, 3]).prop_map(Break::Cells),
        prop::sample::select(vec![0.0, -1.0]).prop_map(Break::EndTime),
    ]
}

/// The broken scene and the key its message must name.
fn broken(d: &Draw, ps: &[Placed], how: Break) -> (String, String) {
    let h = SIDE / d.cells as f64;
    let mut ps = ps.to_vec();
    let mut cells = d.cells as i64;
    let mut time = TIME.to_string();
    let key = match how {
        Break::Overlap => {
            ps[1].center = [ps[0].center[0] + 0.5 * h, ps[0].center[1]];
            "particles[1]".to_string()
        }
        Break::Outside => {
            ps[1].center[0] = SIDE + 10.0;
            "particles[1].center".into()
        }
        Break::NearWall => {
            // Circle of radius r whose boundary is 1 cell from x = 0.
            ps[1].ellipse = false;
            ps[1].axes[1] = ps[1].axes[0];
            ps[1].center = [ps[1].axes[0] + h, 0.5 * SIDE];
            ps[0].center = [SIDE - ps[0].axes[0] - 4.0 * h, 0.5 * SIDE];
            "particles[1].center".into()
        }
        Break::NearParticle => {
            // Two circles 1 cell apart along x at mid-height.
            for p in &mut ps[..2] {
                p.ellipse = false;
                p.axes[1] = p.axes[0];
            }
            let (r0, r1) = (ps[0].axes[0], ps[1].axes[0]);
            let x0 = 0.5 * SIDE - 0.5 * (r0 + r1 + h);
            ps[0].center = [x0, 0.5 * SIDE];
            ps[1].center = [x0 + r0 + r1 + h, 0.5 * SIDE];
            ps.truncate(2);
            "particles[1]".into()
        }
        Break::Conductivity(s) => {
            ps[0].sigma = s;
            "particles[0].conductivity".into()
        }
        Break::Size => {
            // A semi-minor axis of 1.5 cells (3 are needed).
            ps[0].axes[1] = 1.5 * h;
            ps[0].axes[0] = if ps[0].ellipse { 3.0 * h } else { 1.5 * h };
            if ps[0].ellipse {
                "particles[0].semi_axes"
            } else {
                "particles[0].radius"
            }
            .into()
        }
        Break::Cells(c) => {
            cells = c;
            "domain.cells".into()
        }
        Break::EndTime(t) => {
            time = format!("[time]\nend = {t}\nmax_step = 0.02");
            "time.end".into()
        }
    };
    let mut text = scene(cells.max(1) as usize, &ps, &time);
    if let Break::Cells(c) = how {
        text = text.replacen(
            &format!("cells = [{}, {}]", cells.max(1), cells.max(1)),
            &format!("cells = [{c}, {}]", d.cells),
            1,
        );
    }
    (text, key)
}

#[test]
fn random_invalid_scenes_are_refused_by_name() {
    let mut runner = runner(Config {
        cases: cases(32),
        max_shrink_iters: 8,
        failure_persistence: None,
        ..Config::default()
    });
    let n = std::cell::Cell::new(0);
    runner
        .run(&(draw(), breakage()), |(d, how)| {
            let Some(ps) = place(&d) else {
                return Err(TestCaseError::reject("fewer than 2 particles fit"));
            };
            let (text, key) = broken(&d, &ps, how);
            n.set(n.get() + 1);
            let n = n.get();
            let dir = testing::scratch(&format!("random-invalid-{n}"), &text);
            let o = testing::depsim(1, &dir, &["check", "scene.toml"])
                .bounded_output()
                .unwrap();
            let err = String::from_utf8_lossy(&o.stderr).into_owned();
            prop_assert_eq!(
                o.status.code(),
                Some(2),
                "{:?}: scene\n{}\n{}",
                how,
                text,
                err
            );
            prop_assert!(
                err.contains(&format!("scene.toml: {key}")),
                "{:?}: message does not name {}: {}\nscene\n{}",
                how,
                key,
                err,
                text
            );
            prop_assert!(!err.contains("panicked"), "{err}");
            std::fs::remove_dir_all(&dir).unwrap();
            Ok(())
        })
        .unwrap();
}

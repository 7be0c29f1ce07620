//! Rigid-body velocities against an independent body-fitted finite-element reference.
//!
//! `tests/data/fem_reference.json` holds velocities computed by `benchmarks/fem` (curved
//! Taylor–Hood P6/P5 with NGSolve, estimated errors ≤ 6e-8; written by
//! `benchmarks/fem/ci_data.py`) for DEP-driven pairs of circles and ellipses and for lone
//! bodies driven by an external force or torque, each with the depsim scene of the same
//! problem. The velocity tests run `depsim velocities --json` on the scenes at 256² and 512²
//! and assert issue 14's targets:
//!
//! | grid | translation (pairs) | rotation (pairs) | lone body, driven component |
//! |---|---|---|---|
//! | 256² | 0.5% | 1% | 1.6e-3 |
//! | 512² | 0.1% | 0.2% | 4e-4 |
//!
//! Translation error: `max_k |U_k − U_ref,k| / max_k |U_ref,k|`; rotation error:
//! `max_k |Ω_k − Ω_ref,k| / (max_k |U_ref,k| / L)`, L the largest semi-axis; lone body: the
//! relative error of the driven component (the lone-body bounds are the second-order path to
//! the 1e-4 the issue sets at 1024²).
//!
//! - The lone bodies (a circle and a 2:1 ellipse at 30°, force along x, along y, torque)
//!   with the interface coupling (`[fluid] coupling = "interface"`), at 512²: run in CI
//!   (about 15 s). The same bound is checked to fail for the multiblob coupling's lone-circle
//!   torque (2.3e-3, issue 14's floor), so the test tells the two apart. At 256² the
//!   interface coupling meets the lone-body bound except the ellipse's torque, 1.60e-3 against
//!   1.6e-3 (docs/hydrodynamics.md §11): its tips have a radius of curvature of 3.8 cells there.
//! - The DEP-driven pairs at 256² and 512², ignored: they still fail, and their errors are
//!   dominated by the electric forces (docs/hydrodynamics.md §11). Run it with
//!   `cargo test --release --test fem_reference -- --ignored --nocapture`.
//!
//! The DEP forces and torques of the same pairs (`depsim forces --json`) are checked against
//! the reference's Maxwell-stress forces in two more tests, at 256² and 512², each on 1 rank
//! and (256²) 2 ranks, which must agree bitwise:
//! - `dep_forces_keep_their_measured_accuracy` (always run) bounds the errors by 1.5 times the
//!   largest error over these six pairs measured at 782f37a (`benchmarks/fem/electric_forces.py`,
//!   docs/electric.md §8): force 6.24e-3 / 9.29e-4, torque 8.49e-3 / 1.60e-3, net force
//!   6.48e-3 / 1.45e-3 (256² / 512²). It fails when the force evaluation or the potential
//!   loses accuracy;
//! - `dep_forces_reach_the_issue_targets` (ignored) is the gate of the accuracy goal,
//!   force errors ≤ 1e-3 at 256² and ≤ 2e-4 at 512²; today's forces fail it.
//!
//! Force error `max_k |F_k − F_ref,k| / |F_ref,k|`; torque error
//! `max_k |τ_k − τ_ref,k| / max(|τ_ref,k|, F_max a_k)` (`F_max = max_j |F_ref,j|`, `a_k` the
//! body's largest semi-axis: a circle's DC torque is zero); net-force error
//! `|Σ F_k − Σ F_ref,k| / F_max`.

use serde_json::Value;
use testing::{depsim, scratch, with_keys, Bounded};

const DATA: &str = include_str!("data/fem_reference.json");

fn f(v: &Value) -> f64 {
    v.as_f64().expect("a number")
}

/// (translation, rotation) errors of a pair, or (driven-component error, 0) of a lone body.
fn errors(case: &Value, out: &Value) -> (f64, f64) {
    let refp = case["particles"].as_array().unwrap();
    let got = out["particles"].as_array().unwrap();
    assert_eq!(refp.len(), got.len(), "{}: particle count", case["name"]);
    let vel = |p: &Value| [f(&p["velocity"][0]), f(&p["velocity"][1])];
    let kind = case["kind"].as_str().unwrap();
    if kind != "pair" {
        let (u, ur) = (vel(&got[0]), vel(&refp[0]));
        let (w, wr) = (
            f(&got[0]["angular_velocity"]),
            f(&refp[0]["angular_velocity"]),
        );
        let e = match kind {
            "force_x" => (u[0] - ur[0]).abs() / ur[0].abs(),
            "force_y" => (u[1] - ur[1]).abs() / ur[1].abs(),
            "torque" => (w - wr).abs() / wr.abs(),
            other => panic!("unknown kind {other}"),
        };
        return (e, 0.0);
    }
    let vmax = refp
        .iter()
        .map(|p| vel(p)[0].hypot(vel(p)[1]))
        .fold(0.0, f64::max);
    let l = f(&case["largest_semi_axis"]);
    let (mut et, mut er) = (0.0f64, 0.0f64);
    for (g, r) in got.iter().zip(refp) {
        let (u, ur) = (vel(g), vel(r));
        et = et.max((u[0] - ur[0]).hypot(u[1] - ur[1]) / vmax);
        er = er.max((f(&g["angular_velocity"]) - f(&r["angular_velocity"])).abs() / (vmax / l));
    }
    (et, er)
}

/// The errors of `depsim velocities --json` on `case`'s scene at `nx` cells with the given
/// `[fluid] coupling`.
fn velocity_errors(case: &Value, nx: usize, coupling: &str) -> (f64, f64) {
    let name = case["name"].as_str().unwrap();
    // The references themselves are far more accurate than the bounds.
    assert!(
        f(&case["reference_error"]) < 1e-6,
        "{name}: reference error"
    );
    let scene = with_keys(
        &scene_at(case, nx),
        &[("fluid.coupling", &format!("\"{coupling}\""))],
    );
    let v = run_json("velocities", &format!("{name}-{coupling}"), &scene, nx, 1);
    errors(case, &v)
}

/// Every pair (`pairs`) or every lone body at the `grids` with `coupling`: the failures
/// beyond the targets, each line printed.
fn check_velocities(pairs: bool, coupling: &str, grids: &[&str]) -> Vec<String> {
    let data: Value = serde_json::from_str(DATA).expect("tests/data/fem_reference.json");
    let mut failures = Vec::new();
    for grid in grids {
        let t = &data["targets"][grid];
        let nx: usize = grid.parse().unwrap();
        for case in data["cases"].as_array().unwrap() {
            if (case["kind"] == "pair") != pairs {
                continue;
            }
            let name = case["name"].as_str().unwrap();
            let (a, b) = velocity_errors(case, nx, coupling);
            let ok = if pairs {
                a <= f(&t["translation"]) && b <= f(&t["rotation"])
            } else {
                a <= f(&t["lone"])
            };
            println!(
                "{name:60} {nx:5}² {coupling:9} {a:.2e} {b:.2e}  {}",
                if ok { "ok" } else { "FAILS" }
            );
            if !ok {
                failures.push(format!("{name} at {nx}²: errors {a:.2e}, {b:.2e}"));
            }
        }
    }
    failures
}

#[test]
fn lone_body_mobilities_match_the_body_fitted_reference() {
    let failures = check_velocities(false, "interface", &["512"]);
    assert!(
        failures.is_empty(),
        "beyond issue 14's lone-body targets:\n{}",
        failures.join("\n")
    );
    // The multiblob coupling's floor: the lone circle's rotation is beyond the same bound.
    let data: Value = serde_json::from_str(DATA).unwrap();
    let torque = data["cases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "lone_circle/torque")
        .expect("the lone circle's torque case");
    let (e, _) = velocity_errors(torque, 512, "multiblob");
    let bound = f(&data["targets"]["512"]["lone"]);
    println!("lone_circle/torque 512² multiblob {e:.2e} (bound {bound:.1e})");
    assert!(
        e > bound,
        "the multiblob coupling now meets the lone-body bound ({e:.2e} <= {bound:.1e}): \
         tighten the bound"
    );
}

#[test]
#[ignore = "DEP-driven pairs: the electric force errors dominate and exceed issue 14's targets"]
fn dep_driven_pair_velocities_match_the_body_fitted_reference() {
    let failures = check_velocities(true, "interface", &["256", "512"]);
    assert!(
        failures.is_empty(),
        "beyond issue 14's targets:\n{}",
        failures.join("\n")
    );
}

/// The depsim scene of `case` at `nx` cells across.
fn scene_at(case: &Value, nx: usize) -> String {
    let ny = (nx as f64 * f(&case["aspect"])).round() as usize;
    case["scene"]
        .as_str()
        .unwrap()
        .replace("{nx}", &nx.to_string())
        .replace("{ny}", &ny.to_string())
}

/// `depsim COMMAND scene.toml --json` on `ranks` ranks, parsed.
fn run_json(command: &str, name: &str, scene: &str, nx: usize, ranks: usize) -> Value {
    let dir = scratch(
        &format!("fem-{command}-{}-{nx}-{ranks}", name.replace('/', "-")),
        scene,
    );
    let out = depsim(ranks, &dir, &[command, "scene.toml", "--json"])
        .bounded_output()
        .unwrap();
    assert!(
        out.status.success(),
        "{name} at {nx}² on {ranks} ranks: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
    serde_json::from_slice(&out.stdout).unwrap()
}

/// (force, torque, net-force) errors of `out` against the reference forces `dep`.
fn force_errors(dep: &Value, out: &Value) -> [f64; 3] {
    let refp = dep["particles"].as_array().unwrap();
    let got = out["particles"].as_array().unwrap();
    assert_eq!(refp.len(), got.len(), "particle count");
    let v2 = |v: &Value| [f(&v[0]), f(&v[1])];
    let fmax = refp
        .iter()
        .map(|p| v2(&p["force"])[0].hypot(v2(&p["force"])[1]))
        .fold(0.0, f64::max);
    let (mut ef, mut et, mut net) = (0.0f64, 0.0f64, [0.0; 2]);
    for ((g, r), a) in got
        .iter()
        .zip(refp)
        .zip(dep["semi_axes"].as_array().unwrap())
    {
        let (fg, fr) = (v2(&g["force"]), v2(&r["force"]));
        ef = ef.max((fg[0] - fr[0]).hypot(fg[1] - fr[1]) / fr[0].hypot(fr[1]));
        let (tg, tr) = (f(&g["torque"]), f(&r["torque"]));
        et = et.max((tg - tr).abs() / tr.abs().max(fmax * f(a)));
        net = [net[0] + fg[0] - fr[0], net[1] + fg[1] - fr[1]];
    }
    [ef, et, net[0].hypot(net[1]) / fmax]
}

/// Runs every DEP pair of the data at 256² and 512² and checks the errors against
/// `bounds[grid] = [force, torque, net]`; 256² also on 2 ranks, bitwise equal to 1 rank.
fn check_dep_forces(bounds: &[(usize, [f64; 3])]) {
    let data: Value = serde_json::from_str(DATA).expect("tests/data/fem_reference.json");
    let mut failures = Vec::new();
    let pairs: Vec<&Value> = data["cases"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c.get("dep").is_some())
        .collect();
    assert!(pairs.len() >= 6, "DEP pairs in the data: {}", pairs.len());
    for &(nx, bound) in bounds {
        for case in &pairs {
            let name = case["name"].as_str().unwrap();
            let dep = &case["dep"];
            assert!(f(&dep["reference_error"]) < 1e-7, "{name}: reference error");
            let scene = scene_at(case, nx);
            let out = run_json("forces", name, &scene, nx, 1);
            if nx == 256 {
                let two = run_json("forces", name, &scene, nx, 2);
                assert_eq!(
                    out["particles"], two["particles"],
                    "{name} at {nx}²: 1 and 2 ranks differ"
                );
            }
            let e = force_errors(dep, &out);
            let ok = e.iter().zip(&bound).all(|(e, b)| e <= b);
            println!(
                "{name:60} {nx:5}²  force {:.2e} torque {:.2e} net {:.2e}  {}",
                e[0],
                e[1],
                e[2],
                if ok { "ok" } else { "FAILS" }
            );
            if !ok {
                failures.push(format!(
                    "{name} at {nx}²: force {:.2e}, torque {:.2e}, net {:.2e} against {bound:?} (force, torque, net)",
                    e[0], e[1], e[2]
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn dep_forces_keep_their_measured_accuracy() {
    // 1.5 x the largest errors over these pairs measured at 782f37a (module doc).
    check_dep_forces(&[
        (256, [1.5 * 6.24e-3, 1.5 * 8.49e-3, 1.5 * 6.48e-3]),
        (512, [1.5 * 9.29e-4, 1.5 * 1.60e-3, 1.5 * 1.45e-3]),
    ]);
}

#[test]
#[ignore = "accuracy goal of the DEP forces (issue 14): today's forces fail it"]
fn dep_forces_reach_the_issue_targets() {
    check_dep_forces(&[(256, [1e-3, 1e-3, 1e-3]), (512, [2e-4, 2e-4, 2e-4])]);
}

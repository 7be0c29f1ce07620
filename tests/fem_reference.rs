//! Rigid-body velocities against an independent body-fitted finite-element reference.
//!
//! `tests/data/fem_reference.json` holds velocities computed by `benchmarks/fem` (curved
//! Taylor–Hood P6/P5 with NGSolve, estimated errors ≤ 6e-8; written by
//! `benchmarks/fem/ci_data.py`) for DEP-driven pairs of circles and ellipses and for lone
//! bodies driven by an external force or torque, each with the depsim scene of the same
//! problem. This test runs `depsim velocities --json` on every scene at 256² and 512² and
//! asserts issue 14's targets:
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
//! This is the acceptance gate for the sharp-interface rigid-body solver, so it is ignored:
//! the immersed-boundary method of today fails it (measured with ac4086a: the ellipse pair's
//! translation error is 3.45% at 256² and 0.89% at 512², the lone circle's rotation mobility
//! 2.3e-3 at 512²; docs/hydrodynamics.md, "Accuracy against a body-fitted reference").
//! Run it with `cargo test --release --test fem_reference -- --ignored --nocapture`.

use serde_json::Value;
use testing::{depsim, scratch, Bounded};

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

#[test]
#[ignore = "acceptance gate for the sharp-interface rigid-body solver (issue 14): today's IB method fails it"]
fn velocities_match_the_body_fitted_reference() {
    let data: Value = serde_json::from_str(DATA).expect("tests/data/fem_reference.json");
    let mut failures = Vec::new();
    for (grid, t) in data["targets"].as_object().unwrap() {
        let nx: usize = grid.parse().unwrap();
        for case in data["cases"].as_array().unwrap() {
            let name = case["name"].as_str().unwrap();
            // The references themselves are far more accurate than the bounds.
            assert!(
                f(&case["reference_error"]) < 1e-6,
                "{name}: reference error"
            );
            let ny = (nx as f64 * f(&case["aspect"])).round() as usize;
            let scene = case["scene"]
                .as_str()
                .unwrap()
                .replace("{nx}", &nx.to_string())
                .replace("{ny}", &ny.to_string());
            let dir = scratch(&format!("fem-{}-{nx}", name.replace('/', "-")), &scene);
            let out = depsim(1, &dir, &["velocities", "scene.toml", "--json"])
                .bounded_output()
                .unwrap();
            assert!(
                out.status.success(),
                "{name} at {nx}²: {}",
                String::from_utf8_lossy(&out.stderr)
            );
            let _ = std::fs::remove_dir_all(&dir);
            let v: Value = serde_json::from_slice(&out.stdout).unwrap();
            let (a, b) = errors(case, &v);
            let ok = if case["kind"] == "pair" {
                a <= f(&t["translation"]) && b <= f(&t["rotation"])
            } else {
                a <= f(&t["lone"])
            };
            println!(
                "{name:60} {nx:5}²  {a:.2e} {b:.2e}  {}",
                if ok { "ok" } else { "FAILS" }
            );
            if !ok {
                failures.push(format!("{name} at {nx}²: errors {a:.2e}, {b:.2e}"));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "beyond issue 14's targets:\n{}",
        failures.join("\n")
    );
}

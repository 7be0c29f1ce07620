//! `depsim run` with `[fluid] model = "navier-stokes"`: the same trajectories and HDF5 from 1
//! and 2 ranks, a restart that continues bitwise (the flow is in the checkpoint), the Stokes
//! limit (the inertial correction to the trajectories is first order in the density, and
//! small in water), and `auto` switching to Navier–Stokes when the particle Reynolds number
//! asks for it.

use testing::Bounded;

use std::path::Path;
use testing::{depsim, scratch, trajectory_rows};

/// The test scene (tests/inputs/two_circles.toml), fluid model and density set per run.
fn scene(model: &str, density: f64, fields: bool) -> String {
    let (model, density, fields) = (
        format!("{model:?}"),
        format!("{density:?}"),
        fields.to_string(),
    );
    testing::two_circles(&[
        ("fluid.model", &model),
        ("fluid.density", &density),
        ("output.fields", &fields),
        ("output.png", "false"),
    ])
}

/// Runs and returns stderr.
fn run(ranks: usize, dir: &Path, extra: &[&str]) -> String {
    let out = depsim(ranks, dir, &["run", "scene.toml"])
        .args(extra)
        .bounded_output()
        .expect("mpirun not found: install OpenMPI (scripts/setup.sh)");
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(out.status.success(), "{ranks} ranks {extra:?}: {err}");
    err
}

#[test]
fn navier_stokes_run_is_rank_independent_and_restarts_bitwise() {
    let text = scene("navier-stokes", 1000.0, true);
    let (one, two) = (scratch("ns-one", &text), scratch("ns-two", &text));
    let log = run(1, &one, &[]);
    assert!(log.contains("fluid model: Navier–Stokes"), "{log}");
    run(2, &two, &[]);
    let rows = |d: &Path| std::fs::read_to_string(d.join("out/trajectories.csv")).unwrap();
    assert_eq!(
        rows(&one),
        rows(&two),
        "trajectories differ between 1 and 2 ranks"
    );
    for k in 0..3 {
        let f = format!("out/fields_{k:06}.h5");
        testing::same_h5(&one.join(&f), &two.join(&f));
    }
    // Drop what came after the t = 0.05 checkpoint and continue on 2 ranks.
    let cut = scratch("ns-cut", &text);
    std::fs::create_dir_all(cut.join("out")).unwrap();
    for e in std::fs::read_dir(one.join("out")).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, cut.join("out").join(p.file_name().unwrap())).unwrap();
    }
    let mut cks: Vec<_> = std::fs::read_dir(cut.join("out"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with("checkpoint_")
        })
        .collect();
    cks.sort();
    assert_eq!(cks.len(), 2, "checkpoints at 0.05 and 0.1 s: {cks:?}");
    std::fs::remove_file(&cks[1]).unwrap();
    std::fs::remove_file(cut.join("out/fields_000002.h5")).unwrap();
    let log = run(2, &cut, &["--restart", "out"]);
    assert!(log.contains("Navier–Stokes (as in the checkpoint"), "{log}");
    assert_eq!(rows(&cut), rows(&one), "restarted trajectories differ");
    testing::same_h5(
        &one.join("out/fields_000002.h5"),
        &cut.join("out/fields_000002.h5"),
    );
    for d in [one, two, cut] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

/// Largest difference of position and of velocity between two runs at the first output
/// after the start (t = 0.05 s, one step), and the largest distance travelled by then.
///
/// Only the first step: later, the runs' slightly different positions cross sub-cell events of
/// the 96² discretisation (a grid node changing sides of an interface) at different times,
/// which jumps the velocities by ~0.5% (measured: the t = 0.1 s deviation jumps by 1.8e-9 m
/// between ρ = 800 and 900 and is linear on either side).
fn deviation(a: &[Vec<f64>], b: &[Vec<f64>]) -> (f64, f64, f64) {
    let (mut dx, mut dv, mut travel) = (0.0f64, 0.0f64, 0.0f64);
    for k in 0..2 {
        let (s, ra, rb) = (&a[k], &a[2 + k], &b[2 + k]);
        assert_eq!((ra[0], rb[0]), (0.05, 0.05));
        dx = dx.max((ra[2] - rb[2]).hypot(ra[3] - rb[3]));
        dv = dv.max((ra[5] - rb[5]).hypot(ra[6] - rb[6]));
        travel = travel.max((ra[2] - s[2]).hypot(ra[3] - s[3]));
    }
    (dx, dv, travel)
}

#[test]
fn inertia_is_a_first_order_correction_in_the_density() {
    let rows = |model: &str, density: f64| {
        let dir = scratch(
            &format!("ns-limit-{model}-{density}"),
            &scene(model, density, false),
        );
        run(1, &dir, &[]);
        let r = trajectory_rows(&dir);
        std::fs::remove_dir_all(dir).unwrap();
        r
    };
    let stokes = rows("stokes", 1000.0);
    let (d_water, v_water, travel) = deviation(&rows("navier-stokes", 1000.0), &stokes);
    let (d_light, v_light, _) = deviation(&rows("navier-stokes", 250.0), &stokes);
    println!(
        "travelled {travel:.3e} m; Navier–Stokes − Stokes: {d_water:.3e} m, {v_water:.3e} m/s (ρ = 1000), \
         {d_light:.3e} m, {v_light:.3e} m/s (ρ = 250)"
    );
    // Water: the channel's viscous time ρH²/(π²μ) = 2.3 ms against the 0.05 s step.
    assert!(d_water < 1e-2 * travel, "{d_water} vs travel {travel}");
    // A regular perturbation in ρ: the deviation scales with it (4 for a fourfold density).
    for (w, l) in [(d_water, d_light), (v_water, v_light)] {
        assert!((3.6..4.4).contains(&(w / l)), "ratio {}", w / l);
    }
}

#[test]
fn auto_switches_to_navier_stokes_at_a_large_reynolds_number() {
    // ρ = 1e6 kg/m³ makes the particle Reynolds number about 0.05.
    let dir = scratch("ns-auto", &scene("auto", 1e6, false));
    let log = run(1, &dir, &[]);
    assert!(log.contains("fluid model: Navier–Stokes (auto"), "{log}");
    let water = scratch("ns-auto-water", &scene("auto", 1000.0, false));
    let log = run(1, &water, &[]);
    assert!(log.contains("fluid model: Stokes (auto"), "{log}");
    for d in [dir, water] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

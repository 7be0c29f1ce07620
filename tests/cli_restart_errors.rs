//! `depsim run --restart DIR`: what a restart may change and what it refuses.
//!
//! - Without a scene, the run continues with the scene its checkpoint holds (also written as
//!   `DIR/scene.toml`).
//! - `[time] end` may grow: the continued run equals a run started with the later end, byte
//!   for byte (the earlier end is an output time, where both runs' steps land).
//! - `[output]` may change: the outputs after the checkpoint follow the new schedule.
//! - A key that changes the physics or the discretisation is refused with exit code 2, the key
//!   named, and nothing in the run directory is changed; so is a run already at its end.

use std::path::Path;
use testing::{copy_dir, dir_contents as contents};

fn depsim(dir: &Path, args: &[&str]) -> (Option<i32>, String) {
    testing::depsim_stderr(1, dir, args)
}

/// `depsim run SCENE --restart out` on `ranks` fails with exit code 2, `needles` in its
/// message, and leaves every file of `out` as it was.
fn refused_on(ranks: usize, dir: &Path, scene: &str, needles: &[&str]) {
    let out = dir.join("out");
    let before = contents(&out);
    let (code, err) = testing::depsim_stderr(ranks, dir, &["run", scene, "--restart", "out"]);
    assert_eq!(code, Some(2), "{ranks} rank(s): {err}");
    for n in needles {
        assert!(err.contains(n), "{ranks} rank(s): {n:?} not in: {err}");
    }
    assert!(
        contents(&out) == before,
        "{ranks} rank(s): a refused restart changed the run directory"
    );
}

fn refused(dir: &Path, scene: &str, needles: &[&str]) {
    refused_on(1, dir, scene, needles);
}

fn quiet(keys: &[(&str, &str)]) -> String {
    let mut k = vec![("output.fields", "false"), ("output.png", "false")];
    k.extend_from_slice(keys);
    testing::two_circles(&k)
}

fn rows(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("out/trajectories.csv")).unwrap()
}

#[test]
fn changes_to_physics_are_refused_and_nothing_is_touched() {
    let dir = testing::scratch("restart-refused", &quiet(&[("time.end", "0.15")]));
    let (code, err) = depsim(&dir, &["run", "scene.toml"]);
    assert_eq!(code, Some(0), "{err}");
    for (keys, named) in [
        (vec![("time.max_step", "0.025")], "time.max_step: 0.05 in the checkpoint's scene, 0.025 in this one"),
        (vec![("domain.cells", "[128, 128]")], "domain.cells: [96, 96] in the checkpoint's scene, [128, 128] in this one"),
        (vec![("solver.fluid_tolerance", "1e-7")], "solver.fluid_tolerance: absent (the default) in the checkpoint's scene, 1e-7 in this one"),
        (vec![("fluid.conductivity", "2e-4")], "fluid.conductivity"),
    ] {
        std::fs::write(dir.join("other.toml"), quiet(&[("time.end", "0.15")].into_iter().chain(keys).collect::<Vec<_>>())).unwrap();
        refused(&dir, "other.toml", &[named, "a restart may change only [time] end and the [output] section"]);
    }
    // Complete: its newest checkpoint is at its end.
    refused(
        &dir,
        "scene.toml",
        &["time.end: the run is already complete", "extend [time] end"],
    );
    let (code, err) = depsim(&dir, &["run", "--restart", "out"]);
    assert_eq!(code, Some(2), "{err}");
    // On 2 ranks: the ranks agree on the refusal (the last other.toml changed
    // fluid.conductivity), and on a complete run.
    refused_on(
        2,
        &dir,
        "other.toml",
        &["fluid.conductivity: absent (the default) in the checkpoint's scene, 0.0002"],
    );
    refused_on(2, &dir, "scene.toml", &["the run is already complete"]);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_restart_without_a_scene_runs_the_checkpoint_s_scene_and_may_extend_the_end() {
    // The run to 0.2 s, uninterrupted.
    let long = testing::scratch("restart-long", &quiet(&[("time.end", "0.2")]));
    let (code, err) = depsim(&long, &["run", "scene.toml"]);
    assert_eq!(code, Some(0), "{err}");
    // The same scene to 0.1 s, then continued to 0.2 s.
    let short = testing::scratch("restart-short", &quiet(&[("time.end", "0.1")]));
    let (code, err) = depsim(&short, &["run", "scene.toml"]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(
        std::fs::read_to_string(short.join("out/scene.toml")).unwrap(),
        quiet(&[("time.end", "0.1")]),
        "the scene is written next to the outputs"
    );
    std::fs::write(short.join("longer.toml"), quiet(&[("time.end", "0.2")])).unwrap();
    let (code, err) = depsim(&short, &["run", "longer.toml", "--restart", "out"]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(rows(&short), rows(&long), "continued to a later end");
    assert_eq!(
        std::fs::read_to_string(short.join("out/scene.toml")).unwrap(),
        quiet(&[("time.end", "0.2")]),
        "the scene of the continued run"
    );

    // Killed after its 0.1 s checkpoint: `--restart out` alone continues with the stored
    // scene to the end, as the uninterrupted run.
    let cut = testing::scratch("restart-noscene", "not a scene: the run must not read it");
    copy_dir(&long.join("out"), &cut.join("out"));
    let cks = depsim::io::checkpoint::list(&cut.join("out")).unwrap();
    std::fs::remove_file(&cks[0]).unwrap();
    std::fs::remove_file(&cks[1]).unwrap();
    let (code, err) = depsim(&cut, &["run", "--restart", "out"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        err.contains("scene: the scene stored in out/checkpoint_"),
        "{err}"
    );
    assert_eq!(rows(&cut), rows(&long));

    // Another output schedule from the 0.1 s checkpoint: rows at 0, 0.05, 0.1 as before,
    // then every 0.025 s.
    let again = testing::scratch("restart-every", "");
    copy_dir(&cut.join("out"), &again.join("out"));
    let cks = depsim::io::checkpoint::list(&again.join("out")).unwrap();
    std::fs::remove_file(&cks[0]).unwrap();
    std::fs::remove_file(&cks[1]).unwrap();
    std::fs::write(
        again.join("scene.toml"),
        quiet(&[
            ("time.end", "0.2"),
            ("output.every", "0.025"),
            ("output.checkpoint_every", "0.1"),
        ]),
    )
    .unwrap();
    let (code, err) = depsim(&again, &["run", "scene.toml", "--restart", "out"]);
    assert_eq!(code, Some(0), "{err}");
    let times: Vec<f64> = rows(&again)
        .lines()
        .skip(1)
        .step_by(2)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    // Output times are k · every on each schedule (6 · 0.025 = 0.15000000000000002).
    let expected: Vec<f64> = (0..3)
        .map(|k| k as f64 * 0.05)
        .chain((5..9).map(|k| k as f64 * 0.025))
        .collect();
    assert_eq!(times, expected);
    let (a, b) = (rows(&long), rows(&again));
    let head = |s: &str| s.lines().take(7).map(str::to_string).collect::<Vec<_>>();
    assert_eq!(head(&b), head(&a), "rows up to the checkpoint kept");
    for d in [long, short, cut, again] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

/// A scene without `[time] max_step` (as the default scene): the proposed step may be
/// infinite at a checkpoint, which is written and restarted from on 2 ranks to the
/// uninterrupted trajectories byte for byte. (The checkpoint write refused it as non-finite.)
#[test]
fn a_run_without_a_step_cap_checkpoints_and_restarts() {
    let text: String = quiet(&[("time.end", "0.2")])
        .lines()
        .filter(|l| !l.starts_with("max_step"))
        .map(|l| format!("{l}\n"))
        .collect();
    let whole = testing::scratch("restart-nocap", &text);
    let (code, err) = depsim(&whole, &["run", "scene.toml"]);
    assert_eq!(code, Some(0), "{err}");
    let cut = testing::scratch("restart-nocap-cut", &text);
    copy_dir(&whole.join("out"), &cut.join("out"));
    let cks = depsim::io::checkpoint::list(&cut.join("out")).unwrap();
    assert!(cks.len() >= 2, "{cks:?}");
    std::fs::remove_file(&cks[0]).unwrap();
    let (code, err) = testing::depsim_stderr(2, &cut, &["run", "--restart", "out"]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(rows(&cut), rows(&whole));
    for d in [whole, cut] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

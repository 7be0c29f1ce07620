//! `depsim run` end to end on a small coupled scene: the same trajectories and HDF5 series
//! from 1 and 2 ranks, and a run restarted from a checkpoint (on another rank count)
//! repeating the uninterrupted one byte for byte, its plots included.

use std::path::{Path, PathBuf};

/// Two similar circles at 45° (tests/inputs/two_circles.toml): they start turning clockwise
/// toward the field.
fn scene() -> String {
    testing::TWO_CIRCLES.to_string()
}

/// The same pair in a 100 kHz AC field, the particles at ε_r = 2.5: both parts of the
/// amplitude go through the run, its outputs and its checkpoints.
fn ac_scene() -> String {
    let s = testing::with_keys(&scene(), &[("electric.frequency", "1e5")]);
    s.replace(
        "conductivity = 1e-5\n",
        "conductivity = 1e-5\nrelative_permittivity = 2.5\n",
    )
}

fn scratch(name: &str, text: &str) -> PathBuf {
    testing::scratch(&format!("cli-run-{name}"), text)
}

fn depsim(ranks: usize, dir: &Path, extra: &[&str]) {
    let args: Vec<&str> = ["run", "scene.toml"].iter().chain(extra).copied().collect();
    testing::depsim_stdout(ranks, dir, &args);
}

fn rows(dir: &Path) -> Vec<String> {
    std::fs::read_to_string(dir.join("out/trajectories.csv"))
        .unwrap()
        .lines()
        .map(str::to_string)
        .collect()
}

#[test]
fn coupled_run_is_rank_independent_and_restarts_bitwise() {
    check_run("dc", &scene());
}

#[test]
fn ac_run_is_rank_independent_and_restarts_bitwise() {
    let text = ac_scene();
    assert_eq!(text.matches("relative_permittivity = 2.5").count(), 2);
    check_run("ac", &text);
}

fn check_run(kind: &str, text: &str) {
    let (one, two) = (
        scratch(&format!("{kind}-one"), text),
        scratch(&format!("{kind}-two"), text),
    );
    depsim(1, &one, &[]);
    depsim(2, &two, &[]);
    let r = rows(&one);
    assert_eq!(r[0], "time,particle,x,y,angle,vx,vy,omega,fx,fy,torque");
    assert_eq!(
        r.len(),
        1 + 3 * 2,
        "outputs at 0, 0.05, 0.1 s for 2 particles"
    );
    // Similar particles at 45° turn clockwise: the relative velocity of the small one has a
    // negative component along θ̂ = (−1, 1)/√2.
    let v: Vec<Vec<f64>> = r[1..3]
        .iter()
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    let (dvx, dvy) = (v[1][5] - v[0][5], v[1][6] - v[0][6]);
    assert!(
        dvy - dvx < 0.0,
        "relative velocity ({dvx:e}, {dvy:e}) is not clockwise"
    );
    assert_eq!(r, rows(&two), "trajectories differ between 1 and 2 ranks");
    for k in 0..3 {
        let f = format!("out/fields_{k:06}.h5");
        testing::same_h5(&one.join(&f), &two.join(&f));
    }
    // Kill after the t = 0.05 checkpoint: drop what came later, restart on 2 ranks.
    let cut = scratch(&format!("{kind}-cut"), text);
    std::fs::create_dir_all(cut.join("out")).unwrap();
    for e in std::fs::read_dir(one.join("out")).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, cut.join("out").join(p.file_name().unwrap())).unwrap();
    }
    let mut cks: Vec<PathBuf> = std::fs::read_dir(cut.join("out"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.file_name()
                .unwrap()
                .to_str()
                .unwrap()
                .starts_with("checkpoint_")
        })
        .collect();
    cks.sort();
    assert_eq!(cks.len(), 2, "checkpoints at 0.05 and 0.1 s: {cks:?}");
    std::fs::remove_file(&cks[1]).unwrap();
    std::fs::remove_file(cut.join("out/fields_000002.h5")).unwrap();
    for plot in ["pair_angle.png", "trajectories.png"] {
        std::fs::remove_file(cut.join("out").join(plot)).unwrap();
    }
    depsim(2, &cut, &["--restart", "out"]);
    assert_eq!(rows(&cut), r, "restarted trajectories differ");
    testing::same_h5(
        &one.join("out/fields_000002.h5"),
        &cut.join("out/fields_000002.h5"),
    );
    assert_eq!(
        std::fs::read(one.join("out/fields.xmf")).unwrap(),
        std::fs::read(cut.join("out/fields.xmf")).unwrap()
    );
    // The plots of the resumed run cover the whole run, as the uninterrupted run's do.
    for plot in ["pair_angle.png", "trajectories.png"] {
        assert!(
            std::fs::read(one.join("out").join(plot)).unwrap()
                == std::fs::read(cut.join("out").join(plot)).unwrap(),
            "{plot} after restart differs"
        );
    }
    for d in [one, two, cut] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

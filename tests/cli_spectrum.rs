//! `depsim spectrum`: a frequency sweep of a bead and an ellipse, on 1 and 2 ranks, against
//! the analytic 2D dipole factors and crossovers (src/physics/ac.rs); its plots; its errors.

/// A polystyrene-like bead (r = 9 µm, σ 1e-3, ε 2.5) and a 2:1 ellipse at 30° (σ 1e-3,
/// ε 2.5), far apart in a 300 µm box at 192² (h = 1.56 µm): each alone has the analytic
/// crossovers 224 kHz (circle, L = ½) and 177 / 299 kHz (ellipse, L = ⅓, ⅔).
const SCENE: &str = r#"
[domain]
width = 300.0
height = 300.0
cells = [192, 192]

[fluid]
conductivity = 1e-4
relative_permittivity = 80.0

[[particles]]
shape = "circle"
radius = 9.0
center = [100.0, 150.0]
conductivity = 1e-3
relative_permittivity = 2.5

[[particles]]
shape = "ellipse"
semi_axes = [12.0, 6.0]
angle = 30.0
center = [200.0, 150.0]
conductivity = 1e-3
relative_permittivity = 2.5

[output]
directory = "out"
"#;

fn spectrum(ranks: usize, dir: &std::path::Path, sweep: &str) -> serde_json::Value {
    let args = ["spectrum", "scene.toml", "--frequencies", sweep, "--json"];
    serde_json::from_str(&testing::depsim_stdout(ranks, dir, &args)).unwrap()
}

fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn sweep_follows_the_analytic_factors_on_1_and_2_ranks() {
    let dir = testing::scratch("spectrum", SCENE);
    // 1e5 to 4e5 Hz in 13 points (a ratio of 1.12 between points).
    let one = spectrum(1, &dir, "1e5:4e5:13");
    let f = numbers(&one["frequencies_hz"]);
    assert_eq!(f.len(), 13);
    assert_eq!((f[0], f[12]), (1e5, 4e5));
    let p = one["particles"].as_array().unwrap();
    // The analytic crossovers in range: one for the circle, one per axis for the ellipse.
    let circle = numbers(&p[0]["crossover_hz"]);
    let ellipse = numbers(&p[1]["crossover_hz"]);
    assert_eq!(circle.len(), 1, "{circle:?}");
    assert!((circle[0] / 223_672.0 - 1.0).abs() < 1e-4, "{circle:?}");
    assert_eq!(ellipse.len(), 2, "{ellipse:?}");
    assert!(ellipse[0] < ellipse[1], "not sorted: {ellipse:?}");
    // Each particle alone: the computed factor against the analytic one, at every frequency.
    // At a = 3.8 cells the lone circle's error was 2.85e-3 (tests/electric_ac.rs); here the
    // circle has 5.8 cells and the ellipse's minor axis 3.8; the box adds a few (a/W)² ≈
    // 1e-3 (the ellipse's area-equivalent radius is 8.5 µm). Allow 1e-2 of |K|; measured
    // 4.0e-3 (the ellipse confirms p = 2π a b K_L E₀ along each axis).
    let mut worst: f64 = 0.0;
    for q in p {
        let (k, exact) = (&q["dipole_factor"], &q["analytic_factor"]);
        for i in 0..f.len() {
            let (a, b) = (numbers(&k[i]), numbers(&exact[i]));
            let err = (a[0] - b[0]).hypot(a[1] - b[1]) / b[0].hypot(b[1]);
            worst = worst.max(err);
            assert!(
                err < 1e-2,
                "particle {}: {a:?} vs {b:?} at {} Hz",
                q["index"],
                f[i]
            );
        }
    }
    println!("largest error of K: {worst:.2e}");
    // The circle's computed Re K changes sign once, next to its crossover.
    let seen = numbers(&p[0]["dipole_crossover_hz"]);
    assert_eq!(seen.len(), 1, "{seen:?}");
    assert!(
        (seen[0] / circle[0] - 1.0).abs() < 0.03,
        "{seen:?} vs {circle:?}"
    );
    // Far from each other the two barely interact: the forces are small but finite.
    for q in p {
        for fxy in q["force"].as_array().unwrap() {
            assert!(numbers(fxy).iter().all(|v| v.is_finite()));
        }
    }
    // The plots, and the same report from 2 ranks but for the wall time.
    for png in ["spectrum_force.png", "spectrum_dipole.png"] {
        let bytes = std::fs::read(dir.join("out").join(png)).unwrap();
        assert_eq!(&bytes[1..4], b"PNG", "{png}");
    }
    // Below every crossover the lists are empty and Re K keeps its sign.
    let low = spectrum(1, &dir, "1e3:1e4:2");
    for q in low["particles"].as_array().unwrap() {
        assert_eq!(numbers(&q["crossover_hz"]), Vec::<f64>::new());
        assert_eq!(numbers(&q["dipole_crossover_hz"]), Vec::<f64>::new());
    }
    let mut two = spectrum(2, &dir, "1e5:4e5:13");
    let mut one = one;
    one["wall_time_seconds"] = 0.into();
    two["wall_time_seconds"] = 0.into();
    assert_eq!(one, two, "1 and 2 ranks differ");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn bad_sweeps_and_dc_scenes_are_refused() {
    let dir = testing::scratch("spectrum-bad", SCENE);
    for (sweep, words) in [
        ("1e5:4e5", "START:STOP:N"),
        ("0:4e5:3", "START must lie in"),
        ("1e5:1e4:3", "STOP must not be below START"),
        ("1e5:1e6:0", "N must lie in"),
        ("1e5:1e6:x", "not a whole number"),
        ("1e5:1e12:3", "STOP must lie in"),
    ] {
        let (code, err) =
            testing::depsim_stderr(1, &dir, &["spectrum", "scene.toml", "--frequencies", sweep]);
        assert_eq!(code, Some(2), "{sweep}: {err}");
        assert!(err.contains(words), "{sweep}: {err}");
    }
    // A DC scene without permittivities names each particle's missing key.
    let dc = SCENE.replace("relative_permittivity = 2.5\n", "");
    std::fs::write(dir.join("dc.toml"), dc).unwrap();
    let (code, err) = testing::depsim_stderr(
        1,
        &dir,
        &["spectrum", "dc.toml", "--frequencies", "1e5:1e6:3"],
    );
    assert_eq!(code, Some(2), "{err}");
    for i in 0..2 {
        assert!(
            err.contains(&format!("particles[{i}].relative_permittivity")),
            "{err}"
        );
    }
    // No field, no dipole factor.
    let flat = SCENE.replace(
        "[fluid]",
        "[electric]\nleft_potential = 0.5\nright_potential = 0.5\n\n[fluid]",
    );
    std::fs::write(dir.join("flat.toml"), flat).unwrap();
    let (code, err) = testing::depsim_stderr(
        1,
        &dir,
        &["spectrum", "flat.toml", "--frequencies", "1e5:1e6:3"],
    );
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("electric.right_potential"), "{err}");
    assert!(!dir.join("out").exists(), "an invalid sweep wrote output");
    std::fs::remove_dir_all(dir).unwrap();
}

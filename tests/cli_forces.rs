//! `depsim forces SCENE --json` end to end, on 1 and 2 ranks: the JSON is valid, its forces
//! obey the scene's symmetry and agree bitwise across rank counts, and the HDF5 file is the
//! same per `h5diff` (the `/run` group, which records the rank count, excluded).

use std::path::Path;

/// Two equal circles mirror-symmetric about x = W/2 on a horizontal line: the forces are
/// mirror images (F1x = −F2x, F1y = F2y), to the interface residual of 1e-7 set here (at the
/// default 1e-5 the mirror images differ by 1.3e-5 of the force).
const SCENE: &str = r#"
[domain]
cells = [128, 128]
[solver]
electric_tolerance = 1e-7
[[particles]]
shape = "circle"
radius = 9.0
center = [60.0, 75.0]
conductivity = 1e-5
[[particles]]
shape = "circle"
radius = 9.0
center = [90.0, 75.0]
conductivity = 1e-5
[output]
directory = "out"
png = true
"#;

fn run(ranks: usize, dir: &Path) -> serde_json::Value {
    let out = testing::depsim_stdout(ranks, dir, &["forces", "scene.toml", "--json"]);
    serde_json::from_str(&out).expect("stdout is one JSON document")
}

fn f(v: &serde_json::Value, k: usize, key: &str, c: usize) -> f64 {
    v["particles"][k][key][c].as_f64().unwrap()
}

#[test]
fn forces_json_and_hdf5_agree_on_1_and_2_ranks() {
    let scratch = |name: &str| testing::scratch(&format!("cli-forces-{name}"), SCENE);
    let (d1, d2) = (scratch("one"), scratch("two"));
    let (a, b) = (run(1, &d1), run(2, &d2));
    assert_eq!(a["grid"]["cells"], serde_json::json!([128, 128]));
    // Similar particles side by side along the field attract (DESIGN §6: F_r < 0 at θ = 0).
    let scale = (f(&a, 0, "force", 0)).abs();
    assert!(
        f(&a, 0, "force", 0) > 0.0 && f(&a, 1, "force", 0) < 0.0,
        "{a}"
    );
    // Mirror symmetry to the solver tolerance (interface residual 1e-7).
    assert!(
        (f(&a, 0, "force", 0) + f(&a, 1, "force", 0)).abs() < 1e-5 * scale,
        "{a}"
    );
    assert!(
        (f(&a, 0, "force", 1) - f(&a, 1, "force", 1)).abs() < 1e-5 * scale,
        "{a}"
    );
    for k in 0..2 {
        for key in ["force", "surface_force", "contour_force"] {
            for c in 0..2 {
                assert_eq!(
                    f(&a, k, key, c).to_bits(),
                    f(&b, k, key, c).to_bits(),
                    "{key}[{k}][{c}]"
                );
            }
        }
        assert_eq!(a["particles"][k]["torque"], b["particles"][k]["torque"]);
    }
    testing::same_h5(&d1.join("out/forces.h5"), &d2.join("out/forces.h5"));
    assert_eq!(
        std::fs::read(d1.join("out/forces.png")).unwrap(),
        std::fs::read(d2.join("out/forces.png")).unwrap()
    );
    std::fs::remove_dir_all(&d1).unwrap();
    std::fs::remove_dir_all(&d2).unwrap();
}

//! Scene files: each kind of bad input gets its own message naming the key and the problem;
//! the design's example parses to the values written; every shipped input validates; no
//! input, however mangled, panics.

use depsim::physics::hydrodynamics::HydroMethod;
use depsim::physics::{FluidModel, NetFlux};
use depsim::scene::{Limits, Scene, SceneErrors, ShapeKind, TimeScheme, DEFAULT_SCENE};
use proptest::prelude::*;
use std::path::Path;

/// A small valid scene; the cases below change one thing in it.
const BASE: &str = r#"
[domain]
width = 150.0
height = 150.0
cells = [256, 256]

[fluid]
conductivity = 1e-4
viscosity = 1e-3

[[particles]]
shape = "circle"
radius = 9.0
center = [60.0, 75.0]
conductivity = 1e-5

[[particles]]
shape = "ellipse"
semi_axes = [9.0, 4.5]
angle = 0.0
center = [90.0, 75.0]
conductivity = 1e-3

[time]
end = 1.0
"#;

fn errors(text: &str) -> SceneErrors {
    errors_for(text, &Limits::serial())
}

fn errors_for(text: &str, limits: &Limits) -> SceneErrors {
    match Scene::from_toml(text, "test", limits) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e,
    }
}

fn edit(from: &str, to: &str) -> String {
    assert!(BASE.contains(from), "`{from}` not in BASE");
    BASE.replacen(from, to, 1)
}

#[test]
fn base_scene_is_valid() {
    let s = Scene::from_toml(BASE, "test", &Limits::serial()).unwrap();
    assert_eq!(s.particles.len(), 2);
}

/// (edit from, edit to, key path, words of the message): one problem each, and only one.
const SINGLE_PROBLEMS: &[(&str, &str, &str, &str)] = &[
    // unknown keys, at every level
    ("[time]", "[time]\nstart = 0.0", "time.start", "unknown key"),
    (
        "[fluid]",
        "[fluids]\nx = 1\n[fluid]",
        "fluids",
        "unknown key",
    ),
    (
        "radius = 9.0",
        "radius = 9.0\ncolour = \"red\"",
        "particles[0].colour",
        "unknown key",
    ),
    (
        "cells = [256, 256]",
        "cells = [256, 256]\n[domain.mesh]\nx = 1",
        "domain.mesh",
        "unknown key",
    ),
    // missing required keys
    (
        "cells = [256, 256]",
        "",
        "domain.cells",
        "missing required key",
    ),
    (
        "shape = \"circle\"\n",
        "",
        "particles[0].shape",
        "missing required key",
    ),
    (
        "radius = 9.0",
        "",
        "particles[0].radius",
        "missing required key",
    ),
    (
        "semi_axes = [9.0, 4.5]",
        "",
        "particles[1].semi_axes",
        "missing required key",
    ),
    (
        "center = [60.0, 75.0]",
        "",
        "particles[0].center",
        "missing required key",
    ),
    (
        "conductivity = 1e-5",
        "",
        "particles[0].conductivity",
        "missing required key",
    ),
    // wrong types and shapes of values
    (
        "width = 150.0",
        "width = \"wide\"",
        "domain.width",
        "invalid type",
    ),
    (
        "cells = [256, 256]",
        "cells = [256.5, 256]",
        "domain.cells",
        "invalid type",
    ),
    (
        "cells = [256, 256]",
        "cells = 256",
        "domain.cells",
        "invalid type",
    ),
    (
        "cells = [256, 256]",
        "cells = [256, 256, 4]",
        "domain.cells",
        "exactly 2 entries",
    ),
    (
        "center = [60.0, 75.0]",
        "center = [60.0]",
        "particles[0].center",
        "exactly 2 entries",
    ),
    (
        "shape = \"circle\"",
        "shape = \"square\"",
        "particles[0].shape",
        "unknown variant",
    ),
    (
        "[fluid]",
        "[fluid]\nmodel = \"stoke\"",
        "fluid.model",
        "unknown variant",
    ),
    (
        "[fluid]",
        "[fluid]\nnet_flux = 0",
        "fluid.net_flux",
        "invalid type",
    ),
    (
        "[fluid]",
        "[fluid]\ncoupling = \"sharp\"",
        "fluid.coupling",
        "unknown variant",
    ),
    ("end = 1.0", "end = true", "time.end", "invalid type"),
    (
        "\n[domain]",
        "output = 3\n[domain]",
        "output",
        "expected a table",
    ),
    // non-positive and non-finite values
    (
        "width = 150.0",
        "width = 0.0",
        "domain.width",
        "must be positive",
    ),
    (
        "height = 150.0",
        "height = -150.0",
        "domain.height",
        "must be positive",
    ),
    (
        "cells = [256, 256]",
        "cells = [0, 256]",
        "domain.cells",
        "must be positive",
    ),
    (
        "cells = [256, 256]",
        "cells = [256, -256]",
        "domain.cells",
        "must be positive",
    ),
    (
        "conductivity = 1e-4",
        "conductivity = 0.0",
        "fluid.conductivity",
        "must be positive",
    ),
    (
        "viscosity = 1e-3",
        "viscosity = -1e-3",
        "fluid.viscosity",
        "must be positive",
    ),
    (
        "viscosity = 1e-3",
        "viscosity = nan",
        "fluid.viscosity",
        "finite",
    ),
    (
        "[fluid]",
        "[fluid]\ndensity = 0",
        "fluid.density",
        "must be positive",
    ),
    (
        "[fluid]",
        "[fluid]\nrelative_permittivity = -80",
        "fluid.relative_permittivity",
        "must be positive",
    ),
    (
        "conductivity = 1e-5",
        "conductivity = -1e-5",
        "particles[0].conductivity",
        "must be positive",
    ),
    (
        "radius = 9.0",
        "radius = 0.0",
        "particles[0].radius",
        "must be positive",
    ),
    (
        "center = [60.0, 75.0]",
        "center = [inf, 75.0]",
        "particles[0].center",
        "finite",
    ),
    (
        "angle = 0.0",
        "angle = -inf",
        "particles[1].angle",
        "finite",
    ),
    ("end = 1.0", "end = 0.0", "time.end", "must be positive"),
    (
        "end = 1.0",
        "end = 1.0\nmax_step = -0.1",
        "time.max_step",
        "must be positive",
    ),
    (
        "[time]",
        "[output]\nevery = 0\n[time]",
        "output.every",
        "must be positive",
    ),
    (
        "[time]",
        "[output]\ncheckpoint_every = -1\n[time]",
        "output.checkpoint_every",
        "must be positive",
    ),
    (
        "[time]",
        "[repulsion]\nstrength = -1\n[time]",
        "repulsion.strength",
        "negative",
    ),
    (
        "[time]",
        "[repulsion]\nrange = 0\n[time]",
        "repulsion.range",
        "must be positive",
    ),
    // 256 cells over 150 µm: 2 cells are 1.171875 µm; at or below it the electric solver
    // would refuse the gaps the repulsion allows.
    (
        "[time]",
        "[repulsion]\nrange = 1.0\n[time]",
        "repulsion.range",
        "must exceed 2 cells",
    ),
    (
        "[time]",
        "[repulsion]\nrange = 1.171875\n[time]",
        "repulsion.range",
        "must exceed 2 cells",
    ),
    (
        "end = 1.0",
        "end = 1.0\ntolerance = 0",
        "time.tolerance",
        "must be positive",
    ),
    (
        "end = 1.0",
        "end = 1.0\ntolerance = -1e-3",
        "time.tolerance",
        "must be positive",
    ),
    (
        "end = 1.0",
        "end = 1.0\ntolerance = inf",
        "time.tolerance",
        "finite",
    ),
    (
        "end = 1.0",
        "end = 1.0\ntolerance = nan",
        "time.tolerance",
        "finite",
    ),
    (
        "[time]",
        "[solver]\nelectric_tolerance = 2\n[time]",
        "solver.electric_tolerance",
        "must lie in [1e-13, 1)",
    ),
    // grid
    (
        "cells = [256, 256]",
        "cells = [256, 128]",
        "domain.cells",
        "square",
    ),
    ("height = 150.0", "height = 100.0", "domain.cells", "square"),
    // shapes
    (
        "semi_axes = [9.0, 4.5]",
        "semi_axes = [9.0, 0.0]",
        "particles[1].semi_axes",
        "degenerate ellipse",
    ),
    (
        "semi_axes = [9.0, 4.5]",
        "semi_axes = [-9.0, 4.5]",
        "particles[1].semi_axes",
        "degenerate ellipse",
    ),
    (
        "radius = 9.0",
        "radius = 9.0\nsemi_axes = [9.0, 9.0]",
        "particles[0].semi_axes",
        "takes `radius`",
    ),
    (
        "semi_axes = [9.0, 4.5]",
        "semi_axes = [9.0, 4.5]\nradius = 9.0",
        "particles[1].radius",
        "takes `semi_axes`",
    ),
    // placement in the domain
    (
        "center = [60.0, 75.0]",
        "center = [160.0, 75.0]",
        "particles[0].center",
        "outside the domain",
    ),
    (
        "center = [60.0, 75.0]",
        "center = [60.0, -1.0]",
        "particles[0].center",
        "outside the domain",
    ),
    (
        "center = [60.0, 75.0]",
        "center = [5.0, 75.0]",
        "particles[0].center",
        "crosses or touches the domain boundary at x = 0",
    ),
    (
        "center = [60.0, 75.0]",
        "center = [60.0, 141.0]",
        "particles[0].center",
        "y = height",
    ),
    // exactly touching the wall counts too
    (
        "center = [60.0, 75.0]",
        "center = [9.0, 75.0]",
        "particles[0].center",
        "x = 0",
    ),
    // 1 µm from a wall, less than the 3 cells (1.76 µm) the electric solver needs there
    (
        "center = [60.0, 75.0]",
        "center = [10.0, 75.0]",
        "particles[0].center",
        "closer to the domain boundary than 3 grid cells",
    ),
    (
        "center = [90.0, 75.0]",
        "center = [90.0, 144.5]",
        "particles[1].center",
        "at y = height (1.0000 µm)",
    ),
    // the rotated ellipse's extent along y is its long semi-axis, 9 µm, not 4.5
    (
        "angle = 0.0\ncenter = [90.0, 75.0]",
        "angle = 90.0\ncenter = [90.0, 142.0]",
        "particles[1].center",
        "y = height",
    ),
    // overlaps: circle [51, 69] in x against the ellipse [81, 99] moved left
    (
        "center = [90.0, 75.0]",
        "center = [75.0, 75.0]",
        "particles[1]",
        "overlaps particles[0]",
    ),
    (
        "center = [90.0, 75.0]",
        "center = [78.0, 75.0]",
        "particles[1]",
        "touches particles[0]",
    ),
    // apart by 1 µm, less than the 2 cells (1.17 µm) the electric solver resolves
    (
        "center = [90.0, 75.0]",
        "center = [79.0, 75.0]",
        "particles[1]",
        "closer than 2 grid cells",
    ),
    // resolution: h = 150/256 = 0.586 µm, so 3 cells need 1.76 µm
    (
        "radius = 9.0",
        "radius = 1.7",
        "particles[0].radius",
        "too small for the grid",
    ),
    (
        "semi_axes = [9.0, 4.5]",
        "semi_axes = [9.0, 1.7]",
        "particles[1].semi_axes",
        "too small for the grid",
    ),
    (
        "cells = [256, 256]",
        "cells = [64, 64]",
        "particles[1].semi_axes",
        "too small for the grid",
    ),
    // syntax
    ("[time]", "[time", "", "TOML syntax error"),
    ("end = 1.0", "end = = 1.0", "", "TOML syntax error"),
    ("[time]", "[fluid]", "", "TOML syntax error"),
];

#[test]
fn each_bad_input_gets_its_own_message() {
    for &(from, to, path, needle) in SINGLE_PROBLEMS {
        let e = errors(&edit(from, to));
        assert!(
            e.has(path, needle),
            "`{from}` -> `{to}`: wanted {path}: ...{needle}..., got\n{e}"
        );
        // Syntax errors may come in pairs (the parser recovers); all others alone.
        if !path.is_empty() {
            assert_eq!(e.len(), 1, "`{from}` -> `{to}` gave\n{e}");
        }
    }
}

#[test]
fn particles_must_be_an_array_of_tables() {
    let e = errors("particles = 3\n[domain]\ncells = [64, 64]\n");
    assert!(e.has("particles", "expected an array of tables"), "{e}");
    let e = errors("particles = [1, 2]\n[domain]\ncells = [64, 64]\n");
    assert!(e.has("particles[0]", "expected a table"), "{e}");
    assert!(e.has("particles[1]", "expected a table"), "{e}");
}

#[test]
fn rotation_decides_the_extent() {
    // At 0° the ellipse reaches y = 142 + 4.5 < 150: valid.
    let text = edit(
        "angle = 0.0\ncenter = [90.0, 75.0]",
        "angle = 0.0\ncenter = [90.0, 142.0]",
    );
    assert!(Scene::from_toml(&text, "t", &Limits::serial()).is_ok());
}

#[test]
fn problems_carry_lines() {
    let e = errors(&edit("viscosity = 1e-3", "viscosity = -1e-3"));
    let line = BASE
        .lines()
        .position(|l| l.starts_with("viscosity"))
        .unwrap()
        + 1;
    assert_eq!(e.errors[0].line, Some(line));
    assert!(e.errors[0].to_string().contains(&format!("(line {line})")));
    let e = errors(&edit("[time]", "[time"));
    let line = BASE.lines().position(|l| l.starts_with("[time")).unwrap() + 1;
    assert_eq!(e.errors[0].line, Some(line));
}

#[test]
fn ellipses_with_overlapping_bounding_circles_but_a_real_gap_are_accepted() {
    // Two 9 x 4.5 ellipses stacked in y, 11 µm apart: bounding circles overlap by 7 µm,
    // the flat sides are 2 µm apart (more than the 2 cells, 1.17 µm, the electric solver
    // needs). 8 µm apart they overlap by 1 µm.
    let two = |dy: f64| {
        format!(
            "[domain]\ncells = [256, 256]\n\
             [[particles]]\nshape = \"ellipse\"\nsemi_axes = [9.0, 4.5]\ncenter = [75.0, 70.0]\nconductivity = 1e-5\n\
             [[particles]]\nshape = \"ellipse\"\nsemi_axes = [9.0, 4.5]\ncenter = [75.0, {}]\nconductivity = 1e-5\n",
            70.0 + dy
        )
    };
    let s = Scene::from_toml(&two(11.0), "t", &Limits::serial()).unwrap();
    assert!(
        (s.min_gap().unwrap() - 2e-6).abs() < 1e-15,
        "{:?}",
        s.min_gap()
    );
    let e = errors(&two(8.0));
    assert!(e.has("particles[1]", "overlaps particles[0]"), "{e}");
    assert!(e.errors[0].message.contains("1.0000 µm"), "{e}");
}

#[test]
fn cell_counts_must_coarsen_for_multigrid() {
    // 150 = 2 x 75: the hierarchy stops at 75 x 75 = 5625 cells, above the 4096 a direct
    // coarse solve takes; 160 = 5 x 32 halves down to 5 x 5.
    let bad = BASE.replace("cells = [256, 256]", "cells = [150, 150]");
    let e = errors(&bad);
    assert!(e.has("domain.cells", "75 x 75"), "{e}");
    assert_eq!(e.len(), 1, "{e}");
    let good = BASE.replace("cells = [256, 256]", "cells = [160, 160]");
    assert!(Scene::from_toml(&good, "t", &Limits::serial()).is_ok());
}

#[test]
fn more_ranks_than_the_grid_allows() {
    // 256 columns, at least 4 per rank: 64 ranks fit, 65 do not.
    assert!(Scene::from_toml(BASE, "t", &Limits::new(64, 4)).is_ok());
    let e = errors_for(BASE, &Limits::new(65, 4));
    assert!(e.has("domain.cells", "65 ranks"), "{e}");
    assert_eq!(e.len(), 1);
    let e = errors_for(BASE, &Limits::new(3, 100));
    assert!(e.has("domain.cells", "at least 100"), "{e}");
}

#[test]
fn a_file_with_many_problems_reports_them_all_in_file_order() {
    let text = BASE
        .replacen("width = 150.0", "width = 150.0\ndepth = 1.0", 1)
        .replacen("viscosity = 1e-3", "viscosity = \"thick\"", 1)
        .replacen("radius = 9.0", "radius = -9.0", 1)
        .replacen("center = [90.0, 75.0]", "center = [190.0, 75.0]", 1)
        .replacen("end = 1.0", "end = -1.0", 1);
    let e = errors(&text);
    let want = [
        ("domain.depth", "unknown key"),
        ("fluid.viscosity", "invalid type"),
        ("particles[0].radius", "must be positive"),
        ("particles[1].center", "outside the domain"),
        ("time.end", "must be positive"),
    ];
    assert_eq!(e.len(), want.len(), "{e}");
    for (k, (path, needle)) in want.iter().enumerate() {
        assert_eq!(&e.errors[k].path, path, "{e}");
        assert!(e.errors[k].message.contains(needle), "{e}");
    }
}

#[test]
fn design_example_parses_exactly() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("inputs/examples/design_example.toml");
    let s = Scene::load(&path, &Limits::serial()).unwrap();
    let um = 1e-6;
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-15 * b.abs().max(1e-300);
    assert!(close(s.grid.width, 150.0 * um) && close(s.grid.height, 150.0 * um));
    assert_eq!((s.grid.nx, s.grid.ny), (256, 256));
    assert!(close(s.grid.h, 150.0 * um / 256.0));
    assert_eq!(s.electric.left_potential, -0.5);
    assert_eq!(s.electric.right_potential, 0.5);
    assert_eq!(s.fluid.conductivity, 1e-4);
    assert_eq!(s.fluid.relative_permittivity, 80.0);
    assert_eq!(s.fluid.viscosity, 1e-3);
    assert_eq!(s.fluid.density, 1000.0);
    assert_eq!(s.fluid.model, FluidModel::Auto);
    assert_eq!(s.fluid.net_flux, NetFlux::Free);
    assert_eq!(s.particles.len(), 2);
    let (p, q) = (&s.particles[0], &s.particles[1]);
    assert_eq!(s.info[0].kind, ShapeKind::Circle);
    assert!(
        close(p.body.shape.bounding_radius(), 9.0 * um)
            && close(p.body.shape.min_half_width(), 9.0 * um)
    );
    assert!(close(p.body.pose.center[0], 67.22 * um) && close(p.body.pose.center[1], 67.22 * um));
    assert_eq!(p.conductivity, 1e-5);
    assert_eq!((p.external_force, p.external_torque), ([0.0; 2], 0.0));
    assert_eq!(s.info[1].kind, ShapeKind::Ellipse);
    assert!(close(s.info[1].semi_axes[0], 9.0 * um) && close(s.info[1].semi_axes[1], 4.5 * um));
    assert!(
        close(q.body.shape.point(0.0)[0], 9.0 * um)
            && close(q.body.shape.point(std::f64::consts::FRAC_PI_2)[1], 4.5 * um)
    );
    assert_eq!(q.body.pose.angle, 0.0);
    assert!(close(q.body.pose.center[0], 82.78 * um) && close(q.body.pose.center[1], 82.78 * um));
    assert_eq!(q.conductivity, 1e-5);
    assert_eq!((s.time.end, s.time.max_step), (5.0, 0.05));
    assert_eq!(s.output.directory, Path::new("out/fig2c"));
    assert_eq!(
        (s.output.every, s.output.checkpoint_every),
        (0.1, Some(1.0))
    );
    assert_eq!(s.text, std::fs::read_to_string(&path).unwrap());
}

#[test]
fn angles_are_degrees_and_defaults_apply() {
    let s = Scene::from_toml(&edit("angle = 0.0", "angle = 30.0"), "t", &Limits::serial()).unwrap();
    assert!((s.particles[1].body.pose.angle - std::f64::consts::PI / 6.0).abs() < 1e-15);
    // Only the required keys: every default of docs/scene.md.
    let minimal = "[domain]\ncells = [128, 128]\n[[particles]]\nshape = \"circle\"\nradius = 9\ncenter = [75, 75]\nconductivity = 1e-5\n";
    let s = Scene::from_toml(minimal, "t", &Limits::serial()).unwrap();
    assert_eq!((s.grid.width, s.grid.height), (150e-6, 150e-6));
    assert_eq!(
        (s.electric.left_potential, s.electric.right_potential),
        (-0.5, 0.5)
    );
    assert_eq!(s.fluid.conductivity, 1e-4);
    assert_eq!(s.fluid.relative_permittivity, 80.0);
    assert_eq!((s.fluid.viscosity, s.fluid.density), (1e-3, 1000.0));
    assert_eq!(
        (s.fluid.model, s.fluid.net_flux),
        (FluidModel::Auto, NetFlux::Free)
    );
    assert_eq!(s.coupling, HydroMethod::Interface);
    let multiblob = minimal.replace(
        "[[particles]]",
        "[fluid]\ncoupling = \"multiblob\"\n[[particles]]",
    );
    let m = Scene::from_toml(&multiblob, "t", &Limits::serial()).unwrap();
    assert_eq!(m.coupling, HydroMethod::Multiblob);
    assert_eq!(s.particles[0].body.pose.angle, 0.0);
    assert_eq!(
        (s.time.end, s.time.max_step, s.time.scheme),
        (5.0, f64::INFINITY, TimeScheme::Adams)
    );
    assert_eq!(s.output.checkpoint_every, None);
    assert!((s.repulsion.range - 4.0 * s.grid.h).abs() < 1e-20);
    assert!((s.time.tolerance - 5e-2 * s.grid.h).abs() < 1e-22);
}

#[test]
fn tolerance_is_micrometres_and_a_range_beyond_two_cells_is_accepted() {
    let text = edit(
        "end = 1.0",
        "end = 1.0\ntolerance = 0.005\n[repulsion]\nrange = 1.2",
    );
    let s = Scene::from_toml(&text, "t", &Limits::serial()).unwrap();
    assert!((s.time.tolerance - 5e-9).abs() < 1e-24);
    assert!((s.repulsion.range - 1.2e-6).abs() < 1e-21);
}

fn inputs() -> Vec<std::path::PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("inputs");
    let mut files = vec![root.join("default.toml")];
    for dir in ["paper", "examples"] {
        for entry in std::fs::read_dir(root.join(dir)).unwrap() {
            let p = entry.unwrap().path();
            if p.extension().is_some_and(|e| e == "toml") {
                files.push(p);
            }
        }
    }
    files.sort();
    files
}

#[test]
fn every_shipped_input_validates() {
    let files = inputs();
    assert!(files.len() >= 20, "{files:?}");
    for f in files {
        if let Err(e) = Scene::load(&f, &Limits::ranks(4)) {
            panic!("{e}");
        }
    }
}

#[test]
fn default_scene_is_case_2c() {
    let s = Scene::default_scene(&Limits::serial()).unwrap();
    // The paper's inputs keep the step cap their reproduction was run with; the default scene
    // leaves the steps to the error control and the bounds (docs/dynamics.md).
    let case = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("inputs/paper/2c.toml"))
        .unwrap()
        .replacen("# Paper case 2c:", "# depsim's default scene, embedded in the binary (`depsim run` without a scene): paper case 2c:", 1)
        .replace("out/2c", "out/default")
        .replace("max_step = 0.05\n", "");
    assert_eq!(DEFAULT_SCENE, case);
    let radii: Vec<f64> = s
        .particles
        .iter()
        .map(|p| p.body.shape.bounding_radius())
        .collect();
    assert_eq!(radii, [9e-6, 4.5e-6]);
    assert!(s.info.iter().all(|i| i.kind == ShapeKind::Circle));
    assert!(s.particles.iter().all(|p| p.conductivity == 1e-5));
    assert!((s.min_gap().unwrap() - 8.5e-6).abs() < 1e-11);
}

/// The pair cases of the design's table: centres symmetric about the domain centre, the
/// line of centres at θ, the stated sizes and conductivities.
#[test]
fn paper_pair_cases_follow_the_design_table() {
    use ShapeKind::{Circle as C, Ellipse as E};
    const L: f64 = 1e-5;
    const M: f64 = 1e-3;
    // case, (kind, semi-axes µm, σ) for particles 1 and 2, θ degrees, d µm
    type P = (ShapeKind, [f64; 2], f64);
    let cases: &[(&str, P, P, f64, f64)] = &[
        ("2c", (C, [9.0, 9.0], L), (C, [4.5, 4.5], L), 45.0, 22.0),
        ("2d", (C, [4.5, 4.5], L), (C, [4.5, 4.5], L), 45.0, 17.5),
        ("2e", (C, [4.5, 4.5], M), (C, [4.5, 4.5], M), 45.0, 17.5),
        ("3c", (E, [9.0, 4.5], L), (E, [9.0, 4.5], L), 45.0, 21.25),
        ("3d", (E, [9.0, 4.5], L), (E, [4.5, 2.25], L), 45.0, 21.25),
        ("3e", (E, [9.0, 4.5], M), (E, [9.0, 4.5], M), 80.0, 21.25),
        ("4c", (E, [9.0, 4.5], L), (C, [9.0, 9.0], L), 45.0, 21.25),
        ("4d", (E, [9.0, 4.5], L), (C, [4.5, 4.5], L), 45.0, 21.25),
        ("4e", (E, [9.0, 4.5], M), (C, [5.0, 5.0], M), 74.5, 19.0),
        ("5c", (C, [4.5, 4.5], M), (C, [9.0, 9.0], L), 45.0, 21.25),
        ("5d", (C, [4.5, 4.5], M), (C, [4.5, 4.5], L), 45.0, 21.25),
        ("6c", (E, [9.0, 4.5], M), (E, [9.0, 4.5], L), 45.0, 21.25),
        ("6d", (E, [9.0, 4.5], M), (E, [4.5, 2.25], L), 45.0, 21.25),
        ("7b", (C, [4.5, 4.5], M), (E, [9.0, 4.5], L), 45.0, 21.25),
        ("7c", (C, [9.0, 9.0], M), (E, [9.0, 4.5], L), 45.0, 21.25),
    ];
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("inputs/paper");
    for (case, p1, p2, theta, d) in cases {
        let s = Scene::load(&root.join(format!("{case}.toml")), &Limits::serial()).unwrap();
        assert_eq!(s.particles.len(), 2, "{case}");
        for (k, (kind, axes, sigma)) in [p1, p2].into_iter().enumerate() {
            assert_eq!(s.info[k].kind, *kind, "{case}");
            assert_eq!(s.info[k].semi_axes, axes.map(|a| a * 1e-6), "{case}");
            assert_eq!(s.particles[k].conductivity, *sigma, "{case}");
            assert_eq!(
                s.particles[k].body.pose.angle, 0.0,
                "{case}: major axis along the field"
            );
        }
        let [a, b] = [
            s.particles[0].body.pose.center,
            s.particles[1].body.pose.center,
        ];
        let mid = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
        assert!(
            (mid[0] - 75e-6).abs() < 1e-11 && (mid[1] - 75e-6).abs() < 1e-11,
            "{case}"
        );
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        // Centres are written to 1e-6 µm.
        assert!((dx.hypot(dy) - d * 1e-6).abs() < 1e-11, "{case}: d");
        assert!(
            (dy.atan2(dx).to_degrees() - theta).abs() < 1e-4,
            "{case}: θ"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn mangled_scenes_never_panic(
        edits in proptest::collection::vec((0usize..10_000, 0u8..4, proptest::sample::select(
            vec!["", "0", "-1", "1e400", "nan", "\"", "[", "]", "=", "\n", ",", "[[particles]]\n", "ellipse", "{", "9.0", "#"])), 1..6)
    ) {
        let mut text = BASE.to_string();
        for (pos, op, s) in edits {
            let mut at = pos % (text.len() + 1);
            while !text.is_char_boundary(at) { at -= 1; }
            match op {
                0 => text.insert_str(at, s),
                1 => { let end = (at + 1 + s.len()).min(text.len()); let mut e = end; while !text.is_char_boundary(e) { e += 1; } text.replace_range(at..e, ""); }
                _ => { let mut e = (at + 1).min(text.len()); while !text.is_char_boundary(e) { e += 1; } text.replace_range(at..e, s); }
            }
        }
        // Either a scene or a non-empty list of problems; never a panic.
        if let Err(e) = Scene::from_toml(&text, "fuzz", &Limits::ranks(3)) {
            prop_assert!(!e.is_empty());
        }
    }

    #[test]
    fn random_text_never_panics(text in "\\PC{0,200}") {
        if let Err(e) = Scene::from_toml(&text, "fuzz", &Limits::serial()) {
            prop_assert!(!e.is_empty());
        }
    }
}

/// (edit from, edit to, key path, words of the message): numbers the code cannot honour,
/// each accepted before it was bounded (a scene that then aborted, overflowed or ran out of
/// memory later).
const OUT_OF_REACH: &[(&str, &str, &str, &str)] = &[
    (
        "width = 150.0",
        "width = 1e-4",
        "domain.width",
        "at least 0.001 µm",
    ),
    (
        "height = 150.0",
        "height = 1e7",
        "domain.height",
        "at most 1000000 µm",
    ),
    (
        "cells = [256, 256]",
        "cells = [256, 1]",
        "domain.cells",
        "at least 2 rows",
    ),
    (
        "[time]",
        "[electric]\nleft_potential = 1e10\n[time]",
        "electric.left_potential",
        "within ±1e9 V",
    ),
    (
        "angle = 0.0",
        "angle = 1000.0",
        "particles[1].angle",
        "within ±360 degrees",
    ),
    (
        "end = 1.0",
        "end = 1.0\nmax_step = 1e-12",
        "time.max_step",
        "steps",
    ),
    (
        "[time]",
        "[output]\nevery = 1e-7\n[time]",
        "output.every",
        "outputs",
    ),
    (
        "[time]",
        "[output]\ncheckpoint_every = 1e-7\n[time]",
        "output.checkpoint_every",
        "checkpoints",
    ),
    (
        "[time]",
        "[solver]\nelectric_tolerance = 1e-16\n[time]",
        "solver.electric_tolerance",
        "round-off",
    ),
    (
        "[time]",
        "[solver]\nmax_iterations = 10000000\n[time]",
        "solver.max_iterations",
        "at most 10000",
    ),
    (
        "[time]",
        "[solver]\nelectric_restart = 0\n[time]",
        "solver.electric_restart",
        "at least 1",
    ),
    (
        "[time]",
        "[solver]\nfluid_restart = 5000\n[time]",
        "solver.fluid_restart",
        "at most 1000",
    ),
];

#[test]
fn numbers_beyond_what_the_code_can_do_are_refused() {
    for &(from, to, path, needle) in OUT_OF_REACH {
        let e = errors(&edit(from, to));
        assert!(
            e.has(path, needle),
            "`{from}` -> `{to}`: wanted {path}: ...{needle}..., got\n{e}"
        );
    }
    // The restart lengths are their own keys, no longer the iteration cap.
    let s = Scene::from_toml(
        &edit("[time]", "[solver]\nmax_iterations = 10000\n[time]"),
        "test",
        &Limits::serial(),
    )
    .unwrap();
    assert_eq!(s.solver.max_iterations, 10000);
    assert!(s.solver.electric_restart < 100 && s.solver.fluid_restart < 100);
    // Bounds that switch a control off stay allowed (tests/dynamics_convergence.rs steps at
    // a fixed size that way).
    let off = edit(
        "end = 1.0",
        "end = 1.0\nmax_displacement = 1e6\nmax_rotation = 1e6\ntolerance = 1e6",
    );
    assert!(Scene::from_toml(&off, "test", &Limits::serial()).is_ok());
}

/// BASE in an AC field of `electric` keys, the particles' permittivities given by `eps`.
fn ac_scene(electric: &str, eps: [&str; 2]) -> String {
    let s = edit("[fluid]", &format!("[electric]\n{electric}\n\n[fluid]"));
    let s = s.replacen(
        "conductivity = 1e-5\n",
        &format!("conductivity = 1e-5\n{}", eps[0]),
        1,
    );
    s.replacen(
        "conductivity = 1e-3\n",
        &format!("conductivity = 1e-3\n{}", eps[1]),
        1,
    )
}

#[test]
fn ac_keys_are_checked_and_converted() {
    let eps = [
        "relative_permittivity = 2.5\n",
        "relative_permittivity = 2.5\n",
    ];
    let s = Scene::from_toml(&ac_scene("frequency = 1e5", eps), "test", &Limits::serial()).unwrap();
    assert_eq!(s.electric.frequency, 1e5);
    assert_eq!(s.particles[0].relative_permittivity, 2.5);
    // Rms potentials become amplitudes, √2 larger.
    let rms = ac_scene("frequency = 1e5\npotentials = \"rms\"", eps);
    let r = Scene::from_toml(&rms, "test", &Limits::serial()).unwrap();
    assert_eq!(r.electric.left_potential, -0.5 * std::f64::consts::SQRT_2);
    assert_eq!(r.electric.right_potential, 0.5 * std::f64::consts::SQRT_2);
    // A pure dielectric is an AC particle, not a DC one.
    let dielectric =
        ac_scene("frequency = 1e5", eps).replacen("conductivity = 1e-5", "conductivity = 0.0", 1);
    assert!(Scene::from_toml(&dielectric, "test", &Limits::serial()).is_ok());
    let e = errors(&edit("conductivity = 1e-5", "conductivity = 0.0"));
    assert!(
        e.has("particles[0].conductivity", "must be positive"),
        "{e}"
    );
    // One message per problem, naming the key.
    let e = errors(&ac_scene("frequency = 1e5", ["", ""]));
    assert_eq!(e.len(), 2, "{e}");
    for i in 0..2 {
        let key = format!("particles[{i}].relative_permittivity");
        assert!(e.has(&key, "missing required key"), "{e}");
        assert!(e.has(&key, "AC"), "{e}");
    }
    for (electric, key, words) in [
        (
            "frequency = -1.0",
            "electric.frequency",
            "positive frequency",
        ),
        (
            "frequency = nan",
            "electric.frequency",
            "positive frequency",
        ),
        ("frequency = 1e12", "electric.frequency", "up to"),
        ("potentials = \"rms\"", "electric.potentials", "AC field"),
        (
            "potentials = \"peak\"",
            "electric.potentials",
            "unknown variant",
        ),
    ] {
        let e = errors(&ac_scene(electric, eps));
        assert!(e.has(key, words), "{electric}: {e}");
        assert_eq!(e.len(), 1, "{electric}: {e}");
    }
    let bad = [
        "relative_permittivity = -2.0\n",
        "relative_permittivity = 2.5\n",
    ];
    let e = errors(&ac_scene("frequency = 1e5", bad));
    assert!(
        e.has("particles[0].relative_permittivity", "must be positive"),
        "{e}"
    );
}

//! 1 vs 2 vs 3 (and 5) ranks: the electric solve gives bitwise-identical forces, torques, contour
//! forces and potential sum. Runs the `electric_scene` example under `mpirun`.

fn run(ranks: usize, args: &[&str], moved: Option<&str>, frequency: Option<&str>) -> Vec<String> {
    let mut cmd = testing::mpirun(ranks, &testing::example("electric_scene"));
    cmd.args(args);
    if let Some(dx) = moved {
        cmd.env("ELECTRIC_MOVE", dx);
    }
    if let Some(f) = frequency {
        cmd.env("ELECTRIC_FREQUENCY", f);
    }
    testing::stdout_of(&mut cmd, &format!("{ranks} ranks"))
        .lines()
        .filter(|l| l.starts_with("bits") || l.starts_with('{'))
        .map(String::from)
        .collect()
}

#[test]
fn forces_are_bitwise_identical_on_1_2_3_ranks() {
    // `halves`: three particles, one cut by the slab edge on 2 ranks, two inside slabs; moved
    // by −2 µm after a first solve, the edge particle's centre and some of its control points
    // change slab, so the warm start is handed to new owners. The AC rows (200 kHz, near the
    // beads' crossover) solve for both parts of the complex amplitude.
    for (args, n, moved, frequency) in [
        (["96", "ellipse"], 2, None, None),
        (["64", "2c"], 2, None, None),
        (["128", "halves"], 3, None, None),
        (["128", "halves"], 3, Some("-2"), None),
        (["96", "ellipse"], 2, None, Some("2e5")),
        (["128", "halves"], 3, Some("-2"), Some("2e5")),
    ] {
        let one = run(1, &args, moved, frequency);
        // The JSON report, a line per particle and the potential's sum.
        assert_eq!(one.len(), n + 2, "{one:?}");
        for p in [2, 3] {
            assert_eq!(
                run(p, &args, moved, frequency),
                one,
                "{p} ranks differ from 1 rank for {args:?}, moved {moved:?}, frequency {frequency:?}"
            );
        }
    }
}

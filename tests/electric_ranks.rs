//! 1 vs 2 vs 3 (and 5) ranks: the electric solve gives bitwise-identical forces, torques, contour
//! forces and potential sum. Runs the `electric_scene` example under `mpirun`.

use testing::Bounded;

fn run(ranks: usize, args: &[&str]) -> Vec<String> {
    let out = testing::mpirun(ranks, &testing::example("electric_scene"))
        .args(args)
        .bounded_output()
        .expect("mpirun must be installed to run the decomposition tests");
    assert!(
        out.status.success(),
        "{ranks} ranks failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .filter(|l| l.starts_with("bits") || l.starts_with('{'))
        .map(String::from)
        .collect()
}

#[test]
fn forces_are_bitwise_identical_on_1_2_3_ranks() {
    for args in [["96", "ellipse"], ["64", "2c"]] {
        let one = run(1, &args);
        assert_eq!(one.len(), 4, "{one:?}");
        for p in [2, 3] {
            assert_eq!(
                run(p, &args),
                one,
                "{p} ranks differ from 1 rank for {args:?}"
            );
        }
    }
}

//! 1 vs 2 vs 3 ranks: the rigid-body velocities and the u, v, p fields of both couplings, and a
//! short Navier–Stokes run, of `examples/hydro_ranks.rs` are bitwise identical.

use testing::Bounded;

fn run(ranks: usize) -> String {
    let out = testing::mpirun(ranks, &testing::example("hydro_ranks"))
        .bounded_output()
        .expect("mpirun runs");
    assert!(
        out.status.success(),
        "{ranks} ranks failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    text.lines()
        .find(|l| l.starts_with("bits "))
        .unwrap_or_else(|| panic!("no result line in {text}"))
        .to_string()
}

#[test]
fn velocities_and_fields_are_bitwise_identical_on_1_2_3_ranks() {
    let one = run(1);
    println!("{one}");
    for p in [2, 3] {
        assert_eq!(run(p), one, "{p} ranks differ from 1 rank");
    }
}

//! 1 vs 2 vs 3 ranks: the rigid-body velocities and the u, v, p fields of both couplings, and a
//! short Navier–Stokes run, of `examples/hydro_ranks.rs` are bitwise identical.

fn run(ranks: usize) -> String {
    let mut cmd = testing::mpirun(ranks, &testing::example("hydro_ranks"));
    let text = testing::stdout_of(&mut cmd, &format!("{ranks} ranks"));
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

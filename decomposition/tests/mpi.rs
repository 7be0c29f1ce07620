//! Runs `examples/decomp_check` under `mpirun` on 1, 2, 3 and 4 ranks (oversubscribed):
//! every property holds on each, and the reduction bits agree across rank counts.

use std::path::PathBuf;
use std::process::Command;

fn example(name: &str) -> PathBuf {
    // target/<profile>/deps/<test> -> target/<profile>/examples/<name>
    let exe = std::env::current_exe().unwrap();
    let dir = exe.parent().unwrap().parent().unwrap();
    let path = dir.join("examples").join(name);
    assert!(
        path.exists(),
        "{} not built (cargo test builds examples)",
        path.display()
    );
    path
}

fn run(ranks: usize) -> String {
    let out = Command::new("mpirun")
        .args(["--oversubscribe", "-n", &ranks.to_string()])
        .arg(example("decomp_check"))
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .output()
        .expect("mpirun not found: install OpenMPI (see README)");
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(
        out.status.success(),
        "{ranks} ranks failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

#[test]
fn decomposition_holds_and_reductions_are_bitwise_equal_on_1_to_4_ranks() {
    let reference = run(1);
    assert!(
        reference.contains("sum ") && reference.contains("keyed "),
        "{reference}"
    );
    for p in 2..=4 {
        assert_eq!(
            run(p),
            reference,
            "reductions on {p} ranks differ from 1 rank"
        );
    }
}

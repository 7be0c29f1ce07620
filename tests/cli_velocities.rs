//! `depsim velocities --json` reports the bytes each rank sent during the evaluation: none on
//! one rank; on two ranks at least what the Fourier Stokes solves must move (each solve's
//! first transpose sends the other rank its half of the slab's rows of f_u, f_v and the mass
//! source: 3 · (nx/2) · (ny/2) doubles), and the velocities are bitwise those of one rank.

fn report(ranks: usize, dir: &std::path::Path) -> serde_json::Value {
    let out = testing::depsim_stdout(ranks, dir, &["velocities", "scene.toml", "--json"]);
    serde_json::from_str(&out).unwrap()
}

#[test]
fn velocities_report_the_bytes_each_rank_sent() {
    let (nx, ny) = (96u64, 96u64);
    let text = testing::two_circles(&[("domain.cells", "[96, 96]")]);
    let dir = testing::scratch("cli-velocities-bytes", &text);
    let one = report(1, &dir);
    let two = report(2, &dir);
    assert_eq!(
        one["evaluation_bytes_sent"],
        serde_json::json!([0]),
        "{one}"
    );
    let sent: Vec<u64> = two["evaluation_bytes_sent"]
        .as_array()
        .expect("an array")
        .iter()
        .map(|v| v.as_u64().unwrap())
        .collect();
    assert_eq!(sent.len(), 2, "one entry per rank: {two}");
    let solves = two["stokes_iterations"].as_u64().unwrap();
    let floor = solves * 3 * (nx / 2) * (ny / 2) * 8;
    for (r, &b) in sent.iter().enumerate() {
        assert!(
            b >= floor,
            "rank {r}: {b} bytes, below the transposes' {floor}"
        );
    }
    assert_eq!(one["particles"], two["particles"], "1 and 2 ranks differ");
    let _ = std::fs::remove_dir_all(&dir);
}

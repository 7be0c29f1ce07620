//! Smoke check of `examples/iim_comparison.rs` on coarse grids (32², 64²): all three immersed
//! interface methods converge at second order for φ on the analytic circle (σ_p/σ_f = 0.1),
//! and at σ_p/σ_f = 1e3 the LeVeque–Li stencils include rows that break the M-matrix sign
//! pattern while the maximum-principle-preserving ones do not.

use testing::Bounded;

use std::collections::HashMap;
use std::process::Command;

/// Rows per method: `(cells, phi_max, wrong-sign rows or 0)`.
fn run(ratio: &str) -> HashMap<String, Vec<(usize, f64, usize)>> {
    let out = Command::new(testing::example("iim_comparison"))
        .args([ratio, "--cells", "32,64"])
        .bounded_output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    let mut rows: HashMap<String, Vec<(usize, f64, usize)>> = HashMap::new();
    let mut method = String::new();
    for line in text.lines() {
        let t: Vec<&str> = line.split_whitespace().collect();
        match t.first() {
            Some(&m) if ["augmented", "LL", "MPP"].contains(&m) => method = m.to_string(),
            Some(c) if c.parse::<usize>().is_ok() => {
                let wrong = t
                    .iter()
                    .position(|s| *s == "wrong-sign")
                    .map(|i| t[i + 1].parse().unwrap())
                    .unwrap_or(0);
                rows.entry(method.clone()).or_default().push((
                    c.parse().unwrap(),
                    t[1].parse().unwrap(),
                    wrong,
                ));
            }
            _ => {}
        }
    }
    rows
}

#[test]
fn classical_and_augmented_iim_converge_and_mpp_keeps_the_sign_pattern() {
    let rows = run("0.1");
    for m in ["augmented", "LL", "MPP"] {
        let r = &rows[m];
        assert_eq!(r.len(), 2, "{m}: {r:?}");
        let order = (r[0].1 / r[1].1).log2();
        // Second order for φ (measured 1.9–2.2 on these grids).
        assert!(order > 1.6 && r[1].1 < 1e-3, "{m}: {r:?}, order {order}");
    }
    let rows = run("1e3");
    assert!(rows["LL"].iter().all(|r| r.2 > 0), "{:?}", rows["LL"]);
    assert!(rows["MPP"].iter().all(|r| r.2 == 0), "{:?}", rows["MPP"]);
}

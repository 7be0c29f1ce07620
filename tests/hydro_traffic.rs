//! The rigid-body solve of either coupling sends no marker or control-point data beyond the
//! owner exchanges: on a scene whose marker rings all lie inside single slabs
//! (`examples/hydro_traffic.rs`), the bytes
//! each rank sends outside the grid's own Stokes solves are bounded by the constraint solve's
//! inner products and a few scalars and per-body values, whatever the marker count. A
//! replicated marker list (every rank gathering every marker's interpolated velocity, 3
//! doubles per marker and product, as before distribution) would exceed the bound. And the
//! velocities are bitwise the same on 1, 2 and 4 ranks.

/// Bytes of one exact inner product on more than one rank: an integer reduction of 71 words.
const DOT: f64 = 71.0 * 8.0;
/// GMRES restart length of the default options (one cycle here).
const RESTART: f64 = 200.0;

struct Rank {
    bytes: f64,
    grid_per_solve: f64,
    solves: f64,
    iterations: f64,
    markers: f64,
    bodies: f64,
    halo: f64,
}

fn run(ranks: usize, coupling: &str) -> (Vec<Rank>, String) {
    let mut cmd = testing::mpirun(ranks, &testing::example("hydro_traffic"));
    cmd.arg(coupling);
    let text = testing::stdout_of(&mut cmd, &format!("{coupling}, {ranks} ranks"));
    let mut rows = Vec::new();
    let mut bits = String::new();
    for line in text.lines() {
        if let Some(b) = line.strip_prefix("bits ") {
            bits = b.to_string();
        } else if line.starts_with("rank ") {
            let w: Vec<f64> = line
                .split_whitespace()
                .skip(3)
                .step_by(2)
                .map(|v| v.parse().unwrap())
                .collect();
            rows.push(Rank {
                bytes: w[0],
                grid_per_solve: w[1],
                solves: w[2],
                iterations: w[3],
                markers: w[4],
                bodies: w[5],
                halo: w[6],
            });
        }
    }
    assert_eq!(rows.len(), ranks, "{text}");
    (rows, bits)
}

#[test]
fn particle_traffic_does_not_grow_with_the_markers_and_results_match_across_ranks() {
    traffic("multiblob");
}

#[test]
fn interface_traffic_does_not_grow_with_the_control_points_and_results_match_across_ranks() {
    traffic("interface");
}

fn traffic(coupling: &str) {
    let (one, bits) = run(1, coupling);
    assert!(one.iter().all(|r| r.bytes == 0.0), "one rank sends nothing");
    for p in [2usize, 4] {
        let (rows, b) = run(p, coupling);
        assert_eq!(b, bits, "{coupling}: {p} ranks differ from 1 rank");
        let pf = p as f64;
        for (r, row) in rows.iter().enumerate() {
            // The interface coupling may read the last product's flow once more (the velocity
            // copies' halo, no solve).
            let particle = row.bytes - row.solves * row.grid_per_solve - row.halo;
            let i = row.iterations;
            // FGMRES inner products: two right-hand-side norms, three per restart (the
            // warm-start rescale and the residual norm; the first and the final check), and
            // k + 2 in Arnoldi step k (modified Gram–Schmidt and the norm).
            let dots = 2.0 + 3.0 * ((i / RESTART).floor() + 2.0) + i * (i + 3.0) / 2.0;
            // A zero-vector test per product (8 bytes), each owned body's (U, Ω) to the other
            // ranks (4 doubles), and a few scalar reductions (markers outside, preconditioner
            // failure, scales, rigidity: 8 bytes each).
            let owned_bodies = (row.bodies / pf).ceil();
            // The interface coupling builds two exchange plans (control-force rings, the
            // bodies' balance sums) per solve, each swapping one count per rank pair.
            let plans = if coupling == "interface" { 2.0 } else { 0.0 };
            let bound = DOT * dots
                + 8.0 * row.solves
                + 32.0 * owned_bodies * (pf - 1.0)
                + 8.0 * 16.0
                + plans * 8.0 * (pf - 1.0);
            // What a replicated marker list would add: every rank's interpolated velocities
            // (index + 2 values) to every other rank at every product.
            let replicated = 24.0 * (row.markers / pf) * (pf - 1.0) * row.solves;
            println!(
                "{coupling}, {p} ranks, rank {r}: {} bytes, of which particles {particle} (bound {bound}, \
                 a replicated gather would add {replicated}); {} solves of {} grid bytes, {i} \
                 iterations, {} markers",
                row.bytes, row.solves, row.grid_per_solve, row.markers
            );
            assert!(particle >= 0.0, "the grid share is measured alone");
            assert!(
                particle <= bound,
                "{coupling}, {p} ranks, rank {r}: {particle} bytes of particle traffic above {bound}"
            );
            assert!(
                particle + replicated > bound,
                "the scene is too small to tell a replicated gather"
            );
        }
    }
}

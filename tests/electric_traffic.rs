//! The particles' communication in an electric solve is that of the distributed design: ghost
//! jumps near slab edges and a few numbers per particle, never every control point or marker
//! record to every rank. Runs the `electric_scene` example's `halves` scene on 2 ranks: a
//! particle in the middle of each slab (radius a) and a small one (radius 3 µm) on the slab
//! edge, 150 µm box at 128² (h = 150/128 µm, 64 columns per slab).
//!
//! Bounds per rank (P = 2), from the design (src/physics/electrostatics/jumps.rs,
//! decomposition/src/owners.rs):
//! ```text
//!   jump expansion:     ghost jumps of the edge particle           ≤ 8 B · n_e
//!   interface residual: the same ghosts
//!                       + its items sent to its owner               ≤ 40 B · (n_e + c_e)
//!                         (key, bin and 3 values each)
//!                       + the count exchange, the owners' sums      8 B + 24 B · particles
//!   force sums:         items of its surface and contour points     ≤ 40 B · (n_e + n_c)
//!                       + twice the count exchange and the sums     2 (8 B + 24 B · particles)
//! ```
//! with n_e ≤ max(16, 2π r_e/h) + 4 its control points (a multiple of 4), c_e ≤ 2 r_e/h + 2
//! the columns it crosses and n_c ≤ max(64, 2 · 4π r_e/h) + 4 its contour points (offset at
//! most r_e). None of this
//! depends on the interior particles: the bytes must not change when they grow.
//!
//! The replicated layout all-gathered, in every residual, 16 B per control point of the rank
//! (id and value) and 8 B per owned column and particle (the net charges), and in every force
//! evaluation 104 B per marker record and 40 B per surface and contour item: rank 0 holds
//! the whole interior particle of radius a, `2π a/h` control points, so it would exceed the
//! bounds.

use std::f64::consts::PI;

/// Per rank: `[residual bytes, residuals, expansion bytes, expansions, force bytes]`.
fn traffic(radius: f64) -> Vec<[f64; 5]> {
    let mut cmd = testing::mpirun(2, &testing::example("electric_scene"));
    cmd.args(["128", "halves"])
        .env("ELECTRIC_RADII", format!("{radius},3"));
    testing::stdout_of(&mut cmd, "2 ranks")
        .lines()
        .filter_map(|l| l.strip_prefix("traffic "))
        .map(|l| {
            let v: Vec<f64> = l.split(' ').map(|x| x.parse().unwrap()).collect();
            [v[1], v[2], v[3], v[4], v[5]]
        })
        .collect()
}

#[test]
fn particle_traffic_is_bounded_by_the_slab_edge_and_not_by_the_markers() {
    let h = 150.0 / 128.0;
    let (re, a) = (3.0, 20.0);
    let particles = 3.0;
    let n_e = (2.0 * PI * re / h).max(16.0) + 4.0;
    let c_e = 2.0 * re / h + 2.0;
    let n_c = (2.0 * 4.0 * PI * re / h).max(64.0) + 4.0;
    let sums = 8.0 + 24.0 * particles;
    let expansion = 8.0 * n_e;
    let residual = 8.0 * n_e + 40.0 * (n_e + c_e) + sums;
    let forces = 40.0 * (n_e + n_c) + 2.0 * sums;
    // Rank 0's share under the replicated layout.
    let n_a = 2.0 * PI * a / h;
    let replicated_residual = 16.0 * n_a + 8.0 * 64.0 * particles;
    let replicated_forces = (104.0 + 40.0) * n_a;
    assert!(replicated_residual > residual && replicated_forces > forces);
    let large = traffic(a);
    let small = traffic(0.5 * a);
    assert_eq!(large.len(), 2, "{large:?}");
    for (rank, (l, s)) in large.iter().zip(&small).enumerate() {
        println!("rank {rank}: a = {a} µm {l:?}, a = {} µm {s:?}", 0.5 * a);
        let [rb, rn, eb, en, fb] = *l;
        assert!(rn > 0.0 && en > 0.0, "rank {rank}: {l:?}");
        println!(
            "  per residual {:.0} B (bound {residual:.0}, replicated on rank 0 ≥ \
             {replicated_residual:.0}), per expansion {:.0} B (bound {expansion:.0}), \
             forces {fb} B (bound {forces:.0}, replicated on rank 0 ≥ {replicated_forces:.0})",
            rb / rn,
            eb / en
        );
        assert!(
            rb / rn <= residual,
            "rank {rank}: {:.0} B per interface residual > {residual:.0} B",
            rb / rn
        );
        assert!(
            eb / en <= expansion,
            "rank {rank}: {:.0} B per jump expansion > {expansion:.0} B",
            eb / en
        );
        assert!(
            fb <= forces,
            "rank {rank}: force sums sent {fb} B > {forces:.0} B"
        );
        // Interior particles of twice the radius change nothing that is sent.
        assert_eq!(rb / rn, s[0] / s[1], "rank {rank}: bytes per residual");
        assert_eq!(eb / en, s[2] / s[3], "rank {rank}: bytes per expansion");
        assert_eq!(fb, s[4], "rank {rank}: force bytes");
    }
}

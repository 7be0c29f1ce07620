//! The coarse multigrid levels are agglomerated onto rank 0, not replicated on every rank
//! (`examples/multigrid_traffic.rs`, src/solvers/multigrid/mod.rs): only rank 0 holds the
//! levels below the slab levels and the coarse LU, and in one V-cycle every other rank sends
//! only the grid's halos and its own part of the coarsest slab level's restriction. Rank 0
//! sends each rank only the coarse columns its prolongation reads. The correction is bitwise
//! the same on 1, 2 and 3 ranks.
//!
//! The expected numbers come from the grid sizes and the design alone:
//! ```text
//!   levels: halve while both counts are even and the level has more than 64 cells; a level
//!           stays slab-distributed (slab starts halved, rounded up) while every rank keeps
//!           at least two columns; the levels below are agglomerated
//!   halo:   8 B · g (ny_l + 2g) per neighbour and fill (fine g = 2, coarse g = 1); a level
//!           that smooths fills 10 times (V(2,2): 4 + residual + restricted residual + 4),
//!           a coarsest slab level 0 times, and each coarse slab level once more (its
//!           correction before prolongation)
//!   coarse: below the slab levels, rank r ≠ 0 sends 8 B · (its coarse columns) · ny_c and
//!           rank 0 sends 8 B · ny_c · Σ_{r≠0} (columns of r's window: coarse columns
//!           (a − 1) div 2 .. b div 2 of fine columns a..b, within the level); a coarsest
//!           slab level is gathered and scattered by owned columns likewise
//! ```
//! Replicated on every rank, as before, the coarse step was an all-gather: every rank sent
//! its part to each of the P − 1 others, twice the bound on 3 ranks, and every rank held
//! the agglomerated levels and the LU.

use decomposition::Partition;

#[derive(Debug)]
struct Rank {
    depth: usize,
    slab: usize,
    held: usize,
    lu: usize,
    bytes: u64,
}

fn run(ranks: usize, nx: usize, ny: usize) -> (Vec<Rank>, String) {
    let mut cmd = testing::mpirun(ranks, &testing::example("multigrid_traffic"));
    cmd.args([nx.to_string(), ny.to_string()]);
    let text = testing::stdout_of(&mut cmd, &format!("{nx} x {ny} on {ranks} ranks"));
    let mut rows: Vec<(usize, Rank)> = Vec::new();
    let mut hash = String::new();
    for line in text.lines() {
        if let Some(h) = line.strip_prefix("hash ") {
            hash = h.to_string();
        }
        let Some(rest) = line.strip_prefix("rank ") else {
            continue;
        };
        let v: Vec<&str> = rest.split(' ').collect();
        let num = |k: usize| v[k].parse::<u64>().unwrap();
        rows.push((
            num(0) as usize,
            Rank {
                depth: num(2) as usize,
                slab: num(4) as usize,
                held: num(6) as usize,
                lu: num(8) as usize,
                bytes: num(10),
            },
        ));
    }
    rows.sort_by_key(|r| r.0);
    assert_eq!(rows.len(), ranks, "{text}");
    (rows.into_iter().map(|r| r.1).collect(), hash)
}

/// The hierarchy of the design: the slab levels' starts and heights, and the agglomerated
/// levels' sizes.
struct Design {
    slab: Vec<(Vec<usize>, usize)>,
    below: Vec<(usize, usize)>,
}

fn design(nx: usize, ny: usize, ranks: usize) -> Design {
    let p = Partition::new(nx, ranks, 2).unwrap();
    let mut starts: Vec<usize> = (0..ranks).map(|r| p.range(r).start).collect();
    starts.push(nx);
    let mut d = Design {
        slab: vec![(starts.clone(), ny)],
        below: Vec::new(),
    };
    let (mut cx, mut cy) = (nx, ny);
    while cx % 2 == 0 && cy % 2 == 0 && cx * cy > 64 {
        (cx, cy) = (cx / 2, cy / 2);
        let halved: Vec<usize> = starts.iter().map(|s| s.div_ceil(2)).collect();
        if d.below.is_empty() && halved.windows(2).all(|w| w[1] >= w[0] + 2) {
            starts = halved;
            d.slab.push((starts.clone(), cy));
        } else {
            d.below.push((cx, cy));
        }
    }
    d
}

/// Bytes rank `r` sends in one V-cycle under the design.
fn expected_bytes(d: &Design, r: usize, ranks: usize) -> u64 {
    let neighbours = (r > 0) as u64 + (r + 1 < ranks) as u64;
    let last = d.slab.len() - 1;
    let mut bytes = 0;
    for (l, (_, ny)) in d.slab.iter().enumerate() {
        let g = if l == 0 { 2 } else { 1 };
        let fill = 8 * g * (*ny as u64 + 2 * g) * neighbours;
        let smooths = l < last || !d.below.is_empty();
        let fills = if smooths { 10 } else { 0 } + u64::from(l > 0);
        bytes += fills * fill;
    }
    let (starts, ny) = &d.slab[last];
    let owned = |q: usize| starts[q]..starts[q + 1];
    let coarse = match d.below.first() {
        // The restriction of r's columns goes to rank 0; rank 0 sends the windows.
        Some(&(ncx, ncy)) => {
            let part = |q: usize| {
                let o = owned(q);
                (o.end.div_ceil(2) - o.start.div_ceil(2)) * ncy
            };
            let window = |q: usize| {
                let o = owned(q);
                ((o.end / 2 + 1).min(ncx) - o.start.saturating_sub(1) / 2) * ncy
            };
            if r == 0 {
                (1..ranks).map(window).sum::<usize>()
            } else {
                part(r)
            }
        }
        // The coarsest level is a slab level: its owned columns go to rank 0 and back.
        None => {
            if r == 0 {
                (1..ranks).map(|q| owned(q).len() * ny).sum::<usize>()
            } else {
                owned(r).len() * ny
            }
        }
    };
    if ranks == 1 {
        return 0;
    }
    bytes + 8 * coarse as u64
}

fn check(nx: usize, ny: usize, ranks: usize, agglomerates: bool) -> String {
    let d = design(nx, ny, ranks);
    assert_eq!(
        !d.below.is_empty(),
        agglomerates,
        "{nx} x {ny} on {ranks} ranks: the design"
    );
    let coarsest = d.below.last().copied().unwrap_or_else(|| {
        let (s, ny) = d.slab.last().unwrap();
        (*s.last().unwrap(), *ny)
    });
    let (rows, hash) = run(ranks, nx, ny);
    for (r, row) in rows.iter().enumerate() {
        let want = expected_bytes(&d, r, ranks);
        println!(
            "{nx} x {ny}, {ranks} ranks, rank {r}: {row:?}; design: {} slab + {} agglomerated \
             levels, coarsest {coarsest:?}, {want} B",
            d.slab.len(),
            d.below.len()
        );
        assert_eq!(row.depth, d.slab.len() + d.below.len(), "rank {r}: depth");
        assert_eq!(row.slab, d.slab.len(), "rank {r}: slab levels");
        if r == 0 {
            assert_eq!(
                row.held,
                d.below.len(),
                "rank 0 holds the agglomerated levels"
            );
            assert_eq!(
                row.lu,
                coarsest.0 * coarsest.1,
                "rank 0 holds the coarse LU"
            );
        } else {
            assert_eq!(row.held, 0, "rank {r} holds agglomerated levels");
            assert_eq!(row.lu, 0, "rank {r} holds a coarse LU");
        }
        assert_eq!(row.bytes, want, "rank {r}: bytes sent in one V-cycle");
    }
    hash
}

#[test]
fn coarse_levels_live_on_rank_zero_and_each_rank_gets_back_only_its_window() {
    // 32 columns: on 3 ranks slab levels 32, 16, 8 (3/3/2 columns), then 4 x 64 and 2 x 32
    // agglomerated; on 2 ranks 2 x 32 agglomerated; on 1 rank every level a slab level.
    let one = check(32, 512, 1, false);
    assert_eq!(check(32, 512, 2, true), one, "2 ranks differ from 1");
    assert_eq!(check(32, 512, 3, true), one, "3 ranks differ from 1");
    // 24 x 24 on 3 ranks: the coarsest level, 6 x 6, is a slab level (2 columns each).
    let one = check(24, 24, 1, false);
    assert_eq!(check(24, 24, 3, false), one, "3 ranks differ from 1");
    assert!(!one.is_empty());
}

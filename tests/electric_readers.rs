//! A rank holds the curve data (control points) only of the particles near its slab, not of
//! every particle: runs the `electric_scene` example's `row` scene (particles of radius 3 µm
//! evenly spaced along x in a 150 µm box at 128², h = 150/128 µm) on 4 ranks, and checks each
//! rank's count against the particles whose bounding box widened by `READ_MARGIN` cells
//! reaches its slab (from the scene's geometry and the slab each rank prints). The forces are
//! bitwise those of 1 rank, which holds every particle, also after a move that takes particles
//! out of the reach of the ranks holding their jumps (the warm start is relayed by the
//! particles' owners).

use depsim::geometry::symmetric_count;
use depsim::physics::electrostatics::geometry::READ_MARGIN;
use std::f64::consts::PI;

const WIDTH: f64 = 150.0;
const CELLS: usize = 128;
const RADIUS: f64 = 3.0;

struct Run {
    /// The JSON report and the bit patterns of the forces and of the potential's sum.
    results: Vec<String>,
    /// Per rank: `[first column, end column, particles held, control points held]`.
    held: Vec<[usize; 4]>,
}

fn run(ranks: usize, particles: usize, moved: Option<&str>) -> Run {
    let mut cmd = testing::mpirun(ranks, &testing::example("electric_scene"));
    cmd.args([&CELLS.to_string(), "row"])
        .env("ELECTRIC_RADII", format!("{RADIUS},{RADIUS}"))
        .env("ELECTRIC_ROW", particles.to_string());
    if let Some(dx) = moved {
        cmd.env("ELECTRIC_MOVE", dx);
    }
    let out = testing::stdout_of(&mut cmd, &format!("{ranks} ranks"));
    let results = out
        .lines()
        .filter(|l| l.starts_with("bits") || l.starts_with('{'))
        .map(String::from)
        .collect();
    let held = out
        .lines()
        .filter_map(|l| l.strip_prefix("held "))
        .map(|l| {
            let v: Vec<usize> = l.split(' ').map(|x| x.parse().unwrap()).collect();
            [v[1], v[2], v[3], v[4]]
        })
        .collect();
    Run { results, held }
}

#[test]
fn a_rank_holds_only_the_curves_of_particles_near_its_slab() {
    let (particles, ranks) = (8, 4);
    let h = WIDTH / CELLS as f64;
    // Control points per particle (spacing 1 cell), as the geometry counts them.
    let n = symmetric_count(2.0 * PI * RADIUS / h, 16);
    let centre = |k: usize| (k as f64 + 0.5) * WIDTH / particles as f64;
    let one = run(1, particles, None);
    assert_eq!(one.held, vec![[0, CELLS, particles, particles * n]]);
    let four = run(ranks, particles, None);
    assert_eq!(four.results, one.results, "4 ranks differ from 1 rank");
    assert_eq!(four.held.len(), ranks, "{:?}", four.held);
    for (rank, &[start, end, held, controls]) in four.held.iter().enumerate() {
        let (lo, hi) = (start as f64 * h, end as f64 * h);
        // Those whose bounding box widened by the margin reaches the slab: what it may read.
        let reach = RADIUS + READ_MARGIN * h;
        let near = (0..particles)
            .filter(|&k| centre(k) - reach < hi && centre(k) + reach >= lo)
            .count();
        // Those whose boundary crosses its columns: what it must read.
        let crossing = (0..particles)
            .filter(|&k| centre(k) - RADIUS < hi && centre(k) + RADIUS >= lo)
            .count();
        println!(
            "rank {rank}: columns {start}..{end}, holds {held} particles ({controls} control \
             points), {crossing} cross its slab, {near} reach it, {particles} in all"
        );
        assert!(
            crossing <= held && held <= near,
            "rank {rank} holds {held} particles, not within {crossing}..={near}"
        );
        assert_eq!(controls, held * n, "rank {rank}: control points held");
        assert!(
            near < particles,
            "the scene must leave particles out of every slab's reach"
        );
    }
    // Two particles moved by −25 µm: from 37.5 and 112.5 µm to 12.5 and 87.5 µm, out of the
    // reach of ranks 1 and 3 (slabs from 37.5 and 112.5 µm), which hold jumps of them from
    // the first solve; a warm start lost on the way would change the iterations and bits.
    let one = run(1, 2, Some("-25"));
    let four = run(ranks, 2, Some("-25"));
    assert_eq!(
        four.results, one.results,
        "moved: 4 ranks differ from 1 rank"
    );
}

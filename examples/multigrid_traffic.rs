//! The coarse multigrid levels each rank holds and the bytes it sends in one V-cycle, for
//! `tests/multigrid_traffic.rs`: `mpirun -n P target/release/examples/multigrid_traffic NX NY`.
//!
//! The grid: NX x NY cells of the unit width, ghost width 2 on the fine level (the coarse
//! slab levels have 1), Neumann at y = 0, H. One preconditioning V-cycle from zero on a
//! fixed right-hand side. Printed per rank:
//! `rank r depth D slab S held A lu L bytes B`, where `L` is the order of the coarse LU this
//! rank holds (0 if none) and `B` the bytes it sent in the V-cycle; rank 0 also prints
//! `hash H`, a hash of the bits of the whole correction.

use decomposition::{Environment, Field, Stagger};
use depsim::grid::{Grid, SlabGrid};
use depsim::solvers::multigrid::{Multigrid, YBoundary};

fn main() {
    let env = Environment::init().unwrap();
    let comm = env.comm();
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("NX NY"))
        .collect();
    let [nx, ny] = args[..] else {
        panic!("usage: multigrid_traffic NX NY");
    };
    let grid = Grid::new(1.0, ny as f64 / nx as f64, nx, ny);
    let slab = SlabGrid::new(grid.clone(), comm, 2).unwrap();
    let layout = slab.layout(Stagger::Cell, 2, false).unwrap();
    let mg = Multigrid::new(layout.clone(), grid.h, YBoundary::Neumann).unwrap();
    let f = Field::from_fn(layout.clone(), |i, j| {
        ((7 * i + 13 * j) % 17) as f64 - 8.0 + 0.25 * (i as f64 * 0.3).sin()
    });
    let mut z = Field::zeros(layout);
    let before = comm.times();
    mg.precondition(comm, &f, &mut z);
    let bytes = comm.times().since(&before).bytes_sent;
    let whole = comm.gather_f64_to(0, &z.owned_values());
    println!(
        "rank {} depth {} slab {} held {} lu {} bytes {bytes}",
        comm.rank(),
        mg.depth(),
        mg.slab_levels().len(),
        mg.agglomerated_levels_held(),
        mg.coarse_lu_order().unwrap_or(0),
    );
    if comm.is_root() {
        // FNV-1a over the bits, in global x-major order.
        let hash = whole.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, v| {
            v.to_bits()
                .to_le_bytes()
                .iter()
                .fold(h, |h, &b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3))
        });
        println!("hash {hash:016x}");
    }
}

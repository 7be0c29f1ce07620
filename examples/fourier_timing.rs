//! One Fourier Stokes solve (`StokesSolver::solve_with_source` with the Fourier method) on
//! smooth nonzero fields: median and minimum wall time of repeated solves, and a digest of
//! the solution (the same on any rank count); with `FOURIER_DUMP=PATH` rank 0 writes the
//! solution (u, p, v, owned values, x-major, little-endian f64) to PATH.
//! `cargo run --release --example fourier_timing -- N [SOLVES]`

use decomposition::Environment;
use depsim::grid::{Grid, SlabGrid};
use depsim::physics::NetFlux;
use depsim::solvers::stokes::StokesSolver;
use std::time::Instant;

fn main() {
    let env = Environment::init().unwrap();
    let comm = env.comm();
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().map_or(256, |a| a.parse().unwrap());
    let solves: usize = args.next().map_or(40, |a| a.parse().unwrap());
    let slab = SlabGrid::new(Grid::new(150e-6, 150e-6, n, n), comm, 5).unwrap();
    let mut stokes = StokesSolver::new(&slab, NetFlux::Free).unwrap();
    let z = stokes.zeros();
    let wave = |s: f64| {
        move |i: usize, j: usize| {
            let (x, y) = (i as f64 + 0.3 * s, j as f64 - 0.7 * s);
            (0.013 * x * y + s).sin() + 0.5 * (0.11 * x - 0.07 * y * s).cos()
        }
    };
    let fu = decomposition::Field::from_fn(z.u.layout().clone(), wave(1.0));
    let fv = decomposition::Field::from_fn(z.v.layout().clone(), wave(2.0));
    let g = decomposition::Field::from_fn(z.p.layout().clone(), wave(3.0));
    let mut x = stokes.zeros();
    let mut time = |source: bool| {
        let mut t: Vec<f64> = (0..solves)
            .map(|_| {
                comm.barrier();
                let t0 = Instant::now();
                stokes.solve_with_source(comm, &fu, &fv, source.then_some(&g), &mut x);
                t0.elapsed().as_secs_f64()
            })
            .collect();
        t.sort_by(f64::total_cmp);
        (t[t.len() / 2], t[0])
    };
    let (plain, plain_min) = time(false);
    let (source, source_min) = time(true);
    let mut digest = 0u64;
    let mut largest = 0.0f64;
    for f in [&x.u, &x.p, &x.v] {
        for v in f.gather_global(comm) {
            digest = digest.rotate_left(5) ^ v.to_bits();
            largest = largest.max(v.abs());
        }
    }
    if let Ok(path) = std::env::var("FOURIER_DUMP") {
        let all: Vec<u8> = [&x.u, &x.p, &x.v]
            .iter()
            .flat_map(|f| f.gather_global(comm))
            .flat_map(|v| v.to_le_bytes())
            .collect();
        if comm.rank() == 0 {
            std::fs::write(path, all).unwrap();
        }
    }
    if comm.rank() == 0 {
        println!(
            "{n}² on {} ranks: solve median {:.3} ms (min {:.3}), with mass source median {:.3} ms (min {:.3}); digest {digest:016x}, largest {largest:e}",
            comm.size(),
            1e3 * plain,
            1e3 * plain_min,
            1e3 * source,
            1e3 * source_min
        );
    }
}

//! Conditioning of the interface coupling's mobility `M` (boundary velocity per control
//! force): assembles M column by column for one circle and prints its spectrum, with and
//! without the body-block preconditioner.
//! `cargo run --release --example iim_conditioning -- N SPACING BLOB`

use decomposition::Environment;
use depsim::geometry::{Circle, Pose};
use depsim::grid::{Grid, SlabGrid};
use depsim::physics::hydrodynamics::sharp::{SharpFlow, SharpGeometry};
use depsim::physics::{NetFlux, Particle};
use depsim::solvers::stokes::StokesSolver;
use nalgebra::DMatrix;
use std::sync::Arc;

fn main() {
    let env = Environment::init().unwrap();
    let comm = env.comm();
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).map_or(64, |a| a.parse().unwrap());
    let spacing: f64 = args.get(2).map_or(1.5, |a| a.parse().unwrap());
    // The 150 µm box's cell size on an n² grid, in a 60 µm box.
    let cells = (n as f64 * 60.0 / 150.0).round() as usize;
    let grid = Grid::new(60e-6, 60e-6, cells, cells);
    let slab = SlabGrid::new(grid, comm, 5).unwrap();
    let shape: Arc<dyn depsim::geometry::Shape> =
        if args.get(3).map(String::as_str) == Some("ellipse") {
            Arc::new(depsim::geometry::Ellipse::new(9e-6, 4.5e-6))
        } else {
            Arc::new(Circle::new(9e-6))
        };
    let angle: f64 = args.get(4).map_or(0.0, |a| a.parse().unwrap());
    let particles = vec![Particle::new(
        shape,
        Pose::new([30.3e-6, 29.6e-6], angle.to_radians()),
        1e-5,
    )];
    let geo = SharpGeometry::new(comm, &slab, &particles, spacing).unwrap();
    let mut stokes = StokesSolver::new(&slab, NetFlux::Free).unwrap();
    let mut flow = SharpFlow::new(&geo, &mut stokes);
    let nu = 2 * geo.len();
    let mut m = DMatrix::<f64>::zeros(nu, nu);
    for c in 0..nu {
        let mut lam = vec![0.0; nu];
        lam[c] = 1.0;
        let (vel, _) = flow.response(comm, &lam, None);
        for r in 0..nu {
            m[(r, c)] = vel[r];
        }
    }
    let asym = (&m - m.transpose()).abs().max() / m.abs().max();
    let sym = 0.5 * (&m + m.transpose());
    let mut eig: Vec<f64> = sym.symmetric_eigen().eigenvalues.iter().copied().collect();
    eig.sort_by(f64::total_cmp);
    println!("controls {}, asymmetry {asym:.2e}", geo.len());
    println!("symmetric-part eigenvalues: lowest {:?}", &eig[..6]);
    println!("highest {:?}", &eig[eig.len() - 3..]);
    let svd = m.clone().svd(true, true);
    let mut s: Vec<(f64, usize)> = svd.singular_values.iter().copied().zip(0..).collect();
    s.sort_by(|a, b| a.0.total_cmp(&b.0));
    println!(
        "singular values: lowest {:?}, highest {:.3e}",
        s[..6].iter().map(|v| v.0).collect::<Vec<_>>(),
        s[s.len() - 1].0
    );
    // The right singular vector of the second-smallest value (the smallest is the uniform
    // normal force): where it lives.
    let v = svd.v_t.as_ref().unwrap().row(s[1].1).transpose();
    let mut mags: Vec<(f64, usize)> = (0..geo.len())
        .map(|k| (v[2 * k].hypot(v[2 * k + 1]), k))
        .collect();
    mags.sort_by(|a, b| b.0.total_cmp(&a.0));
    println!(
        "second-smallest mode largest at controls {:?}",
        &mags[..6]
            .iter()
            .map(|m| (m.1, (m.0 * 100.0).round() / 100.0))
            .collect::<Vec<_>>()
    );
    // The response to a uniform normal force (zero in the continuum).
    let mut lam = vec![0.0; nu];
    for (k, n) in geo.controls[0].normal.iter().enumerate() {
        lam[2 * k] = n[0] * geo.weights(0)[k];
        lam[2 * k + 1] = n[1] * geo.weights(0)[k];
    }
    let (vel, _) = flow.response(comm, &lam, None);
    let mv = vel.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    println!("uniform normal force: largest boundary velocity {mv:.2e}");
}

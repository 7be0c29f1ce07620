//! The distributed geometric multigrid on its own: a manufactured solution of the
//! cell-centred Poisson problem converges at second order, and MG-preconditioned FGMRES
//! needs a grid-independent number of iterations.

use decomposition::{Environment, Field, Stagger};
use depsim::grid::{Grid, SlabGrid};
use depsim::solvers::krylov::KrylovParams;
use depsim::solvers::multigrid::{Multigrid, YBoundary};
use std::f64::consts::PI;

#[test]
fn poisson_manufactured_solution_and_grid_independent_iterations() {
    let env = Environment::init().unwrap();
    let comm = env.comm();
    // u = sin(π x) cos(π y) on [0,1]²: u = 0 at x = 0, 1; ∂u/∂y = 0 at y = 0, 1.
    let exact = |x: f64, y: f64| (PI * x).sin() * (PI * y).cos();
    let mut errs = vec![];
    let mut its = vec![];
    for n in [32usize, 64, 128, 256, 512] {
        let grid = Grid::new(1.0, 1.0, n, n);
        let slab = SlabGrid::new(grid.clone(), comm, 2).unwrap();
        let layout = slab.layout(Stagger::Cell, 1, false).unwrap();
        let mg = Multigrid::new(layout.clone(), grid.h, YBoundary::Neumann).unwrap();
        let f = Field::from_fn(layout.clone(), |i, j| {
            let [x, y] = grid.cell_center(i as isize, j as isize);
            -2.0 * PI * PI * exact(x, y)
        });
        let mut u = Field::zeros(layout);
        let p = KrylovParams {
            rtol: 1e-10,
            ..Default::default()
        };
        let rep = mg.solve(comm, &f, &mut u, &p);
        assert!(rep.converged, "n = {n}: {rep:?}");
        let mut e = 0.0f64;
        for i in u.owned_x() {
            for j in 0..n {
                let [x, y] = grid.cell_center(i as isize, j as isize);
                e = e.max((u[(i as isize, j as isize)] - exact(x, y)).abs());
            }
        }
        errs.push(comm.max(e));
        its.push(rep.iterations);
        println!(
            "n = {n}: levels {}, iterations {}, error {:.3e}",
            mg.depth(),
            rep.iterations,
            errs.last().unwrap()
        );
    }
    for w in errs.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!((1.9..2.1).contains(&order), "order {order}: {errs:?}");
    }
    assert!(its.iter().all(|&k| k <= 12), "iterations {its:?}");
    assert!(
        its[4] <= its[0] + 2,
        "iterations grow with the grid: {its:?}"
    );
}

//! MAC Stokes solver: a discrete manufactured solution is recovered — by the direct Fourier
//! solve to rounding (also with a mass source in the continuity rows) (also with the time-derivative shift of a Navier–Stokes step), by FGMRES on line multigrid to its tolerance with an iteration count that
//! does not grow with the grid; the line multigrid converges at a grid-independent rate.

use decomposition::{Environment, Field, Stagger};
use depsim::grid::{Grid, SlabGrid};
use depsim::physics::NetFlux;
use depsim::solvers::stokes::line_mg::{ColumnBc, LineMultigrid};
use depsim::solvers::stokes::{StokesMethod, StokesSolver, GHOST};
use std::f64::consts::TAU;

/// Iterations, relative velocity error, and relative residual `|A x − b|∞ / |b|∞`.
fn manufactured(
    comm: &decomposition::Comm,
    nx: usize,
    ny: usize,
    method: StokesMethod,
    shift: f64,
) -> (usize, f64, f64) {
    let grid = Grid::new(2.0, 1.0, nx, ny);
    let slab = SlabGrid::new(grid, comm, GHOST).unwrap();
    let mut solver = StokesSolver::new(&slab, NetFlux::Free).unwrap();
    solver.method = method;
    solver.set_shift(shift);
    // Discrete stream function on nodes, zero on both walls: (u, v) is exactly div-free.
    let psi = |i: usize, j: usize| {
        let (x, y) = (i as f64 / nx as f64, j as f64 / ny as f64);
        (TAU * x).sin() * (std::f64::consts::PI * y).sin().powi(2) * (1.0 + y)
    };
    let mut exact = solver.zeros();
    exact.u = Field::from_fn(exact.u.layout().clone(), |i, j| psi(i, j + 1) - psi(i, j));
    exact.v = Field::from_fn(exact.v.layout().clone(), |i, j| {
        -(psi((i + 1) % nx, j) - psi(i, j))
    });
    exact.p = Field::from_fn(exact.p.layout().clone(), |i, j| {
        let (x, y) = ((i as f64 + 0.5) / nx as f64, (j as f64 + 0.5) / ny as f64);
        (TAU * x).cos() * y
    });
    let mut b = solver.zeros();
    solver.apply(comm, &exact, &mut b);
    let mut x = solver.zeros();
    let rep = solver.solve(comm, &b.u, &b.v, &mut x);
    assert!(rep.krylov.converged, "{rep:?}");
    let scale = exact.u.raw().iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let err = exact
        .u
        .owned_values()
        .iter()
        .zip(x.u.owned_values())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let mut ax = solver.zeros();
    solver.apply(comm, &x, &mut ax);
    let inf = |a: &Field, b: &Field| {
        a.owned_values()
            .iter()
            .zip(b.owned_values())
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max)
    };
    let bnorm =
        b.u.owned_values()
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
    let res = inf(&ax.u, &b.u).max(inf(&ax.v, &b.v)).max(inf(&ax.p, &b.p)) / bnorm;
    (rep.krylov.iterations, err / scale, res)
}

fn poisson_cycles(comm: &decomposition::Comm, n: usize) -> usize {
    let grid = Grid::new(1.0, 1.0, n, n);
    let slab = SlabGrid::new(grid, comm, GHOST).unwrap();
    let lay = slab.layout(Stagger::FaceX, GHOST, true).unwrap();
    let mut mg = LineMultigrid::new(lay.clone(), ColumnBc::DirichletHalf, 0.0);
    let b = Field::from_fn(lay.clone(), |i, j| ((i * 7 + j * 13) % 11) as f64 - 5.0);
    let mut x = Field::zeros(lay);
    let (cycles, res) = mg.solve(comm, &b, &mut x, 1e-10, 50);
    assert!(
        res <= 1e-10,
        "line multigrid stalled at {res} after {cycles} cycles"
    );
    cycles
}

#[test]
fn stokes_solver_is_exact_and_grid_independent() {
    let env = Environment::init().unwrap();
    let comm = env.comm();
    let mut its = Vec::new();
    for (nx, ny) in [(64, 32), (256, 128)] {
        let (it, err, res) = manufactured(comm, nx, ny, StokesMethod::Multigrid, 0.0);
        println!("stokes {nx}x{ny}: {it} FGMRES iterations, relative error {err:.2e}, residual {res:.1e}");
        assert!(err < 1e-7, "{nx}x{ny}: error {err}");
        its.push(it);
        // The direct solve: exact up to rounding (condition number ~ ny² of the Laplacian
        // times 1e-16 ≈ 1e-12 for the error; the residual stays at a few ulps).
        // With the shift `c` of a Navier–Stokes step (`(c − Δ)u + ∇p`; c = 1e-4 is water at
        // a 0.05 s step, c = 10 a step far below the viscous time of a cell).
        for c in [0.0, 1e-4, 10.0] {
            let (_, err, res) = manufactured(comm, nx, ny, StokesMethod::Fourier, c);
            println!("fourier {nx}x{ny}, shift {c}: relative error {err:.2e}, residual {res:.1e}");
            assert!(
                err < 1e-10 && res < 1e-12,
                "{nx}x{ny}, shift {c}: error {err}, residual {res}"
            );
        }
        let (it, err, _) = manufactured(comm, nx, ny, StokesMethod::Multigrid, 10.0);
        println!("stokes {nx}x{ny}, shift 10: {it} FGMRES iterations, relative error {err:.2e}");
        assert!(err < 1e-7, "{nx}x{ny}, shift 10: error {err}");
    }
    assert!(
        its[1] <= its[0] + 4,
        "iterations grow with the grid: {its:?}"
    );
    // An odd number of columns: the direct solve's real transforms take the complex path.
    for c in [0.0, 10.0] {
        let (_, err, res) = manufactured(comm, 45, 30, StokesMethod::Fourier, c);
        println!("fourier 45x30, shift {c}: relative error {err:.2e}, residual {res:.1e}");
        assert!(
            err < 1e-10 && res < 1e-12,
            "45x30, shift {c}: error {err}, residual {res}"
        );
    }
    mass_source_is_recovered(comm);
    let c: Vec<usize> = [64, 256].iter().map(|&n| poisson_cycles(comm, n)).collect();
    println!("line multigrid V-cycles to 1e-10: {c:?}");
    assert!(c[1] <= c[0] + 2 && c[1] <= 20, "{c:?}");
}

/// A velocity field that is not divergence-free (v with a mean-mode part, zero on the walls):
/// the continuity rows `−D u = g` with that field's own `g` recover it to rounding, for both
/// solvers and with a shift.
fn mass_source_is_recovered(comm: &decomposition::Comm) {
    let (nx, ny) = (64, 48);
    let grid = Grid::new(2.0, 1.5, nx, ny);
    let slab = SlabGrid::new(grid, comm, GHOST).unwrap();
    for (method, c) in [
        (StokesMethod::Fourier, 0.0),
        (StokesMethod::Fourier, 10.0),
        (StokesMethod::Multigrid, 0.0),
    ] {
        let mut solver = StokesSolver::new(&slab, NetFlux::Free).unwrap();
        solver.method = method;
        solver.set_shift(c);
        let mut exact = solver.zeros();
        exact.u = Field::from_fn(exact.u.layout().clone(), |i, j| {
            let (x, y) = (i as f64 / nx as f64, (j as f64 + 0.5) / ny as f64);
            (TAU * x).cos() * y * (1.0 - y) + 0.3 * y
        });
        exact.v = Field::from_fn(exact.v.layout().clone(), |i, j| {
            let (x, y) = ((i as f64 + 0.5) / nx as f64, j as f64 / ny as f64);
            (std::f64::consts::PI * y).sin().powi(2) * (1.0 + 0.5 * (TAU * x).sin() + y)
        });
        exact.p = Field::from_fn(exact.p.layout().clone(), |i, j| {
            let (x, y) = ((i as f64 + 0.5) / nx as f64, (j as f64 + 0.5) / ny as f64);
            (TAU * x).sin() * (y - 0.5) + (TAU * 2.0 * x).cos()
        });
        let mut b = solver.zeros();
        solver.apply(comm, &exact, &mut b);
        let mut x = solver.zeros();
        let rep = solver.solve_with_source(comm, &b.u, &b.v, Some(&b.p), &mut x);
        assert!(rep.krylov.converged, "{rep:?}");
        let err = [(&exact.u, &x.u), (&exact.v, &x.v), (&exact.p, &x.p)]
            .iter()
            .map(|(a, b)| {
                a.owned_values()
                    .iter()
                    .zip(b.owned_values())
                    .map(|(p, q)| (p - q).abs())
                    .fold(0.0, f64::max)
            })
            .fold(0.0, f64::max);
        println!("{method:?}, shift {c}: max error {err:.2e}");
        let tol = if method == StokesMethod::Fourier {
            1e-11
        } else {
            1e-7
        };
        assert!(err < tol, "{method:?}, shift {c}: error {err}");
    }
}

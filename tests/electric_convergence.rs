//! φ and interface-E convergence of the IIM against the analytic circle in a uniform field
//! (exact exterior solution imposed on all four sides), σ_p/σ_f = 1e-3, 0.1, 10, 1e3.
//! Prints the table of docs/electric.md: `cargo test --release --test electric_convergence -- --nocapture`.

mod electric_common;

use decomposition::Environment;
use depsim::grid::{Grid, SlabGrid};
use depsim::physics::electrostatics::{ElectricOptions, ElectricSolver};
use electric_common::*;
use std::sync::Arc;

#[test]
fn circle_in_uniform_field_converges_at_second_order() {
    let env = Environment::init().unwrap();
    let comm = env.comm();
    let cells = [32, 64, 128, 256];
    let fl = fluid(1.0, 1.0);
    let el = electrodes(0.0, 0.0);
    for ratio in [1e-3, 0.1, 10.0, 1e3] {
        let ex = Arc::new(ExactCircle {
            c: [0.503, 0.4985],
            a: 0.25,
            k: (ratio - 1.0) / (ratio + 1.0),
            e0: 1.0,
        });
        let (mut ephi, mut ef, mut ep, mut its) = (vec![], vec![], vec![], vec![]);
        let mut egrid = vec![];
        println!("sigma_p/sigma_f = {ratio:e}");
        println!(
            "{:>6} {:>11} {:>11} {:>11} {:>5} {:>8}",
            "cells", "phi_max", "E_fluid", "E_part", "its", "mg/its"
        );
        for &n in &cells {
            let grid = Grid::new(1.0, 1.0, n, n);
            let slab = SlabGrid::new(grid.clone(), comm, 5).unwrap();
            let e2 = ex.clone();
            let opts = ElectricOptions {
                exact_boundary: Some(Arc::new(move |x| e2.phi(x))),
                contour: false,
                ..Default::default()
            };
            let mut solver = ElectricSolver::new(&slab, comm, &el, &fl, opts).unwrap();
            let p = vec![circle(ex.c, ex.a, ratio)];
            let sol = solver.solve(comm, &fl, &el, &p).unwrap();
            let mut e = 0.0f64;
            for i in sol.potential.owned_x() {
                for j in 0..n {
                    let x = grid.cell_center(i as isize, j as isize);
                    e = e.max((sol.potential[(i as isize, j as isize)] - ex.phi(x)).abs());
                }
            }
            let (mut a, mut b) = (0.0f64, 0.0f64);
            for m in &sol.markers {
                let x = ex.e_fluid(m.position);
                a = a.max((m.field_fluid[0] - x[0]).hypot(m.field_fluid[1] - x[1]));
                let x = ex.e_inside();
                b = b.max((m.field_particle[0] - x[0]).hypot(m.field_particle[1] - x[1]));
            }
            // Grid E (output fields) away from the box walls, both sides of the interface.
            let mut eg = 0.0f64;
            for i in sol.potential.owned_x() {
                for j in 2..n - 2 {
                    if i < 2 || i >= n - 2 {
                        continue;
                    }
                    let x = grid.cell_center(i as isize, j as isize);
                    let r = (x[0] - ex.c[0]).hypot(x[1] - ex.c[1]);
                    let want = if r >= ex.a {
                        ex.e_fluid(x)
                    } else {
                        ex.e_inside()
                    };
                    let got = [
                        sol.field_x[(i as isize, j as isize)],
                        sol.field_y[(i as isize, j as isize)],
                    ];
                    eg = eg.max((got[0] - want[0]).hypot(got[1] - want[1]));
                }
            }
            egrid.push(comm.max(eg));
            let e = comm.max(e);
            println!(
                "{n:>6} {e:>11.3e} {a:>11.3e} {b:>11.3e} {:>5} {:>8.1}",
                sol.iterations,
                sol.poisson_iterations as f64 / sol.iterations as f64
            );
            ephi.push(e);
            ef.push(a);
            ep.push(b);
            its.push((sol.iterations, sol.poisson_iterations));
        }
        let (o_phi, o_ef, o_ep) = (
            observed_order(&cells, &ephi),
            observed_order(&cells, &ef),
            observed_order(&cells, &ep),
        );
        let o_eg = observed_order(&cells, &egrid);
        println!("orders: phi {o_phi:.2}, E fluid {o_ef:.2}, E particle {o_ep:.2}; grid E {egrid:?} order {o_eg:.2}");
        assert!(o_eg >= 1.5, "ratio {ratio}: grid E order {o_eg}");
        assert!(o_phi >= 1.8, "ratio {ratio}: phi order {o_phi}");
        assert!(o_ef >= 1.5, "ratio {ratio}: fluid-side E order {o_ef}");
        assert!(o_ep >= 1.5, "ratio {ratio}: particle-side E order {o_ep}");
        // Relative errors, E0 = 1, a = 0.25: the finest grid is accurate.
        assert!(
            ephi[3] < 2e-5 && ef[3] < 5e-4,
            "ratio {ratio}: {ephi:?} {ef:?}"
        );
        // Iteration counts do not grow with the grid.
        let (first, last) = (its[0], its[3]);
        assert!(
            last.0 <= first.0 + 1 && last.0 <= 10,
            "interface iterations {its:?}"
        );
        assert!(last.1 <= first.1 + 10, "multigrid iterations {its:?}");
    }
}

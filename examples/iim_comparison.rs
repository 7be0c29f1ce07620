//! Measured comparison of three immersed interface methods for `div(σ grad φ) = 0` with a
//! conductivity jump on a circle (the analytic circle in a uniform field, exact exterior
//! solution imposed on the four box sides, as in `examples/electric_convergence.rs`):
//!
//! - `augmented`: the library's augmented IIM (GMRES over `q = [∂φ/∂n]`, multigrid Poisson);
//! - `LL`: the classical LeVeque–Li IIM (6-point stencils at irregular cells);
//! - `MPP`: Li–Ito's maximum-principle-preserving IIM (9-point stencils from a small QP).
//!
//! The classical systems are solved by faer's sparse LU and, separately, by FGMRES
//! preconditioned with one multigrid V-cycle of the constant-coefficient Laplacian (its
//! iteration count and time are reported). Single rank (a study, not library code).
//!
//! `cargo run --release --example iim_comparison [-- RATIO...] [--cells N,N,..] [--max-its M]`
//! (`M`: FGMRES iteration limit for the classical systems, default 1000).
//!
//! Columns: max-norm error of φ over all cells and its order; max error of the fluid-side E at
//! the control points from the jump-aware fit (`E_jump`) and from a one-sided fluid-only fit
//! (`E_side`); net force |F|/(ε_f E0² a) on the lone circle (exactly 0) from the surface and the
//! contour integral, and the net current |∮ ∂φ/∂n ds|/(E0 a) through that contour (exactly 0);
//! Krylov iterations (augmented: interface GMRES / total V-cycles; classical:
//! V-cycle-preconditioned FGMRES); seconds for the cold solve (augmented: solver set-up and
//! solve; classical: assembly, LU, FGMRES); the warm-started re-solve after moving the circle by
//! 0.1 h (iterations, seconds); irregular rows that are not M-matrix rows.

#[path = "iim_comparison/stencil.rs"]
mod stencil;
#[path = "iim_comparison/system.rs"]
mod system;

use decomposition::{Environment, Field};
use depsim::geometry::{Circle, Pose};
use depsim::grid::{Grid, SlabGrid};
use depsim::operators::iim::LocalFit;
use depsim::physics::electrostatics::geometry::InterfaceGeometry;
use depsim::physics::electrostatics::mst;
use depsim::physics::electrostatics::{ElectricOptions, ElectricSolver, GHOST};
use depsim::physics::{ElectricParams, FluidParams, Particle};
use depsim::solvers::krylov::KrylovParams;
use depsim::solvers::multigrid::{Multigrid, YBoundary};
use std::sync::Arc;
use std::time::Instant;
use system::{assemble, reconstruct_jump, solve_krylov, solve_lu, Scheme};

/// The analytic circle in a uniform field (DESIGN §6), as in `electric_convergence`.
struct Exact {
    c: [f64; 2],
    a: f64,
    k: f64,
    e0: f64,
}

impl Exact {
    fn phi(&self, x: [f64; 2]) -> f64 {
        let (dx, dy) = (x[0] - self.c[0], x[1] - self.c[1]);
        let r = dx.hypot(dy);
        let ct = if r > 0.0 { dx / r } else { 0.0 };
        if r >= self.a {
            -self.e0 * (r - self.k * self.a * self.a / r) * ct
        } else {
            -self.e0 * (1.0 - self.k) * r * ct
        }
    }
    fn e_fluid(&self, x: [f64; 2]) -> [f64; 2] {
        let (dx, dy) = (x[0] - self.c[0], x[1] - self.c[1]);
        let r2 = dx * dx + dy * dy;
        let a2k = self.k * self.a * self.a;
        let gx = -self.e0 * (1.0 - a2k * (r2 - 2.0 * dx * dx) / (r2 * r2));
        let gy = -self.e0 * (a2k * 2.0 * dx * dy / (r2 * r2));
        [-gx, -gy]
    }
}

#[derive(Default, Clone)]
struct Row {
    cells: usize,
    phi: f64,
    e_jump: f64,
    e_side: f64,
    f_surface: f64,
    f_contour: f64,
    flux: f64,
    its: String,
    seconds: String,
    warm: String,
    note: String,
}

/// Interface errors and net forces of a potential `u` with jump `q` on `geo`.
fn interface_measures(
    comm: &decomposition::Comm,
    geo: &InterfaceGeometry,
    grid: &Grid,
    particles: &[Particle],
    u: &Field,
    q: &[f64],
    ex: &Exact,
) -> [f64; 5] {
    let (qs, dq) = geo.per_particle(q);
    let (mut ej, mut es) = (0.0f64, 0.0f64);
    for f in &geo.fits {
        let jd = geo.control(0).at_control(f.index, &qs[0], &dq[0]);
        let e = ex.e_fluid(jd.x);
        let g = f.fit.eval(u, jd.q, jd.dq_ds);
        ej = ej.max((g[1] + e[0]).hypot(g[2] + e[1]));
        let side = LocalFit::new(jd.x, grid.h, &geo.regions, None).expect("one-sided fit");
        let g = side.eval(u, 0.0, 0.0);
        es = es.max((g[1] + e[0]).hypot(g[2] + e[1]));
    }
    let (surf, _) = mst::surface_forces(comm, geo, u, &qs, &dq, particles, 1.0);
    let delta = [mst::contour_offset(0, particles, grid.width, grid.height)];
    let cont = mst::contour_forces(comm, geo, u, particles, 1.0, grid.h, grid.nx, &delta);
    // Net current through the same contour, ∮ ∂φ/∂n ds (zero: no charge on the particle).
    let p = &particles[0];
    let m = 4 * grid.nx;
    let dt = std::f64::consts::TAU / m as f64;
    let mut flux = 0.0;
    for k in 0..m {
        let t = k as f64 * dt;
        let nb = p.body.shape.normal(t);
        let xb = p.body.shape.point(t);
        let x = p
            .body
            .pose
            .to_world([xb[0] + delta[0] * nb[0], xb[1] + delta[0] * nb[1]]);
        let nw = p.body.pose.rotate(nb);
        let g = LocalFit::new(x, grid.h, &geo.regions, None)
            .expect("contour fit")
            .eval(u, 0.0, 0.0);
        let w = p.body.shape.speed(t) * (1.0 + p.body.shape.curvature(t) * delta[0]) * dt;
        flux += w * (g[1] * nw[0] + g[2] * nw[1]);
    }
    [
        flux.abs() / (ex.e0 * ex.a),
        ej,
        es,
        surf[0][0].hypot(surf[0][1]) / (ex.e0 * ex.e0 * ex.a),
        cont[0][0].hypot(cont[0][1]) / (ex.e0 * ex.e0 * ex.a),
    ]
}

fn circle(ex: &Exact, sp: f64, shift: f64) -> Vec<Particle> {
    vec![Particle::new(
        Arc::new(Circle::new(ex.a)),
        Pose::new([ex.c[0] + shift, ex.c[1] + 0.5 * shift], 0.3),
        sp,
    )]
}

fn main() {
    let env = Environment::init().expect("MPI");
    let comm = env.comm();
    if comm.size() != 1 {
        eprintln!("iim_comparison: a single-rank study; run it without mpirun");
        std::process::exit(2);
    }
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut ratios = vec![];
    let mut cells = vec![32, 64, 128, 256, 512];
    let mut max_its = 1000;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        if a == "--cells" {
            let list = it.next().map(String::as_str).unwrap_or("");
            cells = match list.split(',').map(str::parse).collect() {
                Ok(c) => c,
                Err(_) => {
                    eprintln!("iim_comparison: --cells wants a list like 32,64,128, got '{list}'");
                    std::process::exit(2);
                }
            };
        } else if a == "--max-its" {
            let v = it.next().map(String::as_str).unwrap_or("");
            max_its = match v.parse() {
                Ok(m) => m,
                Err(_) => {
                    eprintln!("iim_comparison: --max-its wants a count, got '{v}'");
                    std::process::exit(2);
                }
            };
        } else if let Ok(r) = a.parse::<f64>() {
            ratios.push(r);
        } else {
            eprintln!("iim_comparison: a conductivity ratio must be a number, got '{a}'");
            std::process::exit(2);
        }
    }
    if ratios.is_empty() {
        ratios = vec![1e-3, 0.1, 10.0, 1e3];
    }
    let sf = 1.0;
    let fluid = FluidParams::new(sf, 1.0, 1.0, 1.0);
    let electric = ElectricParams::dc(0.0, 0.0);
    for &ratio in &ratios {
        let sp = ratio * sf;
        let ex = Arc::new(Exact {
            c: [0.503, 0.4985],
            a: 0.25,
            k: (sp - sf) / (sp + sf),
            e0: 1.0,
        });
        let mut tables: [Vec<Row>; 3] = [vec![], vec![], vec![]];
        for &n in &cells {
            let grid = Grid::new(1.0, 1.0, n, n);
            let slab = SlabGrid::new(grid.clone(), comm, GHOST).expect("slab");
            let layout = slab
                .layout(decomposition::Stagger::Cell, GHOST, false)
                .expect("layout");
            let particles = circle(&ex, sp, 0.0);
            let moved = circle(&ex, sp, 0.1 * grid.h);
            let geo =
                InterfaceGeometry::new(comm, &slab, &layout, &particles, 1.0).expect("geometry");
            let phi_error = |u: &Field| {
                let mut e = 0.0f64;
                for i in 0..n as isize {
                    for j in 0..n as isize {
                        e = e.max((u[(i, j)] - ex.phi(grid.cell_center(i, j))).abs());
                    }
                }
                e
            };

            // Augmented IIM (library).
            let e2 = ex.clone();
            let opts = ElectricOptions {
                exact_boundary: Some(Arc::new(move |x| e2.phi(x))),
                ..Default::default()
            };
            let t0 = Instant::now();
            let mut solver =
                ElectricSolver::new(&slab, comm, &electric, &fluid, opts).expect("solver");
            let sol = solver.solve_potential(comm, &particles).expect("solve");
            let cold = t0.elapsed().as_secs_f64();
            let m = interface_measures(comm, &geo, &grid, &particles, &sol.potential, &sol.q, &ex);
            let t1 = Instant::now();
            let w = solver.solve_potential(comm, &moved).expect("warm solve");
            let warm = t1.elapsed().as_secs_f64();
            tables[0].push(Row {
                cells: n,
                phi: phi_error(&sol.potential),
                flux: m[0],
                e_jump: m[1],
                e_side: m[2],
                f_surface: m[3],
                f_contour: m[4],
                its: format!("{}/{}", sol.iterations, sol.poisson_iterations),
                seconds: format!("{cold:.3}"),
                warm: format!("{}/{} {warm:.3}", w.iterations, w.poisson_iterations),
                note: String::new(),
            });

            // Classical IIM, both stencils.
            let mg = Multigrid::new(layout.clone(), grid.h, YBoundary::Dirichlet).expect("mg");
            let bfun = |x: [f64; 2]| ex.phi(x);
            for (slot, scheme) in [(1, Scheme::LeVequeLi), (2, Scheme::Mpp)] {
                let t0 = Instant::now();
                let sys = assemble(&grid, &particles[0], sf, scheme, &bfun);
                let t_asm = t0.elapsed().as_secs_f64();
                let t0 = Instant::now();
                let lu = solve_lu(&sys.a, &sys.rhs);
                let t_lu = t0.elapsed().as_secs_f64();
                let params = KrylovParams {
                    rtol: 1e-10,
                    atol: 0.0,
                    max_iters: max_its,
                    restart: 100,
                };
                let mut x = vec![0.0; sys.a.n];
                let t0 = Instant::now();
                let rep = solve_krylov(comm, &mg, &sys.a, &sys.rhs, &mut x, &params);
                let t_kr = t0.elapsed().as_secs_f64();
                let its = if rep.converged {
                    rep.iterations.to_string()
                } else {
                    format!("n.c.({:.0e})", rep.residual / rep.rhs_norm)
                };
                // Warm start after the move: re-assemble, FGMRES from the previous solution.
                let t0 = Instant::now();
                let sys2 = assemble(&grid, &moved[0], sf, scheme, &bfun);
                let mut x2 = x.clone();
                let rep2 = solve_krylov(comm, &mg, &sys2.a, &sys2.rhs, &mut x2, &params);
                let t_w = t0.elapsed().as_secs_f64();
                let warm = if rep2.converged {
                    format!("{} {t_w:.3}", rep2.iterations)
                } else {
                    format!("n.c. {t_w:.3}")
                };
                let values = lu.unwrap_or(x);
                let mut u = Field::zeros(layout.clone());
                u.set_owned_from_global(&values);
                u.fill_halo(comm);
                let (q, qrep) = reconstruct_jump(&geo, &particles, sf, &u);
                let m = interface_measures(comm, &geo, &grid, &particles, &u, &q, &ex);
                let mut note = format!(
                    "irr {} wrong-sign {} max|γh²| {:.1e} q-its {}",
                    sys.irregular, sys.wrong_sign_rows, sys.max_coefficient, qrep.iterations
                );
                if scheme == Scheme::Mpp {
                    note += &format!(" infeasible {}", sys.mpp_infeasible);
                }
                tables[slot].push(Row {
                    cells: n,
                    phi: phi_error(&u),
                    flux: m[0],
                    e_jump: m[1],
                    e_side: m[2],
                    f_surface: m[3],
                    f_contour: m[4],
                    its,
                    seconds: format!("{t_asm:.3}+{t_lu:.3}lu|{t_kr:.3}kr"),
                    warm,
                    note,
                });
            }
        }
        println!("\nsigma_p/sigma_f = {ratio:e}");
        for (name, rows) in ["augmented", "LL", "MPP"].iter().zip(&tables) {
            println!("{name}");
            println!(
                "{:>5} {:>9} {:>5} {:>9} {:>5} {:>9} {:>5} {:>8} {:>8} {:>8} {:>13} {:>24} {:>13}  notes",
                "cells",
                "phi_max",
                "ord",
                "E_jump",
                "ord",
                "E_side",
                "ord",
                "F_surf",
                "F_cont",
                "flux",
                "its",
                "seconds",
                "warm"
            );
            for (i, r) in rows.iter().enumerate() {
                let ord = |f: fn(&Row) -> f64| {
                    if i == 0 {
                        f64::NAN
                    } else {
                        (f(&rows[i - 1]) / f(r)).ln()
                            / (r.cells as f64 / rows[i - 1].cells as f64).ln()
                    }
                };
                println!(
                    "{:>5} {:>9.2e} {:>5.2} {:>9.2e} {:>5.2} {:>9.2e} {:>5.2} {:>8.1e} {:>8.1e} {:>8.1e} {:>13} {:>24} {:>13}  {}",
                    r.cells,
                    r.phi,
                    ord(|r| r.phi),
                    r.e_jump,
                    ord(|r| r.e_jump),
                    r.e_side,
                    ord(|r| r.e_side),
                    r.f_surface,
                    r.f_contour,
                    r.flux,
                    r.its,
                    r.seconds,
                    r.warm,
                    r.note
                );
            }
        }
    }
}

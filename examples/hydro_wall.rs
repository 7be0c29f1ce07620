//! Drag on a cylinder translating perpendicular to one plane wall against Jeffrey & Onishi
//! (Q. J. Mech. Appl. Math. 34, 1981): `F / (μ U) = 4π / (α − tanh α)`, `cosh α = d/a`,
//! d the height of the centre above the wall, a the radius.
//!
//! The cylinder sits at height d above the bottom wall y = 0 of a channel of height H,
//! periodic length W; a force normal to the wall gives the rigid velocity from the constraint
//! solve (mobility problem; by the mirror symmetry about the vertical through the centre it
//! neither drifts along the wall nor spins, and the net flux vanishes).
//!
//! - `cargo run --release --example hydro_wall`: the sweep of `docs/hydrodynamics.md` (domain
//!   size, then d/a ∈ {1.25, 1.5, 2, 3, 4} × a ∈ {4 … 32} cells), markdown tables.
//! - `cargo run --release --example hydro_wall -- A_CELLS D_OVER_A [H_OVER_A [W_OVER_H [free|zero [SPACING]]]]`:
//!   one case (defaults H = 40 a, W = H, free net flux, marker spacing 2 cells), one JSON line;
//!   `velocity_y` is printed in full (shortest round-trip form) for rank comparisons.

use decomposition::{Comm, Environment};
use depsim::grid::{Grid, SlabGrid};
use depsim::physics::hydrodynamics::{HydroOptions, HydroSolver, RigidSolution};
use depsim::physics::{FluidParams, NetFlux, Particle};

/// Jeffrey & Onishi (1981): resistance `F / (μ U)` per unit length for translation normal to
/// the wall.
fn jeffrey_onishi(d_over_a: f64) -> f64 {
    let alpha = d_over_a.acosh();
    4.0 * std::f64::consts::PI / (alpha - alpha.tanh())
}

struct Case {
    a_cells: f64,
    d_over_a: f64,
    h_over_a: f64,
    w_over_h: f64,
    net_flux: NetFlux,
    spacing: f64,
}

impl Case {
    fn new(a_cells: f64, d_over_a: f64, h_over_a: f64, w_over_h: f64) -> Self {
        Self {
            a_cells,
            d_over_a,
            h_over_a,
            w_over_h,
            net_flux: NetFlux::Free,
            spacing: 2.0,
        }
    }
}

struct Measured {
    nx: usize,
    ny: usize,
    drag: f64,
    sol: RigidSolution,
}

impl Measured {
    fn error(&self, c: &Case) -> f64 {
        self.drag / jeffrey_onishi(c.d_over_a) - 1.0
    }
}

const RADIUS: f64 = 10e-6;
const MU: f64 = 1e-3;

fn measure(comm: &Comm, c: &Case) -> Measured {
    let h = RADIUS / c.a_cells;
    let ny = (c.h_over_a * c.a_cells).round() as usize;
    let nx = (c.w_over_h * ny as f64).round() as usize;
    let grid = Grid::new(nx as f64 * h, ny as f64 * h, nx, ny);
    let width = grid.width;
    let slab = SlabGrid::new(grid, comm, 2).unwrap();
    let fluid = FluidParams::new(1e-4, 80.0, MU, 1000.0).with_net_flux(c.net_flux);
    let particle = Particle::circle(RADIUS, [0.5 * width, c.d_over_a * RADIUS], 1e-5);
    let opts = HydroOptions {
        marker_spacing: c.spacing,
        ..Default::default()
    };
    let mut solver = HydroSolver::new(&slab, &fluid, opts).unwrap();
    // Pushed towards the wall.
    let force = -1e-9;
    let sol = solver
        .solve(
            comm,
            std::slice::from_ref(&particle),
            &[([0.0, force], 0.0)],
        )
        .unwrap();
    Measured {
        nx,
        ny,
        drag: force / (MU * sol.velocities[0][1]),
        sol,
    }
}

fn arg<T: std::str::FromStr>(args: &[String], i: usize, default: T) -> T {
    args.get(i).map_or(default, |s| {
        s.parse()
            .unwrap_or_else(|_| panic!("argument {i}: cannot parse {s:?}"))
    })
}

fn one(comm: &Comm, args: &[String]) {
    let mut c = Case::new(
        arg(args, 1, 8.0),
        arg(args, 2, 2.0),
        arg(args, 3, 40.0),
        arg(args, 4, 1.0),
    );
    c.net_flux = match args.get(5).map_or("free", |s| s.as_str()) {
        "free" => NetFlux::Free,
        "zero" => NetFlux::Zero,
        s => panic!("argument 5 (net flux): expected free or zero, got {s:?}"),
    };
    c.spacing = arg(args, 6, 2.0);
    let m = measure(comm, &c);
    let s = &m.sol;
    if comm.is_root() {
        println!(
            "{{\"a_cells\":{},\"d_over_a\":{},\"h_over_a\":{},\"w_over_h\":{},\"nx\":{},\"ny\":{},\"markers\":{},\"drag\":{:.6},\"jeffrey_onishi\":{:.6},\"error\":{:.5},\"velocity_y\":{:e},\"u_ratio\":{:.2e},\"omega_a_ratio\":{:.2e},\"mean_pressure_gradient\":{:.3e},\"iterations\":{},\"residual\":{:.2e},\"rigidity\":{:.2e},\"seconds\":{:.3}}}",
            c.a_cells,
            c.d_over_a,
            c.h_over_a,
            c.w_over_h,
            m.nx,
            m.ny,
            s.markers,
            m.drag,
            jeffrey_onishi(c.d_over_a),
            m.error(&c),
            s.velocities[0][1],
            s.velocities[0][0] / s.velocities[0][1],
            s.angular_velocities[0] * RADIUS / s.velocities[0][1],
            s.mean_pressure_gradient,
            s.iterations,
            s.residual,
            s.rigidity_error,
            s.wall_time,
        );
    }
}

fn sweep(comm: &Comm) {
    let root = comm.is_root();
    if root {
        println!("Domain size (a = 4 cells): drag F/(μU) and error against Jeffrey & Onishi\n");
        println!("| d/a | H/a | W/a | grid | F/(μU) | error |");
        println!("|---|---|---|---|---|---|");
    }
    for d in [1.5, 2.0, 4.0] {
        for (hh, w) in [
            (40.0, 1.0),
            (80.0, 0.5),
            (40.0, 2.0),
            (80.0, 1.0),
            (160.0, 1.0),
        ] {
            let c = Case::new(4.0, d, hh, w);
            let m = measure(comm, &c);
            if root {
                println!(
                    "| {d} | {hh} | {} | {} × {} | {:.4} | {:+.3}% |",
                    hh * w,
                    m.nx,
                    m.ny,
                    m.drag,
                    100.0 * m.error(&c)
                );
            }
        }
    }
    if root {
        println!("\nRefinement (H = W = 40 a)\n");
        println!("| d/a | gap/a | a / h | grid | markers | F/(μU) | Jeffrey–Onishi | error | constraint its | s |");
        println!("|---|---|---|---|---|---|---|---|---|---|");
    }
    for d in [1.25, 1.5, 2.0, 3.0, 4.0] {
        for a in [4.0, 6.0, 8.0, 12.0, 16.0, 24.0, 32.0] {
            let c = Case::new(a, d, 40.0, 1.0);
            let m = measure(comm, &c);
            if root {
                println!(
                    "| {d} | {} | {a} | {} × {} | {} | {:.4} | {:.4} | {:+.3}% | {} | {:.2} |",
                    d - 1.0,
                    m.nx,
                    m.ny,
                    m.sol.markers,
                    m.drag,
                    jeffrey_onishi(d),
                    100.0 * m.error(&c),
                    m.sol.iterations,
                    m.sol.wall_time
                );
            }
        }
    }
}

fn main() {
    let env = Environment::init().unwrap();
    let comm = env.comm();
    let args: Vec<String> = std::env::args().collect();
    if args.len() > 1 {
        one(comm, &args);
    } else {
        sweep(comm);
    }
}

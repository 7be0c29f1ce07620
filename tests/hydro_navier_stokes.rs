//! Navier–Stokes mode without particles ([`InertialFlow`], the production path: variable-step
//! BDF2 with the advection extrapolated): a decaying shear wave between no-slip walls,
//! `u = U0 sin(π y/H) exp(−ν π² t/H²)`, `v = 0` (an exact solution: the advection vanishes),
//! is second order in space and in time; the advection operator alone is second order.

use decomposition::{Comm, Environment, Field};
use depsim::grid::{Grid, SlabGrid};
use depsim::physics::hydrodynamics::inertial::InertialFlow;
use depsim::physics::hydrodynamics::{HydroOptions, HydroSolver};
use depsim::physics::{FluidModel, FluidParams, NetFlux};
use depsim::solvers::stokes::advection::advection;
use depsim::solvers::stokes::StokesSolver;
use std::f64::consts::PI;

const H: f64 = 1e-4;
const U0: f64 = 1e-3;

fn fluid() -> FluidParams {
    FluidParams::water().with_model(FluidModel::NavierStokes)
}

/// Max error of u at t = 0.05 H²/ν after `steps` equal steps on `ny` cells across, against
/// the continuous decay rate or (`semi_discrete`) that of the discrete Laplacian's mode,
/// relative to U0.
fn run(comm: &Comm, ny: usize, steps: usize, semi_discrete: bool) -> f64 {
    let f = fluid();
    let nu = f.viscosity / f.density;
    let t_end = 0.05 * H * H / nu;
    let grid = Grid::new(H / 2.0, H, ny / 2, ny);
    let slab = SlabGrid::new(grid, comm, 2).unwrap();
    let dt = t_end / steps as f64;
    let h = slab.grid.h;
    let y = |j: usize| (j as f64 + 0.5) * h;
    let mut hydro = HydroSolver::new(&slab, &f, HydroOptions::default()).unwrap();
    let rest = hydro.zeros();
    let u0 = Field::from_fn(rest.u.layout().clone(), |_, j| U0 * (PI * y(j) / H).sin());
    let mut flow = InertialFlow::new(&slab, &f);
    flow.seed(0.0, &u0, &rest.v);
    let mut last = None;
    for n in 1..=steps {
        let t = n as f64 * dt;
        assert!(flow.stable_step(comm, 0.5) >= dt);
        last = Some(flow.solve(comm, &mut hydro, t, &[], &[]).unwrap());
        flow.commit(t);
    }
    let sol = last.unwrap();
    let rate = if semi_discrete {
        nu * 2.0 * (1.0 - (PI / ny as f64).cos()) / (h * h)
    } else {
        nu * PI * PI / (H * H)
    };
    let decay = (-rate * t_end).exp();
    let err_u = sol
        .u
        .owned_values()
        .iter()
        .enumerate()
        .map(|(k, v)| (v - U0 * decay * (PI * y(k % ny) / H).sin()).abs())
        .fold(0.0, f64::max);
    let err_v = sol
        .v
        .owned_values()
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(err_v < 1e-12 * U0, "v = {err_v}");
    err_u / U0
}

/// One test: MPI initialises once per process.
#[test]
fn navier_stokes_mode() {
    let env = Environment::init().unwrap();
    decaying_shear_wave_is_second_order_in_space_and_time(env.comm());
    advection_is_second_order(env.comm());
}

/// `(u·∇)u` of `u = sin(kx) sin(πy/H)`, `v = cos(kx) sin(πy/H)` (both vanish on the walls).
fn advection_is_second_order(comm: &Comm) {
    let k = 2.0 * PI / H;
    let s = |y: f64| (PI * y / H).sin();
    let c = |y: f64| (PI * y / H).cos();
    let errs: Vec<f64> = [16usize, 32, 64]
        .iter()
        .map(|&ny| {
            let grid = Grid::new(H, H, ny, ny);
            let slab = SlabGrid::new(grid, comm, 2).unwrap();
            let h = slab.grid.h;
            let zero = StokesSolver::new(&slab, NetFlux::Free).unwrap().zeros();
            let mut u = Field::from_fn(zero.u.layout().clone(), |i, j| {
                (k * i as f64 * h).sin() * s((j as f64 + 0.5) * h)
            });
            let mut v = Field::from_fn(zero.v.layout().clone(), |i, j| {
                (k * (i as f64 + 0.5) * h).cos() * s(j as f64 * h)
            });
            let (nu, nv) = advection(comm, &mut u, &mut v, h);
            let mut e = 0.0f64;
            for i in nu.owned_x() {
                for j in 0..ny {
                    let (x, y) = (i as f64 * h, (j as f64 + 0.5) * h);
                    let (u, ux, uy) = (
                        (k * x).sin() * s(y),
                        k * (k * x).cos() * s(y),
                        (k * x).sin() * PI / H * c(y),
                    );
                    let v = (k * x).cos() * s(y);
                    e = e.max((nu[(i as isize, j as isize)] - (u * ux + v * uy)).abs());
                }
                for j in 1..ny {
                    let (x, y) = ((i as f64 + 0.5) * h, j as f64 * h);
                    let u = (k * x).sin() * s(y);
                    let (v, vx, vy) = (
                        (k * x).cos() * s(y),
                        -k * (k * x).sin() * s(y),
                        (k * x).cos() * PI / H * c(y),
                    );
                    e = e.max((nv[(i as isize, j as isize)] - (u * vx + v * vy)).abs());
                }
            }
            e * H
        })
        .collect();
    let orders: Vec<f64> = errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    println!("advection errors {errs:?}, orders {orders:?}");
    assert!(orders.iter().all(|&o| o > 1.8), "{orders:?}");
}

fn decaying_shear_wave_is_second_order_in_space_and_time(comm: &Comm) {
    // Space: dt small enough that the time error is negligible.
    let es: Vec<f64> = [16, 32, 64]
        .iter()
        .map(|&n| run(comm, n, 200, false))
        .collect();
    let os: Vec<f64> = es.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    println!("space errors {es:?}, orders {os:.2?}");
    assert!(os.iter().all(|&o| (o - 2.0).abs() < 0.2), "{os:?}");
    // Time: against the semi-discrete solution, so only the time error remains.
    let et: Vec<f64> = [4, 8, 16].iter().map(|&s| run(comm, 32, s, true)).collect();
    let ot: Vec<f64> = et.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    println!("time errors {et:?}, orders {ot:.2?}");
    assert!(ot.iter().all(|&o| (o - 2.0).abs() < 0.2), "{ot:?}");
}

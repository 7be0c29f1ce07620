//! `depsim bench coupled`: one coupled velocity evaluation — `depsim velocities` on the
//! paper's case 2c (the embedded default scene: solver set-up, the electric solve, the
//! Maxwell-stress forces and the rigid-body Stokes solve, all cold) — at several grids: wall
//! time, iterations, and the error of the particles' velocities and angular velocities
//! against the finest grid asked for.

use super::{bench_scene, default_scene_on, Error, ParetoPoint};
use crate::app::commands::velocities::{velocities, VelocitiesReport};
use decomposition::Comm;
use std::fmt::Write;

macro_rules! w {
    ($($t:tt)*) => { writeln!($($t)*).expect("writing to a String") };
}

fn evaluate(comm: &Comm, n: usize) -> Result<VelocitiesReport, Error> {
    let scene = bench_scene(comm, &default_scene_on(n)?, "<bench coupled>")?;
    let mut report = velocities(&scene, comm)?;
    report.wall_time_seconds = comm.max(report.wall_time_seconds);
    Ok(report)
}

/// The particles' velocities and angular velocities (as `[ω, 0]`, to share the error norm).
fn motion(r: &VelocitiesReport) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
    r.particles
        .iter()
        .map(|p| (p.velocity, [p.angular_velocity, 0.0]))
        .unzip()
}

/// Largest `|a − b|` over the particles, relative to the largest `|b|`.
fn relative_error(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    let diff = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x[0] - y[0]).hypot(x[1] - y[1]))
        .fold(0.0, f64::max);
    diff / b.iter().map(|y| y[0].hypot(y[1])).fold(0.0, f64::max)
}

/// The benchmark table (markdown) and its (seconds, velocity error) points. `cells`: grids,
/// the last (finest) being the reference.
pub fn coupled(comm: &Comm, cells: &[usize]) -> Result<(String, Vec<ParetoPoint>), Error> {
    let (&finest, coarse) = cells
        .split_last()
        .filter(|(_, c)| !c.is_empty())
        .ok_or("bench coupled needs at least two grids (the last is the reference)")?;
    let reference = evaluate(comm, finest)?;
    let (v_ref, w_ref) = motion(&reference);
    let mut out = String::new();
    w!(
        out,
        "Case 2c, one cold `depsim velocities` (set-up included); reference {finest}²: {:.2} s, |U| = {:.4e} m/s, |Ω| = {:.4e} rad/s (largest over the particles).\n",
        reference.wall_time_seconds,
        v_ref.iter().map(|v| v[0].hypot(v[1])).fold(0.0, f64::max),
        w_ref.iter().map(|w| w[0].abs()).fold(0.0, f64::max),
    );
    w!(
        out,
        "| grid | interface its | constraint its | Stokes its | wall s | velocity error | angular velocity error |"
    );
    w!(out, "|---|---|---|---|---|---|---|");
    let mut points = Vec::new();
    for &n in coarse {
        let r = evaluate(comm, n)?;
        let (v, w) = motion(&r);
        let (ev, ew) = (relative_error(&v, &v_ref), relative_error(&w, &w_ref));
        w!(
            out,
            "| {n}² | {} | {} | {} | {:.2} | {ev:.2e} | {ew:.2e} |",
            r.electric_interface_iterations,
            r.constraint_iterations,
            r.stokes_iterations,
            r.wall_time_seconds
        );
        points.push(ParetoPoint {
            family: "grid refinement",
            label: format!("{n}²"),
            seconds: r.wall_time_seconds,
            error: ev,
        });
    }
    Ok((out, points))
}

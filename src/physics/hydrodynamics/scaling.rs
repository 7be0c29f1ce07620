//! What both couplings' constraint solves share: the scaling of the loads and background
//! velocities to an O(1) system (forces by the largest load `F_s`, velocities as `μU/F_s`,
//! torques per cell), and the way back to physical units and a [`RigidSolution`].

use super::RigidSolution;
use crate::geometry::Vec2;
use crate::solvers::krylov::KrylovReport;
use crate::solvers::stokes::StokesVec;
use decomposition::Comm;
use std::time::Instant;

/// The scaled data of one solve.
pub(super) struct Scaled {
    /// Force scale `F_s`, N/m (0 when there is nothing to move the particles).
    pub fs: f64,
    /// `(F_x, F_y, τ/h)/F_s` per particle.
    pub loads: Vec<[f64; 3]>,
    /// Background velocities at the markers times `μ/F_s` (2 per marker; empty for none).
    pub background: Vec<f64>,
}

/// Scales `loads` and the background velocities (m/s, 2 per marker or control point, each
/// rank its own): the velocity scale is their largest magnitude on any rank. Collective.
pub(super) fn scale_over(
    comm: &Comm,
    loads: &[(Vec2, f64)],
    h: f64,
    mu: f64,
    background: Option<&[f64]>,
) -> Scaled {
    let w_scale = comm.max(max_abs(background));
    scale_with(loads, h, mu, background, w_scale)
}

fn max_abs(background: Option<&[f64]>) -> f64 {
    background.map_or(0.0, |w| w.iter().fold(0.0f64, |m, v| m.max(v.abs())))
}

fn scale_with(
    loads: &[(Vec2, f64)],
    h: f64,
    mu: f64,
    background: Option<&[f64]>,
    w_scale: f64,
) -> Scaled {
    let fs = loads
        .iter()
        .map(|(f, t)| f[0].abs().max(f[1].abs()).max(t.abs() / h))
        .fold(mu * w_scale, f64::max);
    let scaled = loads
        .iter()
        .map(|(f, t)| {
            if fs > 0.0 {
                [f[0] / fs, f[1] / fs, t / (h * fs)]
            } else {
                [0.0; 3]
            }
        })
        .collect();
    let background = match background {
        Some(w) if fs > 0.0 => w.iter().map(|v| v * mu / fs).collect(),
        _ => Vec::new(),
    };
    Scaled {
        fs,
        loads: scaled,
        background,
    }
}

/// A converged constraint solve in scaled units.
pub(super) struct Outcome<'a> {
    /// `(U, Ω)` of every particle, scaled.
    pub y: Vec<f64>,
    pub report: KrylovReport,
    pub stokes_iterations: usize,
    /// The flow of λ (grid units) and its mean body force.
    pub state: StokesVec,
    pub beta: f64,
    /// The flow of the body force alone (m/s, Pa) and its mean pressure gradient (Pa/m).
    pub background: Option<(&'a StokesVec, f64)>,
}

impl Outcome<'_> {
    /// The solution in SI units, with the marker (or control-point) count of every body and
    /// the rigidity error of the converged flow.
    pub fn finish(
        self,
        (h, mu, fs): (f64, f64, f64),
        markers: usize,
        rigidity_error: f64,
        t0: Instant,
    ) -> RigidSolution {
        let mut state = self.state;
        let (uv, pv) = (fs / mu, fs / h);
        for f in [&mut state.u, &mut state.v] {
            f.raw_mut().iter_mut().for_each(|x| *x *= uv);
        }
        state.p.raw_mut().iter_mut().for_each(|x| *x *= pv);
        let mut mean_pressure_gradient = -self.beta * fs / (h * h);
        if let Some((flow, gradient)) = self.background {
            for (a, b) in [
                (&mut state.u, &flow.u),
                (&mut state.v, &flow.v),
                (&mut state.p, &flow.p),
            ] {
                a.raw_mut()
                    .iter_mut()
                    .zip(b.raw())
                    .for_each(|(x, y)| *x += y);
            }
            mean_pressure_gradient += gradient;
        }
        let y = &self.y;
        let n = y.len() / 3;
        let velocities = (0..n).map(|k| [y[3 * k] * uv, y[3 * k + 1] * uv]).collect();
        let angular_velocities = (0..n).map(|k| y[3 * k + 2] * uv / h).collect();
        let report = self.report;
        RigidSolution {
            velocities,
            angular_velocities,
            iterations: report.iterations,
            stokes_iterations: self.stokes_iterations,
            residual: report.residual / report.rhs_norm.max(f64::MIN_POSITIVE),
            converged: report.converged,
            rigidity_error,
            mean_pressure_gradient,
            markers,
            wall_time: t0.elapsed().as_secs_f64(),
            u: state.u,
            v: state.v,
            p: state.p,
        }
    }
}

/// The report of a solve with nothing to move (no load, no flow).
pub(super) fn at_rest() -> KrylovReport {
    KrylovReport {
        iterations: 0,
        residual: 0.0,
        rhs_norm: 0.0,
        converged: true,
    }
}

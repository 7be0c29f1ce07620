//! Rigid particles in Navier–Stokes flow: the fluid's momentum carried from step to step,
//! the rigid constraint imposed at the end of each step (rigid-body IB for inertial flow,
//! Kallemov, Bhalla, Griffith & Donev, CAMCoS 11, 2016, §5, with neutrally buoyant bodies:
//! the fluid inside the marker ring carries the particle's inertia).
//!
//! Step `tₙ → t = tₙ + Δt`, variable-step BDF2 for the time derivative (L-stable: the viscous
//! modes of a DEP scene are stiff by ρh²/(μΔt) ≈ 1e-5) and its extrapolation for the explicit
//! advection, `ω = Δt/Δtₙ₋₁`:
//!
//! ```text
//!   ρ (a₀ u + a₁ uⁿ + a₂ uⁿ⁻¹)/Δt + ρ N* = μ Δu − ∇p + S λ,   ∇·u = 0,   J u = K Y,   Kᵀλ = F
//!   a₀ = (1+2ω)/(1+ω),  a₁ = −(1+ω),  a₂ = ω²/(1+ω),   N* = (1+ω) N(uⁿ) − ω N(uⁿ⁻¹)
//! ```
//!
//! (backward Euler, `a₀ = 1`, `N* = N(uⁿ)`, on the first step). Moved to the left, the known
//! terms are a body force and `a₀ρ/Δt` shifts the Stokes operator: one
//! [`HydroSolver::solve_driven`]. With `ρ → 0` the step is exactly the steady Stokes solve.
//! The flow starts from the steady Stokes flow of the first configuration (the start-up
//! transient of a particle lasts `ρa²/μ`, 2e-5 s for a = 5 µm in water).
//!
//! Evaluations and commits: a solve at time `t` starts from the committed state at `tₙ < t`
//! and is kept as pending; [`InertialFlow::commit`] makes the pending solve of time `t` the new
//! committed state (the time stepper commits the evaluation at each accepted state, and a
//! rejected trial simply never gets committed).

use super::{Drive, HydroError, HydroSolver, RigidSolution};
use crate::geometry::Vec2;
use crate::grid::SlabGrid;
use crate::physics::{FluidParams, Particle};
use crate::solvers::stokes::advection::advection;
use decomposition::{Comm, Field};

/// A committed flow: velocity fields at `time`.
#[derive(Debug, Clone)]
struct Flow {
    time: f64,
    u: Field,
    v: Field,
}

/// The fluid state of a coupled Navier–Stokes run.
#[derive(Debug)]
pub struct InertialFlow {
    h: f64,
    density: f64,
    viscosity: f64,
    /// The committed state and the one before it (BDF2 history).
    current: Option<Flow>,
    previous: Option<Flow>,
    /// The most recent solve, not yet committed.
    pending: Option<Flow>,
}

/// Names of the state a checkpoint must keep, in the order of [`InertialFlow::save`].
pub const SAVED: [&str; 5] = ["times", "u", "v", "previous_u", "previous_v"];

impl InertialFlow {
    pub fn new(slab: &SlabGrid, fluid: &FluidParams) -> Self {
        Self {
            h: slab.grid.h,
            density: fluid.density,
            viscosity: fluid.viscosity,
            current: None,
            previous: None,
            pending: None,
        }
    }

    /// Commits `(u, v)` (m/s) as the flow at `time`, the start of the run's inertial part.
    pub fn seed(&mut self, time: f64, u: &Field, v: &Field) {
        self.current = Some(Flow {
            time,
            u: u.clone(),
            v: v.clone(),
        });
        self.previous = None;
        self.pending = None;
    }

    /// Time of the committed state (`None` before the first commit).
    pub fn time(&self) -> Option<f64> {
        self.current.as_ref().map(|f| f.time)
    }

    /// Rigid velocities at `time` for `loads`, from the committed state (the steady Stokes
    /// flow before anything is committed). Kept as pending.
    pub fn solve(
        &mut self,
        comm: &Comm,
        hydro: &mut HydroSolver,
        time: f64,
        particles: &[Particle],
        loads: &[(Vec2, f64)],
    ) -> Result<RigidSolution, HydroError> {
        let sol = match &mut self.current {
            None => hydro.solve(comm, particles, loads)?,
            Some(cur) => {
                let dt = time - cur.time;
                if !(dt > 0.0 && dt.is_finite()) {
                    return Err(HydroError::Options(format!(
                        "Navier–Stokes step from t = {} s to t = {time} s: the step must be positive",
                        cur.time
                    )));
                }
                let (rho, h) = (self.density, self.h);
                let (nu, nv) = advection(comm, &mut cur.u, &mut cur.v, h);
                let (a0, a1, a2, n1, n0, prev) = match &mut self.previous {
                    Some(prev) => {
                        let w = dt / (cur.time - prev.time);
                        let (pu, pv) = advection(comm, &mut prev.u, &mut prev.v, h);
                        (
                            (1.0 + 2.0 * w) / (1.0 + w),
                            -(1.0 + w),
                            w * w / (1.0 + w),
                            1.0 + w,
                            -w,
                            Some((pu, pv, &prev.u, &prev.v)),
                        )
                    }
                    None => (1.0, -1.0, 0.0, 1.0, 0.0, None),
                };
                // f = −ρ (a₁ uⁿ + a₂ uⁿ⁻¹)/Δt − ρ N*.
                let mut fu = Field::zeros(cur.u.layout().clone());
                let mut fv = Field::zeros(cur.v.layout().clone());
                for (f, (c, n), p) in [
                    (
                        &mut fu,
                        (&cur.u, &nu),
                        prev.as_ref().map(|(pu, _, u, _)| (*u, pu)),
                    ),
                    (
                        &mut fv,
                        (&cur.v, &nv),
                        prev.as_ref().map(|(_, pv, _, v)| (*v, pv)),
                    ),
                ] {
                    for (o, (cv, nv)) in f.raw_mut().iter_mut().zip(c.raw().iter().zip(n.raw())) {
                        *o = -rho * (a1 * cv / dt + n1 * nv);
                    }
                    if let Some((pvel, pn)) = p {
                        for (o, (pv, pnv)) in
                            f.raw_mut().iter_mut().zip(pvel.raw().iter().zip(pn.raw()))
                        {
                            *o -= rho * (a2 * pv / dt + n0 * pnv);
                        }
                    }
                }
                let shift = a0 * rho * h * h / (self.viscosity * dt);
                hydro.solve_driven(
                    comm,
                    particles,
                    loads,
                    Some(Drive {
                        shift,
                        fu: &fu,
                        fv: &fv,
                    }),
                )?
            }
        };
        self.pending = Some(Flow {
            time,
            u: sol.u.clone(),
            v: sol.v.clone(),
        });
        Ok(sol)
    }

    /// Makes the pending solve of `time` the committed state; nothing when there is none
    /// (e.g. right after a restore).
    pub fn commit(&mut self, time: f64) {
        if self.pending.as_ref().is_some_and(|p| p.time == time) {
            let next = self.pending.take().expect("pending");
            self.previous = self.current.replace(next);
        }
    }

    /// Largest step the explicit advection allows, `cfl h / max(|u|, |v|)` over the committed
    /// flow (∞ at rest or before the first commit).
    pub fn stable_step(&self, comm: &Comm, cfl: f64) -> f64 {
        let m = self.current.as_ref().map_or(0.0, |f| {
            [&f.u, &f.v]
                .iter()
                .map(|x| x.owned_values().iter().fold(0.0f64, |a, v| a.max(v.abs())))
                .fold(0.0, f64::max)
        });
        let m = comm.max(m);
        if m > 0.0 {
            cfl * self.h / m
        } else {
            f64::INFINITY
        }
    }

    /// The committed state as global arrays named by [`SAVED`] (collective): `times` holds
    /// the committed time and the previous one (NaN when absent).
    pub fn save(&self, comm: &Comm) -> Vec<(String, Vec<f64>)> {
        let t = |f: &Option<Flow>| f.as_ref().map_or(f64::NAN, |f| f.time);
        let gather = |f: &Option<Flow>, v: bool| {
            f.as_ref().map_or(Vec::new(), |f| {
                if v {
                    f.v.gather_global(comm)
                } else {
                    f.u.gather_global(comm)
                }
            })
        };
        vec![
            (SAVED[0].into(), vec![t(&self.current), t(&self.previous)]),
            (SAVED[1].into(), gather(&self.current, false)),
            (SAVED[2].into(), gather(&self.current, true)),
            (SAVED[3].into(), gather(&self.previous, false)),
            (SAVED[4].into(), gather(&self.previous, true)),
        ]
    }

    /// Restores a [`InertialFlow::save`]d state; `like` gives the field layouts (u, v).
    pub fn restore(
        &mut self,
        arrays: &[(String, Vec<f64>)],
        like: (&Field, &Field),
    ) -> Result<(), HydroError> {
        let get = |name: &str| {
            arrays
                .iter()
                .find(|(n, _)| n == name)
                .map(|(_, a)| a.as_slice())
                .ok_or_else(|| {
                    HydroError::Checkpoint(format!(
                        "checkpoint lacks the Navier–Stokes state `{name}`"
                    ))
                })
        };
        let times = get(SAVED[0])?;
        if times.len() != 2 {
            return Err(HydroError::Checkpoint(format!(
                "checkpoint's Navier–Stokes `times` holds {} values, expected 2",
                times.len()
            )));
        }
        let field = |name: &str, like: &Field| -> Result<Field, HydroError> {
            let a = get(name)?;
            let mut f = Field::zeros(like.layout().clone());
            let n = like.layout().nx * like.ny();
            if a.len() != n {
                return Err(HydroError::Checkpoint(format!(
                    "checkpoint's Navier–Stokes `{name}` holds {} values, the grid needs {n}",
                    a.len()
                )));
            }
            f.set_owned_from_global(a);
            Ok(f)
        };
        let flow = |t: f64, un: &str, vn: &str| -> Result<Option<Flow>, HydroError> {
            if t.is_nan() {
                return Ok(None);
            }
            Ok(Some(Flow {
                time: t,
                u: field(un, like.0)?,
                v: field(vn, like.1)?,
            }))
        };
        self.current = flow(times[0], SAVED[1], SAVED[2])?;
        self.previous = flow(times[1], SAVED[3], SAVED[4])?;
        self.pending = None;
        Ok(())
    }
}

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

    /// The committed flow and the one before it (the BDF2 history), newest first, as
    /// (time, u, v): what a checkpoint keeps.
    pub fn history(&self) -> Vec<(f64, &Field, &Field)> {
        [&self.current, &self.previous]
            .into_iter()
            .map_while(|f| f.as_ref().map(|f| (f.time, &f.u, &f.v)))
            .collect()
    }

    /// Restores an [`InertialFlow::history`] (newest first, at most two states, times
    /// decreasing; the fields in the solver's layouts, owned points set).
    pub fn restore(&mut self, history: Vec<(f64, Field, Field)>) -> Result<(), HydroError> {
        let times: Vec<f64> = history.iter().map(|h| h.0).collect();
        if history.len() > 2
            || times
                .windows(2)
                .any(|w| w[0].partial_cmp(&w[1]) != Some(std::cmp::Ordering::Greater))
        {
            return Err(HydroError::Checkpoint(format!(
                "checkpoint's Navier–Stokes history has times {times:?}: at most two, decreasing"
            )));
        }
        let mut flows = history.into_iter().map(|(time, u, v)| Flow { time, u, v });
        self.current = flows.next();
        self.previous = flows.next();
        self.pending = None;
        Ok(())
    }
}

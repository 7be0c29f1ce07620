//! The rigid-body flow solver as the time stepper's [`MobilitySolver`]: one warm-started
//! constraint solve per evaluation, steady Stokes or (Navier–Stokes mode, [`InertialFlow`])
//! one unsteady step from the committed flow; the stepper's accepted evaluations are
//! committed, and its next step is capped by the advective CFL bound of the committed flow. A solve that does not converge stops the run (its
//! residual and iteration count are in the message). The last solution is kept for the
//! field outputs.

use super::coupled::{MobilitySolver, SavedArray};
use super::electric_forces::SolveCost;
use crate::geometry::Vec2;
use crate::grid::SlabGrid;
use crate::physics::hydrodynamics::inertial::InertialFlow;
use crate::physics::hydrodynamics::{HydroError, HydroOptions, HydroSolver, RigidSolution};
use crate::physics::{FluidParams, Particle};
use decomposition::Comm;

/// Advective Courant bound of a Navier–Stokes run when the scene gives none.
pub const DEFAULT_CFL: f64 = 0.5;

pub struct FluidMobility<'c> {
    comm: &'c Comm,
    slab: SlabGrid,
    fluid: FluidParams,
    solver: HydroSolver,
    /// The Navier–Stokes flow and its advective Courant bound; `None` in Stokes mode.
    inertia: Option<(InertialFlow, f64)>,
    /// The most recent solution (u, v, p, iterations).
    pub last: Option<RigidSolution>,
    /// Cost of every solve so far: constraint iterations, inner Stokes iterations.
    pub cost: SolveCost,
}

impl<'c> FluidMobility<'c> {
    /// Steady Stokes mode.
    pub fn new(
        comm: &'c Comm,
        slab: &SlabGrid,
        fluid: &FluidParams,
        opts: HydroOptions,
    ) -> Result<Self, HydroError> {
        Ok(Self {
            comm,
            slab: slab.clone(),
            fluid: *fluid,
            solver: HydroSolver::new(slab, fluid, opts)?,
            inertia: None,
            last: None,
            cost: SolveCost::default(),
        })
    }

    /// Whether the fluid carries momentum (Navier–Stokes mode).
    pub fn is_inertial(&self) -> bool {
        self.inertia.is_some()
    }

    /// Switches to Navier–Stokes mode with Courant bound `cfl`: the flow starts from the last
    /// solution (the steady Stokes flow at `time`), or from the first evaluation when there
    /// is none yet. Nothing changes when already inertial.
    pub fn start_inertia(&mut self, time: f64, cfl: f64) {
        if self.inertia.is_some() {
            return;
        }
        let mut flow = InertialFlow::new(&self.slab, &self.fluid);
        if let Some(last) = &self.last {
            flow.seed(time, &last.u, &last.v);
        }
        self.inertia = Some((flow, cfl));
    }

    /// Evaluation at `time`: steady Stokes, or one Navier–Stokes step from the committed flow.
    fn evaluate(
        &mut self,
        time: f64,
        particles: &[Particle],
        loads: &[(Vec2, f64)],
    ) -> Result<&RigidSolution, String> {
        let sol = match &mut self.inertia {
            Some((flow, _)) => flow.solve(self.comm, &mut self.solver, time, particles, loads),
            None => self.solver.solve(self.comm, particles, loads),
        }
        .map_err(|e| e.to_string())?;
        self.keep(sol)
    }

    /// Solves for the velocities driven by `loads` and keeps the solution.
    pub fn solve(
        &mut self,
        particles: &[Particle],
        loads: &[(Vec2, f64)],
    ) -> Result<&RigidSolution, String> {
        let sol = self
            .solver
            .solve(self.comm, particles, loads)
            .map_err(|e| e.to_string())?;
        self.keep(sol)
    }

    /// Keeps a converged solution (and counts its cost); a solve that did not converge is an
    /// error.
    fn keep(&mut self, sol: RigidSolution) -> Result<&RigidSolution, String> {
        self.cost.seconds += sol.wall_time;
        self.cost.solves += 1;
        self.cost.iterations += sol.iterations;
        self.cost.inner_iterations += sol.stokes_iterations;
        if !sol.converged {
            return Err(format!(
                "the rigid-body constraint solve did not converge: relative residual {:e} after {} iterations",
                sol.residual, sol.iterations
            ));
        }
        Ok(self.last.insert(sol))
    }
}

impl MobilitySolver for FluidMobility<'_> {
    fn velocities(
        &mut self,
        time: f64,
        particles: &[Particle],
        loads: &[(Vec2, f64)],
    ) -> Result<Vec<(Vec2, f64)>, String> {
        let sol = self.evaluate(time, particles, loads)?;
        Ok(sol
            .velocities
            .iter()
            .copied()
            .zip(sol.angular_velocities.iter().copied())
            .collect())
    }

    fn settle(&mut self, time: f64) {
        if let Some((flow, _)) = &mut self.inertia {
            flow.commit(time);
        }
    }

    fn step_limit(&self) -> f64 {
        self.inertia.as_ref().map_or(f64::INFINITY, |(flow, cfl)| {
            flow.stable_step(self.comm, *cfl)
        })
    }

    fn save(&self) -> Vec<SavedArray> {
        let mut out = vec![("warm".into(), self.solver.warm_start().to_vec())];
        if let Some((flow, _)) = &self.inertia {
            out.extend(
                flow.save(self.comm)
                    .into_iter()
                    .map(|(n, a)| (format!("flow.{n}"), a)),
            );
        }
        out
    }

    /// Restores the warm start and, when the checkpoint holds one, the Navier–Stokes flow
    /// (which switches an `auto` run that had become inertial back to Navier–Stokes; the
    /// Courant bound is the one set by [`FluidMobility::start_inertia`], else 0.5).
    fn restore(&mut self, arrays: &[SavedArray]) -> Result<(), String> {
        let warm = arrays
            .iter()
            .find(|(n, _)| n == "warm")
            .map(|(_, a)| a.clone())
            .unwrap_or_default();
        self.solver.set_warm_start(warm);
        let flow: Vec<SavedArray> = arrays
            .iter()
            .filter_map(|(n, a)| n.strip_prefix("flow.").map(|s| (s.to_string(), a.clone())))
            .collect();
        if !flow.is_empty() {
            let cfl = self.inertia.as_ref().map_or(DEFAULT_CFL, |(_, c)| *c);
            let mut state = InertialFlow::new(&self.slab, &self.fluid);
            let like = self.solver.zeros();
            state.restore(&flow, (&like.u, &like.v))?;
            self.inertia = Some((state, cfl));
        }
        Ok(())
    }
}

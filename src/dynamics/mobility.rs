//! The rigid-body flow solver as the time stepper's [`MobilitySolver`]: one warm-started
//! constraint solve per evaluation, steady Stokes or (Navier–Stokes mode, [`InertialFlow`])
//! one unsteady step from the committed flow; the stepper's accepted evaluations are
//! committed, and its next step is capped by the advective CFL bound of the committed flow.
//! A solve that does not converge stops the run (its residual and iteration count are in the
//! message). The last solution is kept for the field outputs.
//!
//! Which of the two a run uses is decided in one place, [`FluidChoice::decide`], from the
//! scene's `[fluid] model` and the particle Reynolds number of the first evaluation (steady
//! Stokes in every mode); [`FluidMobility::choose`] applies it, and a restart takes the mode
//! of its checkpoint.

use super::coupled::{MobilitySolver, SavedArray};
use super::electric_forces::SolveCost;
use super::error::SolverError;
use crate::geometry::Vec2;
use crate::grid::SlabGrid;
use crate::io::checkpoint::{PointValues, Saved, Scope};
use crate::physics::hydrodynamics::inertial::InertialFlow;
use crate::physics::hydrodynamics::{HydroError, HydroOptions, HydroSolver, RigidSolution};
use crate::physics::{FluidModel, FluidParams, Particle};
use decomposition::Comm;

/// Particle Reynolds number above which `model = "auto"` runs Navier–Stokes (DESIGN §1).
pub const STOKES_LIMIT: f64 = 1e-2;

/// The fluid model a run uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FluidChoice {
    Stokes,
    NavierStokes,
}

impl FluidChoice {
    /// The choice for the scene's `model` given the particle Reynolds number `re` of the
    /// first (steady Stokes) evaluation, and the log line that says so.
    pub fn decide(model: FluidModel, re: f64) -> (Self, String) {
        match model {
            FluidModel::Stokes => (
                Self::Stokes,
                format!("fluid model: Stokes (particle Reynolds number {re:.1e})"),
            ),
            FluidModel::NavierStokes => (
                Self::NavierStokes,
                format!("fluid model: Navier–Stokes (particle Reynolds number {re:.1e})"),
            ),
            FluidModel::Auto if re < STOKES_LIMIT => (
                Self::Stokes,
                format!(
                    "fluid model: Stokes (auto: particle Reynolds number {re:.1e} < {STOKES_LIMIT:e})"
                ),
            ),
            FluidModel::Auto => (
                Self::NavierStokes,
                format!(
                    "fluid model: Navier–Stokes (auto: particle Reynolds number {re:.2e} ≥ {STOKES_LIMIT:e})"
                ),
            ),
        }
    }
}

pub struct FluidMobility<'c> {
    comm: &'c Comm,
    slab: SlabGrid,
    fluid: FluidParams,
    solver: HydroSolver,
    /// Advective Courant bound `max|u| Δt/h` of Navier–Stokes mode.
    cfl: f64,
    /// The Navier–Stokes flow; `None` in Stokes mode.
    inertia: Option<InertialFlow>,
    /// The most recent solution (u, v, p, iterations).
    pub last: Option<RigidSolution>,
    /// Cost of every solve so far: constraint iterations, inner Stokes iterations.
    pub cost: SolveCost,
}

impl<'c> FluidMobility<'c> {
    /// Steady Stokes mode until [`FluidMobility::choose`] or a restore says otherwise; `cfl`
    /// bounds the steps of Navier–Stokes mode.
    pub fn new(
        comm: &'c Comm,
        slab: &SlabGrid,
        fluid: &FluidParams,
        opts: HydroOptions,
        cfl: f64,
    ) -> Result<Self, HydroError> {
        Ok(Self {
            comm,
            slab: slab.clone(),
            fluid: *fluid,
            solver: HydroSolver::new(slab, fluid, opts)?,
            cfl,
            inertia: None,
            last: None,
            cost: SolveCost::default(),
        })
    }

    /// Whether the fluid carries momentum (Navier–Stokes mode).
    pub fn is_inertial(&self) -> bool {
        self.inertia.is_some()
    }

    /// Applies [`FluidChoice::decide`] for `model` at the particle Reynolds number `re` of the
    /// evaluation just made at `time`; returns the log line. Navier–Stokes mode starts from
    /// that evaluation's (steady Stokes) flow.
    pub fn choose(&mut self, model: FluidModel, re: f64, time: f64) -> String {
        let (choice, line) = FluidChoice::decide(model, re);
        if choice == FluidChoice::NavierStokes && self.inertia.is_none() {
            let mut flow = InertialFlow::new(&self.slab, &self.fluid);
            if let Some(last) = &self.last {
                flow.seed(time, &last.u, &last.v);
            }
            self.inertia = Some(flow);
        }
        line
    }

    /// Evaluation at `time`: steady Stokes, or one Navier–Stokes step from the committed flow.
    fn evaluate(
        &mut self,
        time: f64,
        particles: &[Particle],
        loads: &[(Vec2, f64)],
    ) -> Result<&RigidSolution, SolverError> {
        let sol = match &mut self.inertia {
            Some(flow) => flow.solve(self.comm, &mut self.solver, time, particles, loads),
            None => self.solver.solve(self.comm, particles, loads),
        }?;
        self.keep(sol)
    }

    /// Solves for the velocities driven by `loads` and keeps the solution.
    pub fn solve(
        &mut self,
        particles: &[Particle],
        loads: &[(Vec2, f64)],
    ) -> Result<&RigidSolution, SolverError> {
        let sol = self.solver.solve(self.comm, particles, loads)?;
        self.keep(sol)
    }

    /// Keeps a converged solution (and counts its cost); a solve that did not converge is an
    /// error.
    fn keep(&mut self, sol: RigidSolution) -> Result<&RigidSolution, SolverError> {
        self.cost.seconds += sol.wall_time;
        self.cost.solves += 1;
        self.cost.iterations += sol.iterations;
        self.cost.inner_iterations += sol.stokes_iterations;
        if !sol.converged {
            return Err(SolverError::NotConverged {
                residual: sol.residual,
                iterations: sol.iterations,
            });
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
    ) -> Result<Vec<(Vec2, f64)>, SolverError> {
        let sol = self.evaluate(time, particles, loads)?;
        Ok(sol
            .velocities
            .iter()
            .copied()
            .zip(sol.angular_velocities.iter().copied())
            .collect())
    }

    fn settle(&mut self, time: f64) {
        if let Some(flow) = &mut self.inertia {
            flow.commit(time);
        }
    }

    fn step_limit(&self) -> f64 {
        self.inertia
            .as_ref()
            .map_or(f64::INFINITY, |flow| flow.stable_step(self.comm, self.cfl))
    }

    /// `lambda` (the marker forces of the warm start, 2 per marker, by global marker index),
    /// `rigid` (its 3 rigid-body values per body, in the header) and, in Navier–Stokes mode,
    /// `flow.times` and the BDF2 history `flow.u`, `flow.v` (`flow.previous_u`,
    /// `flow.previous_v`), by slab.
    fn save(&self) -> Vec<SavedArray<'_>> {
        let mut out: Vec<SavedArray> = Vec::new();
        if let Some(warm) = self.solver.warm_start(self.comm) {
            out.push((
                "lambda".into(),
                Saved::Points(PointValues {
                    count: warm.markers,
                    components: 2,
                    runs: warm.runs,
                }),
            ));
            out.push(("rigid".into(), Saved::Replicated(warm.bodies)));
        }
        if let Some(flow) = &self.inertia {
            let history = flow.history();
            out.push((
                "flow.times".into(),
                Saved::Replicated(history.iter().map(|h| h.0).collect()),
            ));
            for ((_, u, v), prefix) in history.iter().zip(["", "previous_"]) {
                out.push((format!("flow.{prefix}u"), Saved::Grid(u)));
                out.push((format!("flow.{prefix}v"), Saved::Grid(v)));
            }
        }
        out
    }

    /// Restores the warm start and, when the checkpoint holds one, the Navier–Stokes flow
    /// (which puts a run that was in Navier–Stokes mode back in it).
    fn restore(&mut self, saved: &Scope) -> Result<(), SolverError> {
        match (saved.points("lambda"), saved.replicated("rigid")) {
            (Some((2, markers)), Some(bodies)) => self.solver.set_warm_start(markers, bodies),
            (None, None) => self.solver.set_warm_start(&[], &[]),
            _ => {
                return Err(SolverError::WarmState(
                    "checkpoint holds an incomplete rigid-body warm start".into(),
                ))
            }
        }
        let flow = saved.scope("flow.");
        let Some(times) = flow.replicated("times") else {
            return if flow.is_empty() {
                Ok(())
            } else {
                Err(SolverError::WarmState(
                    "checkpoint holds Navier–Stokes fields without their times".into(),
                ))
            };
        };
        let like = self.solver.zeros();
        let mut history = Vec::new();
        for (&t, prefix) in times.iter().zip(["", "previous_"]) {
            let field = |c: &str, like: &decomposition::Field| {
                let name = format!("{prefix}{c}");
                flow.grid(&name)
                    .ok_or_else(|| {
                        SolverError::WarmState(format!(
                            "checkpoint lacks the Navier–Stokes state `mobility.flow.{name}`"
                        ))
                    })?
                    .to_field(&format!("mobility.flow.{name}"), like.layout().clone())
                    .map_err(SolverError::WarmState)
            };
            history.push((t, field("u", &like.u)?, field("v", &like.v)?));
        }
        if times.len() > 2 {
            return Err(SolverError::WarmState(format!(
                "checkpoint's Navier–Stokes history holds {} times, at most 2",
                times.len()
            )));
        }
        let mut state = InertialFlow::new(&self.slab, &self.fluid);
        state.restore(history)?;
        self.inertia = Some(state);
        Ok(())
    }
}

//! The coupled particle problem seen by the time stepper: electric forces → loads →
//! rigid velocities, behind two small traits so that each solver stays in its own layer.
//!
//! ```text
//!   state (c_k, α_k) ──> ForceSolver (IIM + Maxwell stress) ──> F_k^DEP, τ_k^DEP
//!                    ──> + repulsion + external loads ────────> F_k, τ_k
//!                    ──> MobilitySolver (Stokes + rigid IB) ──> U_k, Ω_k
//! ```
//!
//! The force reported with each evaluation (and in `trajectories.csv`) is the total
//! non-hydrodynamic load `F_k` that the fluid's drag balances.

use super::error::{ModelError, SolverError};
use super::stepper::{BodyState, Evaluation, RateModel};
use crate::geometry::Vec2;
use crate::io::checkpoint::{SaveSet, Saved, Scope};
use crate::physics::repulsion::Repulsion;
use crate::physics::Particle;

/// A named array of solver state that a checkpoint must keep (warm starts): this rank's
/// part of it (checkpoints are written and read by slab).
pub type SavedArray<'a> = (String, Saved<'a>);

/// DEP force and torque on every particle.
pub trait ForceSolver {
    fn forces(&mut self, particles: &[Particle]) -> Result<Vec<(Vec2, f64)>, SolverError>;
    /// State that changes the next solve's bits (warm starts), this rank's part.
    fn save(&self) -> Vec<SavedArray<'_>> {
        Vec::new()
    }
    /// Restores what [`ForceSolver::save`] saved (its names, this rank's part). Collective.
    fn restore(&mut self, _saved: &Scope) -> Result<(), SolverError> {
        Ok(())
    }
}

/// Rigid velocities driven by given loads at a given time.
pub trait MobilitySolver {
    fn velocities(
        &mut self,
        time: f64,
        particles: &[Particle],
        loads: &[(Vec2, f64)],
    ) -> Result<Vec<(Vec2, f64)>, SolverError>;
    /// The evaluation just made at `time` is of an accepted state: later ones are trials
    /// from it (a solver with memory, such as the Navier–Stokes flow, commits it).
    fn settle(&mut self, _time: f64) {}
    /// Largest next step this solver allows (the CFL bound of an explicit advection), s.
    fn step_limit(&self) -> f64 {
        f64::INFINITY
    }
    fn save(&self) -> Vec<SavedArray<'_>> {
        Vec::new()
    }
    fn restore(&mut self, _saved: &Scope) -> Result<(), SolverError> {
        Ok(())
    }
}

/// Prefixes of the force and mobility solvers' arrays in a checkpoint.
const FORCE: &str = "force.";
const MOBILITY: &str = "mobility.";

pub struct CoupledModel<F, M> {
    pub particles: Vec<Particle>,
    pub forces: F,
    pub mobility: M,
    pub repulsion: Option<Repulsion>,
    pub width: f64,
    pub height: f64,
    /// Number of coupled evaluations so far.
    pub evaluations: usize,
}

impl<F: ForceSolver, M: MobilitySolver> CoupledModel<F, M> {
    pub fn new(
        particles: Vec<Particle>,
        forces: F,
        mobility: M,
        repulsion: Option<Repulsion>,
        width: f64,
        height: f64,
    ) -> Self {
        Self {
            particles,
            forces,
            mobility,
            repulsion,
            width,
            height,
            evaluations: 0,
        }
    }

    pub fn states(&self) -> Vec<BodyState> {
        self.particles
            .iter()
            .map(|p| BodyState {
                center: p.body.pose.center,
                angle: p.body.pose.angle,
            })
            .collect()
    }

    /// Puts the particles at `states`.
    pub fn place(&mut self, states: &[BodyState]) {
        for (p, s) in self.particles.iter_mut().zip(states) {
            p.body.pose.center = s.center;
            p.body.pose.angle = s.angle;
        }
    }

    /// Both solvers' warm-start state, named `force.…` and `mobility.…`, this rank's part.
    pub fn save<'a>(&'a self, set: &mut SaveSet<'a>) {
        set.extend_prefixed(FORCE, self.forces.save());
        set.extend_prefixed(MOBILITY, self.mobility.save());
    }

    /// Restores a checkpoint: the particles at `states`, each solver from its arrays of
    /// `saved` (as [`CoupledModel::save`] named them). Collective.
    pub fn restore(&mut self, states: &[BodyState], saved: &Scope) -> Result<(), SolverError> {
        self.forces.restore(&saved.scope(FORCE))?;
        self.mobility.restore(&saved.scope(MOBILITY))?;
        self.place(states);
        Ok(())
    }
}

impl<F: ForceSolver, M: MobilitySolver> RateModel for CoupledModel<F, M> {
    type Error = ModelError;

    fn evaluate(&mut self, time: f64, states: &[BodyState]) -> Result<Vec<Evaluation>, ModelError> {
        self.place(states);
        let dep = self
            .forces
            .forces(&self.particles)
            .map_err(|source| ModelError::Forces { time, source })?;
        let rep = match &self.repulsion {
            Some(r) => r.loads(&self.particles, self.width, self.height),
            None => vec![([0.0; 2], 0.0); self.particles.len()],
        };
        let loads: Vec<(Vec2, f64)> = self
            .particles
            .iter()
            .zip(dep.iter().zip(&rep))
            .map(|(p, ((fd, td), (fr, tr)))| {
                (
                    [
                        fd[0] + fr[0] + p.external_force[0],
                        fd[1] + fr[1] + p.external_force[1],
                    ],
                    td + tr + p.external_torque,
                )
            })
            .collect();
        for (k, (f, t)) in loads.iter().enumerate() {
            if !(f[0].is_finite() && f[1].is_finite() && t.is_finite()) {
                return Err(ModelError::NonFiniteLoad { time, particle: k });
            }
        }
        let vel = self
            .mobility
            .velocities(time, &self.particles, &loads)
            .map_err(|source| ModelError::Mobility { time, source })?;
        self.evaluations += 1;
        vel.iter()
            .zip(&loads)
            .enumerate()
            .map(|(k, ((u, w), (f, t)))| {
                if u[0].is_finite() && u[1].is_finite() && w.is_finite() {
                    Ok(Evaluation {
                        velocity: *u,
                        angular_velocity: *w,
                        force: *f,
                        torque: *t,
                    })
                } else {
                    Err(ModelError::NonFiniteVelocity { time, particle: k })
                }
            })
            .collect()
    }

    fn lever(&self, k: usize) -> Option<f64> {
        let s = &self.particles[k].body.shape;
        (!s.is_rotation_invariant()).then(|| s.bounding_radius())
    }

    fn settle(&mut self, time: f64) {
        self.mobility.settle(time);
    }

    fn step_limit(&self) -> f64 {
        self.mobility.step_limit()
    }
}

//! Errors of the dynamics: of the solvers behind the coupled model ([`SolverError`]), of one
//! coupled evaluation ([`ModelError`], with its time) and of a run ([`RunError`]). Each message
//! names the time, the particle or the file at fault.

use crate::io::checkpoint::CheckpointError;
use crate::physics::electrostatics::ElectricError;
use crate::physics::hydrodynamics::HydroError;
use std::path::PathBuf;

/// A [`super::coupled::ForceSolver`] or [`super::coupled::MobilitySolver`] failed.
#[derive(Debug, thiserror::Error)]
pub enum SolverError {
    #[error(transparent)]
    Electric(#[from] ElectricError),
    #[error(transparent)]
    Hydro(#[from] HydroError),
    #[error("the rigid-body constraint solve did not converge: relative residual {residual:e} after {iterations} iterations")]
    NotConverged { residual: f64, iterations: usize },
    /// A checkpoint's solver state that does not fit the solver.
    #[error("{0}")]
    WarmState(String),
    /// Any other solver (a test's stand-in, say).
    #[error("{0}")]
    Other(String),
}

/// One coupled evaluation failed at `time`.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    #[error("t = {time:e} s: {source}")]
    Forces { time: f64, source: SolverError },
    #[error("t = {time:e} s: non-finite force or torque on particle {particle}")]
    NonFiniteLoad { time: f64, particle: usize },
    #[error("t = {time:e} s: hydrodynamics: {source}")]
    Mobility { time: f64, source: SolverError },
    #[error("t = {time:e} s: non-finite velocity of particle {particle}")]
    NonFiniteVelocity { time: f64, particle: usize },
}

/// A run ([`super::time_loop::march`]) failed.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error("t = {time:e} s: the step's error estimate is not finite (velocities blew up)")]
    NonFinite { time: f64 },
    #[error("t = {time:e} s: the time step fell to {dt:e} s, below the minimum; the particle motion is too stiff for [time] settings")]
    StepTooSmall { time: f64, dt: f64 },
    /// A checkpoint that does not fit the scene or the run.
    #[error("{0}")]
    Restart(String),
    /// A checkpoint's solver state that the solvers refuse.
    #[error(transparent)]
    Restore(#[from] SolverError),
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    #[error("{}: {source}", path.display())]
    File {
        path: PathBuf,
        source: std::io::Error,
    },
    /// `trajectories.csv` of a restarted run that cannot be read back.
    #[error("{0}")]
    History(String),
    /// The outputs written at an output time (HDF5, PNG) failed.
    #[error(transparent)]
    Output(Box<dyn std::error::Error + Send + Sync>),
    /// Rank 0's file I/O failed; its own message says why.
    #[error("rank 0 could not write the run's files (its message says why)")]
    OtherRank,
}

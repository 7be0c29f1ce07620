//! The run loop: step the coupled model to the end time, write the trajectory rows at the
//! output times, call the field writers, checkpoint, and restart from a checkpoint.
//!
//! Output times are `k · every` (never accumulated, so they do not drift) and the end time.
//! When the outputs hold fields (`RunConfig::land_on_outputs`), steps are shortened to land
//! on every output time, so that each snapshot is an evaluation of the coupled problem there;
//! otherwise the steps are free and the rows at output times inside a step come from the
//! dense output ([`hermite`]). Steps always land on the end time. A checkpoint is written at
//! the end of the first step at or after each time `j · checkpoint_every` (and at the end),
//! so checkpoints do not change the steps. It keeps the particle states, the stepper's state
//! ([`Stepper::state`]: the evaluation at the checkpoint time and the history the next steps
//! use) and the solvers' warm-start state, so the restarted run repeats the uninterrupted one
//! bit for bit.

use super::coupled::{CoupledModel, ForceSolver, MobilitySolver, SavedArray};
use super::error::{ModelError, RunError};
use super::stepper::{hermite, BodyState, Evaluation, StepError, Stepper};
use crate::io::checkpoint::{fingerprint, Checkpoint, Header};
use crate::io::trajectory;
use decomposition::Comm;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

#[derive(Debug, Clone)]
pub struct RunConfig {
    pub end: f64,
    pub output_every: f64,
    pub checkpoint_every: Option<f64>,
    pub dir: PathBuf,
    pub scene_text: String,
    /// Steps end on every output time (the outputs write fields of an evaluation there);
    /// otherwise the rows at output times are interpolated.
    pub land_on_outputs: bool,
    /// Set (by a signal handler) to stop: the run checkpoints after the step in progress and
    /// returns with [`RunSummary::stopped_at`]. Every rank checks it after every step.
    pub stop: Option<Arc<AtomicBool>>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    pub steps: u64,
    pub rejected: usize,
    pub evaluations: usize,
    pub time: f64,
    /// States and evaluations at each output time (on restart, the earlier ones are read back
    /// from `trajectories.csv`).
    pub history: Vec<(f64, Vec<BodyState>, Vec<Evaluation>)>,
    /// Time at which a stop request ended the run early, after writing a checkpoint there.
    pub stopped_at: Option<f64>,
    /// Checkpoint time a restarted run resumed from: `rejected` and `evaluations` count from
    /// there, `steps` and `history` cover the whole run.
    pub resumed_from: Option<f64>,
}

fn flatten_states(s: &[BodyState]) -> Vec<f64> {
    s.iter()
        .flat_map(|b| [b.center[0], b.center[1], b.angle])
        .collect()
}

fn unflatten_states(states: &[f64]) -> Vec<BodyState> {
    states
        .chunks_exact(3)
        .map(|c| BodyState {
            center: [c[0], c[1]],
            angle: c[2],
        })
        .collect()
}

/// What the ranks other than 0 report when rank 0's file I/O failed ([`Comm::agree`]).
fn rank0_failed() -> RunError {
    RunError::OtherRank
}

impl From<StepError<ModelError>> for RunError {
    fn from(e: StepError<ModelError>) -> Self {
        match e {
            StepError::Model(m) => Self::Model(m),
            StepError::NonFinite { time } => Self::NonFinite { time },
            StepError::StepTooSmall { time, dt } => Self::StepTooSmall { time, dt },
        }
    }
}

/// Checks a checkpoint's contents against the scene before anything is restored.
fn check_restart(ck: &Checkpoint, particles: usize, cfg: &RunConfig) -> Result<(), RunError> {
    check_restart_text(ck, particles, cfg).map_err(RunError::Restart)
}

fn check_restart_text(ck: &Checkpoint, particles: usize, cfg: &RunConfig) -> Result<(), String> {
    let h = &ck.header;
    let len = |n: &str| ck.array(n).map(<[f64]>::len);
    if len("states") != Some(3 * particles) || len("current") != Some(6 * particles) {
        return Err(format!(
            "checkpoint holds {:?} state and {:?} evaluation values; the scene's {particles} particles need {} and {}",
            len("states"),
            len("current"),
            3 * particles,
            6 * particles
        ));
    }
    let finite = ["states", "current"]
        .iter()
        .all(|n| ck.array(n).unwrap().iter().all(|v| v.is_finite()));
    if !(finite && h.time.is_finite() && h.next_dt.is_finite() && h.next_dt > 0.0) {
        return Err(
            "checkpoint holds non-finite or non-positive values (time, step size or states)".into(),
        );
    }
    if h.time >= cfg.end {
        return Err(format!(
            "the run is already complete: the checkpoint is at t = {} s, the scene ends at {} s",
            h.time, cfg.end
        ));
    }
    // A scheduled checkpoint follows its output (next output later); one written on a stop
    // request may sit on an output time not yet written (next output at its time).
    if (h.next_output as f64 * cfg.output_every).min(cfg.end) < h.time {
        return Err("checkpoint's next output time is before its time".into());
    }
    Ok(())
}

/// Where the run stands: time, step count, next output and checkpoint indices.
#[derive(Debug, Clone, Copy)]
struct Position {
    t: f64,
    step: u64,
    k_out: u64,
    k_ck: u64,
}

/// Writes a checkpoint at `at.t` (collective: saving may gather distributed solver state;
/// rank 0 writes). The evaluation at `at.t` is computed first if it is not cached, exactly as
/// the next step would, so a restart repeats the run bit for bit.
fn write_checkpoint<F: ForceSolver, M: MobilitySolver>(
    comm: &Comm,
    model: &mut CoupledModel<F, M>,
    stepper: &mut Stepper,
    states: &[BodyState],
    cfg: &RunConfig,
    scene: &str,
    at: Position,
) -> Result<(), RunError> {
    stepper.current(model, at.t, states)?;
    let solver_state = model.save();
    let written = if comm.is_root() {
        let mut arrays: Vec<SavedArray> = vec![("states".into(), flatten_states(states))];
        arrays.extend(stepper.state());
        arrays.extend(solver_state);
        let header = Header {
            time: at.t,
            step: at.step,
            next_dt: stepper.next_step(),
            next_output: at.k_out,
            next_checkpoint: at.k_ck,
            scene: scene.to_string(),
            arrays: arrays.iter().map(|(n, a)| (n.clone(), a.len())).collect(),
        };
        Checkpoint {
            header,
            arrays: arrays.into_iter().map(|(_, a)| a).collect(),
        }
        .write(&cfg.dir)
        .map(|_| ())
        .map_err(RunError::from)
    } else {
        Ok(())
    };
    comm.agree(written, rank0_failed)
}

/// The outputs before a restart, read back from `trajectories.csv` by rank 0 and shared, so
/// that the summary and plots of a resumed run cover the whole run.
fn past_outputs(
    comm: &Comm,
    traj: &std::path::Path,
    particles: usize,
) -> Result<Vec<trajectory::Output>, RunError> {
    let local = if comm.is_root() && traj.exists() {
        std::fs::read_to_string(traj).map_err(|source| RunError::File {
            path: traj.to_path_buf(),
            source,
        })
    } else {
        Ok(String::new())
    };
    let text = comm.agree(local, rank0_failed)?;
    let text = comm.broadcast_bytes(0, text.as_bytes());
    if text.is_empty() {
        return Ok(Vec::new());
    }
    let past = trajectory::parse(&String::from_utf8_lossy(&text)).map_err(|e| {
        RunError::History(format!(
            "{} (rebuilding the run's history): {e}",
            traj.display()
        ))
    })?;
    match past.first() {
        Some((_, s, _)) if s.len() != particles => Err(RunError::History(format!(
            "{}: rows for {} particles, the scene has {particles}",
            traj.display(),
            s.len()
        ))),
        _ => Ok(past),
    }
}

/// Runs to `cfg.end`, from the start or from `restart`. Collective: every rank calls it;
/// rank 0 writes `trajectories.csv` and the checkpoints, `on_output` writes fields at each
/// output time (collectively). Unless `cfg.land_on_outputs`, the states and rates it is given
/// at an output time inside a step are interpolated, and the model's fields are those of the
/// step's end: only a run that writes no fields should step freely.
pub fn march<F: ForceSolver, M: MobilitySolver>(
    comm: &Comm,
    model: &mut CoupledModel<F, M>,
    stepper: &mut Stepper,
    cfg: &RunConfig,
    restart: Option<&Checkpoint>,
    mut on_output: impl FnMut(
        f64,
        &[BodyState],
        &[Evaluation],
        &CoupledModel<F, M>,
    ) -> Result<(), Box<dyn std::error::Error + Send + Sync>>,
    mut progress: impl FnMut(f64),
) -> Result<RunSummary, RunError> {
    let traj = cfg.dir.join("trajectories.csv");
    let scene = fingerprint(&cfg.scene_text);
    let io = |source: std::io::Error| RunError::File {
        path: traj.clone(),
        source,
    };
    let mut states = model.states();
    let (mut t, mut step, mut k_out, mut k_ck);
    let mut summary = RunSummary {
        steps: 0,
        rejected: 0,
        evaluations: 0,
        time: 0.0,
        history: Vec::new(),
        stopped_at: None,
        resumed_from: restart.map(|ck| ck.header.time),
    };
    match restart {
        Some(ck) => {
            let h = &ck.header;
            check_restart(ck, model.particles.len(), cfg)?;
            states = unflatten_states(ck.array("states").unwrap());
            let saved: Vec<SavedArray> = h
                .arrays
                .iter()
                .zip(&ck.arrays)
                .map(|((n, _), a)| (n.clone(), a.clone()))
                .collect();
            model.restore(&states, &saved)?;
            stepper.restore(&saved).map_err(RunError::Restart)?;
            (t, step, k_out, k_ck) = (h.time, h.step, h.next_output, h.next_checkpoint);
            let cut = if comm.is_root() {
                trajectory::truncate_after(&traj, t).map_err(io)
            } else {
                Ok(())
            };
            comm.agree(cut, rank0_failed)?;
            summary.history = past_outputs(comm, &traj, model.particles.len())?;
        }
        None => {
            (t, step, k_out, k_ck) = (0.0, 0, 0, 1);
            let clear = if comm.is_root() && traj.exists() {
                std::fs::remove_file(&traj).map_err(io)
            } else {
                Ok(())
            };
            comm.agree(clear, rank0_failed)?;
        }
    }
    let output_time = |k: u64| (k as f64 * cfg.output_every).min(cfg.end);
    let checkpoint_time = |k: u64, every: f64| (k as f64 * every).min(cfg.end);
    // The rows of one output time, the field writers, the history.
    let mut output = |t: f64,
                      states: &[BodyState],
                      evals: Vec<Evaluation>,
                      model: &CoupledModel<F, M>,
                      summary: &mut RunSummary|
     -> Result<(), RunError> {
        let rows = if comm.is_root() {
            trajectory::append(&traj, &trajectory::rows(t, states, &evals)).map_err(io)
        } else {
            Ok(())
        };
        comm.agree(rows, rank0_failed)?;
        on_output(t, states, &evals, model).map_err(RunError::Output)?;
        summary.history.push((t, states.to_vec(), evals));
        Ok(())
    };
    loop {
        if t == output_time(k_out) {
            let evals = stepper.current(model, t, &states)?.to_vec();
            output(t, &states, evals, model, &mut summary)?;
            k_out += 1;
        }
        if let Some(every) = cfg.checkpoint_every {
            if t >= checkpoint_time(k_ck, every) && t > 0.0 {
                // The next scheduled time after this one (a long step may pass several).
                while checkpoint_time(k_ck, every) <= t && checkpoint_time(k_ck, every) < cfg.end {
                    k_ck += 1;
                }
                if t >= cfg.end {
                    k_ck += 1;
                }
                let at = Position {
                    t,
                    step,
                    k_out,
                    k_ck,
                };
                write_checkpoint(comm, model, stepper, &states, cfg, &scene, at)?;
            }
        }
        if t >= cfg.end {
            break;
        }
        let target = if cfg.land_on_outputs {
            output_time(k_out)
        } else {
            cfg.end
        };
        let (t0, y0) = (t, states.clone());
        let f0 = stepper.current(model, t, &states)?.to_vec();
        let s = stepper.step(model, t, &mut states, target - t)?;
        t = if s.dt == target - t { target } else { t + s.dt };
        step += 1;
        summary.rejected += s.rejected;
        // Output times inside the step: its dense output (the rates at t are the step's own).
        if output_time(k_out) < t {
            let f1 = stepper.current(model, t, &states)?.to_vec();
            while output_time(k_out) < t {
                let t_out = output_time(k_out);
                let (y, e) = hermite::interpolate((t0, &y0, &f0), (t, &states, &f1), t_out);
                output(t_out, &y, e, model, &mut summary)?;
                k_out += 1;
            }
        }
        progress(t);
        let asked = cfg.stop.as_ref().is_some_and(|f| f.load(Ordering::Relaxed));
        if t < cfg.end && comm.any(asked) {
            let at = Position {
                t,
                step,
                k_out,
                k_ck,
            };
            write_checkpoint(comm, model, stepper, &states, cfg, &scene, at)?;
            summary.stopped_at = Some(t);
            break;
        }
    }
    summary.steps = step;
    summary.time = t;
    summary.evaluations = model.evaluations;
    Ok(summary)
}

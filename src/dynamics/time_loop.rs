//! The run loop: step the coupled model to the end time, write the trajectory rows at the
//! output times, call the field writers, checkpoint, and restart from a checkpoint.
//!
//! Output times are `k · every` (never accumulated, so they do not drift) and the end time.
//! When the outputs hold fields (`RunConfig::land_on_outputs`), steps are shortened to land
//! on every output time, so that each snapshot is an evaluation of the coupled problem there;
//! otherwise the steps are free and the rows at output times inside a step come from the
//! dense output ([`hermite`]). Steps always land on the end time. A checkpoint is written at
//! the end of the first step at or after each time `j · checkpoint_every` (and at the end),
//! so checkpoints do not change the steps. It keeps the particle states (`bodies.state`), the
//! stepper's state ([`Stepper::state`]: the evaluation at the checkpoint time and the history
//! the next steps use, as named replicated arrays) and the solvers' warm-start state, so the
//! restarted run repeats the uninterrupted one bit for bit.
//!
//! A restart may change the end time and the output schedule ([`Schedule`]): with the
//! checkpoint's own schedule the indices carry on as stored; with another, the next output
//! is the first of the new schedule after the checkpoint's time (at it, when the output at
//! that time was not yet written), and the next checkpoint the first after it.
//!
//! A stop request (SIGTERM) is looked at once per step, after that time's outputs and
//! checkpoint: a signal that arrives while the outputs are written stops the run as soon as
//! they are done, without another step.

use super::coupled::{CoupledModel, ForceSolver, MobilitySolver};
use super::error::{ModelError, RunError};
use super::stepper::{hermite, BodyState, Evaluation, StepError, Stepper};
use crate::io::checkpoint::{self, Checkpoint, SaveSet, Saved, Schedule, Stamp};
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
    /// Set (by a signal handler) to stop: the run checkpoints after the step in progress (or
    /// the outputs being written) and returns with [`RunSummary::stopped_at`]. Every rank
    /// checks it once per step.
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

/// Names of the time loop's own arrays in a checkpoint.
const STATES: &str = "bodies.state";

/// Checks a checkpoint's contents against the scene and the run before anything is restored
/// (the values themselves were verified when it was read: checksums, finiteness).
pub fn check_restart(ck: &Checkpoint, particles: usize, end: f64) -> Result<(), String> {
    let h = &ck.header;
    let states = h.replicated(STATES).map(<[f64]>::len);
    if states != Some(3 * particles) {
        return Err(format!(
            "checkpoint holds {states:?} state values; the scene's {particles} particles need {}",
            3 * particles
        ));
    }
    if h.time >= end {
        return Err(format!(
            "the run is already complete: the checkpoint is at t = {} s, the scene ends at {end} s",
            h.time
        ));
    }
    let s = &h.schedule;
    // A scheduled checkpoint follows its output (next output later); one written on a stop
    // request before its output may sit on an output time not yet written (next output at
    // its time).
    if (s.next_output as f64 * s.output_every).min(s.end) < h.time {
        return Err("checkpoint's next output time is before its time".into());
    }
    Ok(())
}

/// Smallest `k` with `k · every > t` (`≥ t` when `at` is set).
fn first_index(every: f64, t: f64, at: bool) -> u64 {
    let after = |k: u64| {
        let tk = k as f64 * every;
        if at {
            tk >= t
        } else {
            tk > t
        }
    };
    let mut k = (t / every).floor().max(0.0) as u64;
    while k > 0 && after(k - 1) {
        k -= 1;
    }
    while !after(k) {
        k += 1;
    }
    k
}

/// The next output and checkpoint indices after a restart at `t` from a checkpoint written
/// on schedule `old`, for the run's schedule `cfg`.
fn resumed_indices(old: &Schedule, t: f64, cfg: &RunConfig) -> (u64, u64) {
    let same = old.end == cfg.end
        && old.output_every == cfg.output_every
        && old.checkpoint_every == cfg.checkpoint_every;
    if same {
        return (old.next_output, old.next_checkpoint);
    }
    // Written when the last output before the next one is at `t` (output times are capped
    // at the end, so at the end of a run the next one is at `t` too, and was written).
    let at = |k: u64| (k as f64 * old.output_every).min(old.end);
    let written = old.next_output > 0 && at(old.next_output - 1) == t;
    let unwritten = !written && at(old.next_output) <= t;
    let k_out = first_index(cfg.output_every, t, unwritten);
    let k_ck = cfg
        .checkpoint_every
        .map_or(old.next_checkpoint, |e| first_index(e, t, false));
    (k_out, k_ck)
}

/// Where the run stands: time, step count, next output and checkpoint indices, outputs
/// written.
#[derive(Debug, Clone, Copy)]
struct Position {
    t: f64,
    step: u64,
    k_out: u64,
    outputs: u64,
    k_ck: u64,
}

/// Writes a checkpoint at `at.t`, collectively (every rank writes its part). The evaluation
/// at `at.t` is computed first if it is not cached, exactly as the next step would, so a
/// restart repeats the run bit for bit.
fn write_checkpoint<F: ForceSolver, M: MobilitySolver>(
    comm: &Comm,
    model: &mut CoupledModel<F, M>,
    stepper: &mut Stepper,
    states: &[BodyState],
    cfg: &RunConfig,
    at: Position,
) -> Result<(), RunError> {
    stepper.current(model, at.t, states)?;
    let mut set = SaveSet::new();
    set.push(STATES, Saved::Replicated(flatten_states(states)));
    for (name, values) in stepper.state() {
        set.push(name, Saved::Replicated(values));
    }
    model.save(&mut set);
    let stamp = Stamp {
        time: at.t,
        step: at.step,
        schedule: Schedule {
            end: cfg.end,
            output_every: cfg.output_every,
            checkpoint_every: cfg.checkpoint_every,
            next_output: at.k_out,
            outputs: at.outputs,
            next_checkpoint: at.k_ck,
        },
    };
    checkpoint::write(comm, &cfg.dir, &stamp, &cfg.scene_text, &set)?;
    Ok(())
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
/// rank 0 writes `trajectories.csv`, every rank its part of the checkpoints, `on_output`
/// writes fields at each output time (collectively).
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
    let io = |source: std::io::Error| RunError::File {
        path: traj.clone(),
        source,
    };
    let mut states = model.states();
    let mut pos;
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
            check_restart(ck, model.particles.len(), cfg.end).map_err(RunError::Restart)?;
            states = unflatten_states(h.replicated(STATES).expect("checked"));
            model.restore(&states, &ck.data.scope(""))?;
            // The stepper picks its own arrays by name from the replicated ones.
            let arrays: Vec<(String, Vec<f64>)> = h
                .replicated
                .iter()
                .map(|(n, v)| (n.clone(), v.clone()))
                .collect();
            stepper.restore(&arrays).map_err(RunError::Restart)?;
            let (k_out, k_ck) = resumed_indices(&h.schedule, h.time, cfg);
            pos = Position {
                t: h.time,
                step: h.step,
                k_out,
                outputs: h.schedule.outputs,
                k_ck,
            };
            let cut = if comm.is_root() {
                trajectory::truncate_after(&traj, pos.t).map_err(io)
            } else {
                Ok(())
            };
            comm.agree(cut, rank0_failed)?;
            summary.history = past_outputs(comm, &traj, model.particles.len())?;
        }
        None => {
            pos = Position {
                t: 0.0,
                step: 0,
                k_out: 0,
                outputs: 0,
                k_ck: 1,
            };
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
        let t = pos.t;
        if t == output_time(pos.k_out) {
            let evals = stepper.current(model, t, &states)?.to_vec();
            output(t, &states, evals, model, &mut summary)?;
            pos.k_out += 1;
            pos.outputs += 1;
        }
        let mut saved_here = false;
        if let Some(every) = cfg.checkpoint_every {
            if t >= checkpoint_time(pos.k_ck, every) && t > 0.0 {
                // The next scheduled time after this one (a long step may pass several).
                while checkpoint_time(pos.k_ck, every) <= t
                    && checkpoint_time(pos.k_ck, every) < cfg.end
                {
                    pos.k_ck += 1;
                }
                if t >= cfg.end {
                    pos.k_ck += 1;
                }
                write_checkpoint(comm, model, stepper, &states, cfg, pos)?;
                saved_here = true;
            }
        }
        if t >= cfg.end {
            break;
        }
        // Once per step, after this time's outputs: a request that came while they were
        // written is honoured now, not after another step.
        let asked = cfg.stop.as_ref().is_some_and(|f| f.load(Ordering::Relaxed));
        if comm.any(asked) {
            if !saved_here {
                write_checkpoint(comm, model, stepper, &states, cfg, pos)?;
            }
            summary.stopped_at = Some(t);
            break;
        }
        let target = if cfg.land_on_outputs {
            output_time(pos.k_out)
        } else {
            cfg.end
        };
        let (t0, y0) = (t, states.clone());
        let f0 = stepper.current(model, t, &states)?.to_vec();
        let s = stepper.step(model, t, &mut states, target - t)?;
        pos.t = if s.dt == target - t { target } else { t + s.dt };
        pos.step += 1;
        summary.rejected += s.rejected;
        // Output times inside the step: its dense output (the rates at t are the step's own).
        if output_time(pos.k_out) < pos.t {
            let f1 = stepper.current(model, pos.t, &states)?.to_vec();
            while output_time(pos.k_out) < pos.t {
                let t_out = output_time(pos.k_out);
                let (y, e) = hermite::interpolate((t0, &y0, &f0), (pos.t, &states, &f1), t_out);
                output(t_out, &y, e, model, &mut summary)?;
                pos.k_out += 1;
                pos.outputs += 1;
            }
        }
        progress(pos.t);
    }
    let (t, step) = (pos.t, pos.step);
    summary.steps = step;
    summary.time = t;
    summary.evaluations = model.evaluations;
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config(end: f64, every: f64, checkpoint_every: Option<f64>) -> RunConfig {
        RunConfig {
            end,
            output_every: every,
            checkpoint_every,
            dir: PathBuf::new(),
            scene_text: String::new(),
            land_on_outputs: true,
            stop: None,
        }
    }

    fn schedule(end: f64, every: f64, next_output: u64, next_checkpoint: u64) -> Schedule {
        Schedule {
            end,
            output_every: every,
            checkpoint_every: Some(every),
            next_output,
            outputs: next_output,
            next_checkpoint,
        }
    }

    /// A run that ended at 0.1 s (outputs 0, 0.05, 0.1 written, the next capped at the end)
    /// continued to 0.2 s: the next output is at 0.15 s, the one at 0.1 s is not repeated.
    #[test]
    fn a_longer_run_does_not_repeat_the_output_at_the_old_end() {
        let old = schedule(0.1, 0.05, 3, 3);
        let cfg = config(0.2, 0.05, Some(0.05));
        assert_eq!(resumed_indices(&old, 0.1, &cfg), (3, 3));
        // Another schedule at the same point: the first output after 0.1 s.
        let cfg = config(0.2, 0.025, Some(0.1));
        assert_eq!(resumed_indices(&old, 0.1, &cfg), (5, 2));
    }

    /// A stop between outputs (t = 0.07 s, next output 0.1 s) keeps the next output on the
    /// new schedule after it; one at an output time not yet written writes it.
    #[test]
    fn an_unwritten_output_at_the_checkpoint_is_written() {
        let cfg = config(0.2, 0.025, None);
        assert_eq!(resumed_indices(&schedule(0.1, 0.05, 2, 2), 0.07, &cfg).0, 3);
        assert_eq!(resumed_indices(&schedule(0.1, 0.05, 1, 2), 0.05, &cfg).0, 2);
    }
}

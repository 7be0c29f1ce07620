//! `depsim run [SCENE] [--restart DIR]`: the coupled DEP dynamics in time, with its outputs.
//!
//! Each step: electric solve (warm-started) → Maxwell-stress force and torque → repulsion and
//! external loads → rigid velocities (steady Stokes, or one Navier–Stokes step of the flow)
//! → Heun update of positions and angles, with the
//! adaptive step of [`crate::dynamics::stepper`]. At each output time: a row per particle in
//! `trajectories.csv`, and, as `[output]` asks, an HDF5 snapshot (φ, |E|, u, v, p, particles,
//! markers with tractions; `fields.xmf` for ParaView) and a PNG of |E| with the particles.
//! Checkpoints every `checkpoint_every`; at the end a summary, a pair-angle plot and a
//! trajectory plot. The scene text is written next to the outputs as `scene.toml` (and kept
//! in every checkpoint), so that `depsim run --restart DIR` alone continues DIR's run.

use super::restart::Restart;
use super::{coupled_model, draw_field, reynolds_number, slab_grid, Error};
use crate::app::log::Log;
use crate::app::phases::PhaseClock;
use crate::app::summary;
use crate::app::watchdog::Watchdog;
use crate::dynamics::coupled::CoupledModel;
use crate::dynamics::electric_forces::ElectricForces;
use crate::dynamics::mobility::FluidMobility;
use crate::dynamics::stepper::{BodyState, Evaluation, Scheme, StepControl, Stepper};
use crate::dynamics::time_loop::{march, RunConfig, RunSummary};
use crate::io::{
    plot_lines, write_atomic, FieldData, LinePlot, MarkerData, MarkerQuantity, OutputSeries,
    ParticleRecord, RunInfo, Series, Snapshot,
};
use crate::scene::{Scene, TimeScheme};
use decomposition::Comm;
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Duration;

type Model<'c> = CoupledModel<ElectricForces<'c>, FluidMobility<'c>>;

/// The run's log in its output directory: every log line, the per-output phase costs, the
/// summary (appended to on restart).
pub const LOG_NAME: &str = "run.log";

/// The stepper limits of a scene: the `[time]` bounds and local error tolerance (by default
/// 5e-2 cells per step). Measured on case 2c at 256² to t = 1 s (docs/dynamics.md): against displacement bound
/// 0.25 cells and tolerance 1e-2 cells, the defaults (0.5, 5e-2) moved the final positions by
/// ≤ 3 nm (0.005 cells) with 43 instead of 83 evaluations; the spatial error is ~1% of the
/// distance travelled, far larger.
pub fn step_control(scene: &Scene) -> StepControl {
    let h = scene.grid.h;
    StepControl {
        max_step: scene.time.max_step,
        min_step: 1e-9 * scene.time.max_step.min(scene.time.end),
        max_displacement: scene.time.max_displacement * h,
        max_rotation: scene.time.max_rotation,
        tolerance: scene.time.tolerance,
    }
}

/// The stepper of a scene's `[time] scheme`.
pub fn stepper(scene: &Scene) -> Stepper {
    let scheme = match scene.time.scheme {
        TimeScheme::Adams => Scheme::Adams,
        TimeScheme::Heun => Scheme::Heun,
        TimeScheme::BogackiShampine => Scheme::BogackiShampine,
    };
    Stepper::new(scheme, step_control(scene))
}

/// A flag that SIGTERM and SIGINT set (the run then checkpoints after the step in progress and
/// stops); a second signal while it is set ends the process at once (exit code 1).
fn stop_flag() -> Result<Arc<AtomicBool>, Error> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let flag = Arc::new(AtomicBool::new(false));
    for sig in [SIGTERM, SIGINT] {
        signal_hook::flag::register_conditional_shutdown(sig, 1, flag.clone())
            .and_then(|_| signal_hook::flag::register(sig, flag.clone()))
            .map_err(|e| format!("installing the signal handler: {e}"))?;
    }
    Ok(flag)
}

/// Name of the scene file written into the output directory.
pub const SCENE_FILE: &str = "scene.toml";

/// Runs `scene`, from the start or from the checkpoint `restart` chose
/// ([`super::restart::select`]). Collective.
pub fn simulate(
    scene: &Scene,
    restart: Option<Restart>,
    watchdog: Option<Duration>,
    comm: &Comm,
    log: &Log,
) -> Result<RunSummary, Error> {
    let (dir, checkpoint) = match restart {
        Some(r) => (r.dir, Some(r.checkpoint)),
        None => (scene.output.directory.clone(), None),
    };
    let written = if comm.is_root() {
        std::fs::create_dir_all(&dir)
            .map_err(|e| format!("{}: {e}", dir.display()))
            .and_then(|()| write_scene(&dir, &scene.text))
    } else {
        Ok(())
    };
    comm.agree_reason(written)?;
    // Every line of the run, the per-output phase costs included, also goes to its log.
    let log = &log
        .with_file(&dir.join(LOG_NAME))
        .map_err(|e| format!("{}: {e}", dir.join(LOG_NAME).display()))?;
    let slab = slab_grid(scene, comm)?;
    let mut model = coupled_model(scene, comm, &slab)?;
    let mut stepper = stepper(scene);
    let cfg = RunConfig {
        end: scene.time.end,
        output_every: scene.output.every,
        checkpoint_every: scene.output.checkpoint_every,
        dir: dir.clone(),
        scene_text: scene.text.clone(),
        // A snapshot is an evaluation at its time; trajectory rows alone are interpolated.
        land_on_outputs: scene.output.fields || scene.output.png,
        stop: Some(stop_flag()?),
    };
    let run_info = RunInfo::new(scene.text.clone());
    let mut series = match (&checkpoint, scene.output.fields) {
        (_, false) => None,
        (Some(ck), true) => Some(OutputSeries::resume(
            comm,
            &dir,
            &scene.grid,
            run_info,
            ck.header.time,
        )?),
        (None, true) => Some(OutputSeries::new(comm, &dir, &scene.grid, run_info)?),
    };
    // Started before the first evaluation, so that the run total includes it.
    let mut clock = PhaseClock::new(comm, model.forces.cost, model.mobility.cost);
    if checkpoint.is_none() {
        // The first evaluation is steady Stokes in every mode; its Reynolds number decides
        // `auto`, and a Navier–Stokes run starts from its flow.
        let states = model.states();
        let evals = stepper.current(&mut model, 0.0, &states)?.to_vec();
        let re = reynolds_number(scene, &evals);
        log.info(model.mobility.choose(scene.fluid.model, re, 0.0));
    }
    let start = checkpoint.as_ref().map_or(0.0, |ck| ck.header.time);
    let progress = log.progress(start, scene.time.end);
    let dog = watchdog.map(|limit| Watchdog::start(limit, comm.rank()));
    let beat = || {
        if let Some(d) = &dog {
            d.beat();
        }
    };
    let mut said_model = checkpoint.is_none();
    let mut index = checkpoint
        .as_ref()
        .map_or(0, |ck| ck.header.schedule.outputs as usize);
    let summary = march(
        comm,
        &mut model,
        &mut stepper,
        &cfg,
        checkpoint.as_ref(),
        |t, states, evals, model| {
            if !said_model {
                let kind = if model.mobility.is_inertial() {
                    "Navier–Stokes"
                } else {
                    "Stokes"
                };
                progress.info(format_args!(
                    "fluid model: {kind} (as in the checkpoint; particle Reynolds number {:.1e})",
                    reynolds_number(scene, evals)
                ));
                said_model = true;
            }
            let step = index as u64;
            let t_out = std::time::Instant::now();
            if let Some(series) = series.as_mut() {
                write_snapshot(comm, series, t, step, states, evals, model)?;
            }
            if scene.output.png {
                draw_snapshot(
                    scene,
                    comm,
                    &dir.join(format!("snapshot_{index:06}.png")),
                    t,
                    model,
                )?;
            }
            clock.output += t_out.elapsed().as_secs_f64();
            let lap = clock.lap(comm, model.forces.cost, model.mobility.cost);
            progress.detail(format_args!(
                "t = {} s, {} evaluations: {lap}",
                OutputTime(t),
                model.evaluations
            ));
            progress.set_evaluations(model.evaluations);
            index += 1;
            beat();
            Ok(())
        },
        |t| {
            beat();
            progress.set_time(t)
        },
    )?;
    drop(dog);
    progress.finish();
    let total = clock.total(comm, model.forces.cost, model.mobility.cost);
    log.detail(format_args!(
        "run total, {} evaluations: {total}",
        model.evaluations
    ));
    // Nothing to plot without particles.
    let plotted = !scene.particles.is_empty() && summary.history.len() > 1;
    if scene.output.png && comm.is_root() && plotted {
        plots(&dir, &summary)?;
    }
    log.text(&summary::render(&summary));
    log.text(&format!(
        "{}; every phase in {}\n",
        total.brief(),
        dir.join(LOG_NAME).display()
    ));
    if let Some(t) = summary.stopped_at {
        log.info(format_args!(
            "stopped by a signal at t = {} s after writing a checkpoint there; continue with \
             `depsim run --restart {}`",
            crate::app::log::seconds(t),
            dir.display()
        ));
    }
    Ok(summary)
}

/// `dir/scene.toml` holds `text` (rewritten only when it differs: it may be the very file
/// the run was started from).
fn write_scene(dir: &Path, text: &str) -> Result<(), String> {
    let path = dir.join(SCENE_FILE);
    if std::fs::read(&path).is_ok_and(|b| b == text.as_bytes()) {
        return Ok(());
    }
    write_atomic(&path, text.as_bytes()).map_err(|e| e.to_string())
}

fn write_snapshot(
    comm: &Comm,
    series: &mut OutputSeries,
    time: f64,
    step: u64,
    states: &[BodyState],
    evals: &[Evaluation],
    model: &Model,
) -> Result<(), Error> {
    let el = model
        .forces
        .last
        .as_ref()
        .ok_or("no electric solution at an output time")?;
    let hy = model
        .mobility
        .last
        .as_ref()
        .ok_or("no flow solution at an output time")?;
    // In AC: phi is Re φ̂, E_magnitude the rms field, phi_im is Im φ̂.
    let mut fields = vec![
        FieldData::new("phi", "V", &el.potential),
        FieldData::new("E_magnitude", "V/m", &el.field_magnitude),
        FieldData::new("u", "m/s", &hy.u),
        FieldData::new("v", "m/s", &hy.v),
        FieldData::new("p", "Pa", &hy.p),
    ];
    if let Some(im) = &el.imaginary {
        fields.push(FieldData::new("phi_im", "V", &im.potential));
    }
    let particles = ParticleRecord::all(states, evals);
    // Each rank hands its own markers to the writer, which gathers them on rank 0.
    let mine: &[_] = &el.markers;
    let ids: Vec<u64> = mine
        .iter()
        .map(|m| ((m.particle as u64) << 32) | m.index as u64)
        .collect();
    let positions: Vec<f64> = mine.iter().flat_map(|m| m.position).collect();
    let traction: Vec<f64> = mine.iter().flat_map(|m| m.traction).collect();
    let markers = MarkerData {
        ids: &ids,
        positions: &positions,
        quantities: vec![MarkerQuantity {
            name: "traction",
            unit: "N/m^2",
            components: 2,
            values: &traction,
        }],
    };
    series.write_step(
        comm,
        &Snapshot {
            time,
            step,
            fields: &fields,
            particles: &particles,
            markers: Some(&markers),
        },
    )?;
    Ok(())
}

fn draw_snapshot(
    scene: &Scene,
    comm: &Comm,
    path: &Path,
    t: f64,
    model: &Model,
) -> Result<(), Error> {
    let el = model
        .forces
        .last
        .as_ref()
        .ok_or("no electric solution at an output time")?;
    let title = format!("|E|, equipotentials and traction at t = {t:.3} s");
    draw_field(comm, path, &scene.grid, &model.particles, el, &title, None)
}

/// Pair angle (and for more than two particles the bond director, `summary::chain_director`)
/// against time, and the particles' paths (µm), rank 0.
fn plots(dir: &Path, summary: &RunSummary) -> Result<(), Error> {
    let n = summary.history[0].1.len();
    if n >= 2 {
        let angles = summary::pair_angles(summary);
        let chain = summary::chain_angles(&summary.history);
        let mut s = vec![Series {
            label: "particles 0-1",
            points: &angles,
        }];
        if n > 2 {
            s.push(Series {
                label: "bond director",
                points: &chain,
            });
        }
        plot_lines(
            &dir.join("pair_angle.png"),
            &LinePlot::new("Line of centres", "t (s)", "angle from the field (deg)", &s),
        )?;
    }
    let paths: Vec<Vec<(f64, f64)>> = (0..n)
        .map(|k| {
            summary
                .history
                .iter()
                .map(|(_, s, _)| (s[k].center[0] * 1e6, s[k].center[1] * 1e6))
                .collect()
        })
        .collect();
    let labels: Vec<String> = (0..n).map(|k| format!("particle {k}")).collect();
    let s: Vec<Series> = paths
        .iter()
        .zip(&labels)
        .map(|(p, l)| Series {
            label: l,
            points: p,
        })
        .collect();
    let mut plot = LinePlot::new("Trajectories", "x (µm)", "y (µm)", &s);
    plot.equal_aspect = true;
    plot_lines(&dir.join("trajectories.png"), &plot)?;
    Ok(())
}

/// An output time for the log: `k · every` in floating point is often a few ulps off its
/// decimal (0.30000000000000004); 12 significant digits drop that and keep any real time.
struct OutputTime(f64);

impl std::fmt::Display for OutputTime {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        let shown = format!("{:.11e}", self.0).parse::<f64>().unwrap_or(self.0);
        write!(f, "{shown}")
    }
}

#[cfg(test)]
mod tests {
    use super::OutputTime;

    #[test]
    fn output_times_drop_the_ulps_of_their_sums() {
        assert_eq!(OutputTime(3.0 * 0.1).to_string(), "0.3");
        assert_eq!(OutputTime(19.0 * 0.05).to_string(), "0.95");
        assert_eq!(OutputTime(5.0).to_string(), "5");
        assert_eq!(OutputTime(1.234567e-7).to_string(), "0.0000001234567");
    }
}

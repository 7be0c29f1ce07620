//! `depsim bench run`: a whole two-particle run — the paper's case 2c (the embedded default
//! scene) to t = 2 s — at several grids with the default step control (Adams–Bashforth 2, no
//! step cap), and at the middle grid two step families side by side: the default scheme with
//! the displacement bound doubled and halved (it sets most steps of this scene), and the
//! former default, Heun with `max_step` 0.1, 0.05 and 0.025 s. Each row gives wall time, steps,
//! evaluations, and the error of the final positions and pair angle against a reference run on
//! the finest grid asked for: Heun with `max_step`, the displacement bound and the step
//! tolerance a quarter of the former defaults. Nothing is written but a scratch
//! `trajectories.csv` per run (removed afterwards).

use super::{bench_scene, default_scene_on, Error, ParetoPoint};
use crate::app::commands::simulate::simulate;
use crate::app::log::Log;
use crate::app::summary::line_angle;
use crate::dynamics::stepper::BodyState;
use crate::scene::{
    Limits, Scene, DEFAULT_DISPLACEMENT_CELLS, DEFAULT_TOLERANCE_CELLS, MIN_COLUMNS_PER_RANK,
};
use decomposition::Comm;
use std::fmt::Write;
use std::time::Instant;

macro_rules! w {
    ($($t:tt)*) => { writeln!($($t)*).expect("writing to a String") };
}

/// End time of the benchmark run, s.
const END: f64 = 2.0;

/// The former default step cap (s).
const FORMER_MAX_STEP: f64 = 0.05;

/// The step control of one run.
#[derive(Debug, Clone, Copy)]
struct Stepping {
    scheme: &'static str,
    /// `max_step`, s, when capped.
    cap: Option<f64>,
    displacement_cells: f64,
    tolerance_cells: f64,
}

impl Stepping {
    fn label(&self) -> String {
        match self.cap {
            Some(m) => format!("{}, max_step {m} s", self.scheme),
            None => format!(
                "{}, displacement {} cells",
                self.scheme, self.displacement_cells
            ),
        }
    }
}

/// The default scene on `n`² cells to `END` with `step`, output only at the end into `dir`.
fn scene_text(n: usize, step: Stepping, dir: &std::path::Path) -> Result<String, Error> {
    let scene = default_scene_on(n)?;
    let cut = scene
        .find("[output]")
        .ok_or("the default scene has no [output] table")?;
    let h = 150.0 / n as f64;
    let cap = step
        .cap
        .map_or(String::new(), |m| format!("\nmax_step = {m:?}"));
    let text = scene[..cut].replace(
        "end = 5.0",
        &format!(
            "end = {END:?}\nscheme = {:?}{cap}\nmax_displacement = {:?}\ntolerance = {:?}",
            step.scheme,
            step.displacement_cells,
            step.tolerance_cells * h
        ),
    );
    if !text.contains("tolerance") {
        return Err("the default scene's [time] end changed".into());
    }
    Ok(format!(
        "{text}[output]\ndirectory = {:?}\nevery = {END:?}\nfields = false\npng = false\n",
        dir.display().to_string()
    ))
}

struct Outcome {
    label: String,
    seconds: f64,
    steps: u64,
    evaluations: usize,
    last: Vec<BodyState>,
}

fn one(comm: &Comm, n: usize, step: Stepping) -> Result<Outcome, Error> {
    let dir = std::env::temp_dir().join(format!(
        "depsim-bench-run-{}-{n}-{}-{:?}-{}-{}",
        std::process::id(),
        step.scheme,
        step.cap,
        step.displacement_cells,
        step.tolerance_cells
    ));
    let scene = bench_scene(comm, &scene_text(n, step, &dir)?, "<bench run>")?;
    let t0 = Instant::now();
    let summary = simulate(&scene, None, None, comm, &Log::speaking(false))?;
    let seconds = comm.max(t0.elapsed().as_secs_f64());
    if comm.is_root() {
        let _ = std::fs::remove_dir_all(&dir);
    }
    let last = summary
        .history
        .last()
        .map(|(_, s, _)| s.clone())
        .ok_or("the run wrote no output")?;
    Ok(Outcome {
        label: format!("{n}², {}", step.label()),
        seconds,
        steps: summary.steps,
        evaluations: summary.evaluations,
        last,
    })
}

/// The benchmark table (markdown) and its (seconds, error) points. `cells`: grids, the last
/// (finest) being the reference.
pub fn full_run(comm: &Comm, cells: &[usize]) -> Result<(String, Vec<ParetoPoint>), Error> {
    let (&finest, coarse) = cells
        .split_last()
        .ok_or("bench run needs at least two grids (the last is the reference)")?;
    if coarse.is_empty() {
        return Err("bench run needs at least two grids (the last is the reference)".into());
    }
    let (m0, d0, t0) = (
        FORMER_MAX_STEP,
        DEFAULT_DISPLACEMENT_CELLS,
        DEFAULT_TOLERANCE_CELLS,
    );
    let default = Stepping {
        scheme: "adams",
        cap: None,
        displacement_cells: d0,
        tolerance_cells: t0,
    };
    let former = |m: f64| Stepping {
        scheme: "heun",
        cap: Some(m),
        ..default
    };
    let reference = one(
        comm,
        finest,
        Stepping {
            displacement_cells: d0 / 4.0,
            tolerance_cells: t0 / 4.0,
            ..former(m0 / 4.0)
        },
    )?;
    let mid = coarse[coarse.len() / 2];
    let mut runs = Vec::new();
    let grids = "grid refinement, default stepping";
    let adams = "adams, displacement bound doubled, default, halved at the middle grid";
    let heun = "heun (former default), max_step 0.1, 0.05, 0.025 s at the middle grid";
    for &n in coarse {
        runs.push((grids, one(comm, n, default)?));
    }
    for d in [2.0 * d0, d0 / 2.0] {
        let step = Stepping {
            displacement_cells: d,
            ..default
        };
        runs.push((adams, one(comm, mid, step)?));
    }
    for m in [2.0 * m0, m0, m0 / 2.0] {
        runs.push((heun, one(comm, mid, former(m))?));
    }
    let angle = |s: &[BodyState]| line_angle(s, 0, 1);
    let start = Scene::default_scene(&Limits::new(comm.size(), MIN_COLUMNS_PER_RANK))?;
    let travelled = start
        .particles
        .iter()
        .zip(&reference.last)
        .map(|(p, s)| {
            (s.center[0] - p.body.pose.center[0]).hypot(s.center[1] - p.body.pose.center[1])
        })
        .fold(0.0, f64::max);
    let mut out = String::new();
    w!(
        out,
        "Case 2c to t = {END} s; reference {finest}², heun, max_step {} s, displacement bound {} cells, tolerance {} cells: {} steps, {} evaluations, {:.1} s, pair angle {:.3}°, small particle travelled {:.3} µm.\n",
        m0 / 4.0,
        d0 / 4.0,
        t0 / 4.0,
        reference.steps,
        reference.evaluations,
        reference.seconds,
        angle(&reference.last),
        travelled * 1e6
    );
    w!(
        out,
        "| run | steps | evaluations | wall s | position error µm | / distance travelled | pair angle ° | angle error ° |"
    );
    w!(out, "|---|---|---|---|---|---|---|---|");
    let mut points = Vec::new();
    for (family, r) in &runs {
        let err = r
            .last
            .iter()
            .zip(&reference.last)
            .map(|(a, b)| (a.center[0] - b.center[0]).hypot(a.center[1] - b.center[1]))
            .fold(0.0, f64::max);
        w!(
            out,
            "| {} | {} | {} | {:.1} | {:.4} | {:.2e} | {:.3} | {:+.3} |",
            r.label,
            r.steps,
            r.evaluations,
            r.seconds,
            err * 1e6,
            err / travelled,
            angle(&r.last),
            angle(&r.last) - angle(&reference.last)
        );
        points.push(ParetoPoint {
            family,
            label: r.label.clone(),
            seconds: r.seconds,
            error: err / travelled,
        });
    }
    // The middle grid's default run also belongs to the adams family (between its two).
    if let Some(mid_default) = points
        .iter()
        .find(|p| p.label == format!("{mid}², {}", default.label()))
    {
        let mut p = mid_default.clone();
        p.family = adams;
        let at = points
            .iter()
            .position(|q| q.family == adams)
            .map_or(0, |i| i + 1);
        points.insert(at, p);
    }
    Ok((out, points))
}

//! `depsim bench`: solver benchmarks, run time against error, as markdown tables (the
//! measurements behind docs/electric.md, docs/hydrodynamics.md and docs/performance.md), and
//! with `--plots DIR` one log-log PNG of wall time against error per benchmark.

mod coupled;
mod electric;
mod full_run;
mod hydro;

pub use coupled::coupled;
pub use electric::electric;
pub use full_run::full_run;
pub use hydro::hydro;

use crate::io::{plot_lines, LinePlot, Series};
use crate::scene::{Limits, Scene, DEFAULT_SCENE, MIN_COLUMNS_PER_RANK};
use decomposition::Comm;
use std::path::Path;

pub type Error = Box<dyn std::error::Error + Send + Sync>;

/// The embedded default scene (the paper's case 2c) on `n`² cells.
fn default_scene_on(n: usize) -> Result<String, Error> {
    let text = DEFAULT_SCENE.replace("cells = [256, 256]", &format!("cells = [{n}, {n}]"));
    if !text.contains(&format!("cells = [{n}, {n}]")) {
        return Err("the default scene's [domain] cells changed".into());
    }
    Ok(text)
}

/// A benchmark's scene from its text, checked for this many ranks; every rank returns
/// together, so that what is timed next starts in step.
fn bench_scene(comm: &Comm, text: &str, name: &str) -> Result<Scene, Error> {
    let scene = Scene::from_toml(text, name, &Limits::new(comm.size(), MIN_COLUMNS_PER_RANK))?;
    comm.barrier();
    Ok(scene)
}

/// The scene and command whose memory stands for benchmark `kind` on `n`² cells: the default
/// scene with its grid set to `n`² (its particles are not checked against the grid: they
/// change only the small per-body terms), electrostatics only for `electric`, one coupled
/// evaluation for `hydro` and `coupled`, a run for `run`.
pub fn memory_scene(kind: &str, n: usize) -> Result<(Scene, crate::app::memory::Command), Error> {
    use crate::app::memory::Command;
    let mut scene = Scene::from_toml(DEFAULT_SCENE, "the benchmark scene", &Limits::serial())?;
    scene.grid = crate::grid::Grid::new(scene.grid.width, scene.grid.height, n, n);
    let command = match kind {
        "electric" => Command::Forces,
        "run" => Command::Run,
        _ => Command::Velocities,
    };
    Ok((scene, command))
}

/// The benchmarks `depsim bench WHAT` knows, and the grids each measures by default.
pub const KINDS: [(&str, &[usize]); 4] = [
    ("electric", &[64, 128, 256]),
    ("hydro", &[64, 128, 256]),
    ("coupled", &[128, 192, 256, 384, 512, 1024]),
    ("run", &[128, 192, 256, 384]),
];

/// One measured configuration: wall seconds and relative error.
#[derive(Debug, Clone)]
pub struct ParetoPoint {
    /// The curve it belongs to (one legend entry each; points in the order given).
    pub family: &'static str,
    pub label: String,
    pub seconds: f64,
    pub error: f64,
}

/// Draws `log10 error` against `log10 seconds` of `points` into `path`, one line per family
/// (its points in the order given; non-positive errors are left out).
pub fn plot_pareto(
    path: &Path,
    title: &str,
    error_label: &str,
    points: &[ParetoPoint],
) -> Result<(), Error> {
    let mut families: Vec<&str> = Vec::new();
    for p in points {
        if !families.contains(&p.family) {
            families.push(p.family);
        }
    }
    let xy: Vec<Vec<(f64, f64)>> = families
        .iter()
        .map(|f| {
            points
                .iter()
                .filter(|p| p.family == *f && p.error > 0.0 && p.seconds > 0.0)
                .map(|p| (p.seconds.log10(), p.error.log10()))
                .collect()
        })
        .collect();
    let series: Vec<Series> = families
        .iter()
        .zip(&xy)
        .map(|(f, pts)| Series {
            label: f,
            points: pts,
        })
        .collect();
    let y_label = format!("log10 {error_label}");
    let plot = LinePlot::new(title, "log10 wall time / s", &y_label, &series);
    plot_lines(path, &plot)?;
    Ok(())
}

//! The `depsim` command line (clap): `run`, `check`, `forces`, `velocities`, `bench`.
//!
//! Every rank parses the arguments and validates the same scene text (rank 0 reads the file
//! and broadcasts it), so all ranks agree on the outcome; only rank 0 prints. Each subcommand
//! is one function of the validated scene returning `Result<(), Failure>`; the exit code
//! follows from the failure kind:
//!
//! | code | meaning |
//! |---|---|
//! | 0 | success |
//! | 1 | the computation failed |
//! | 2 | invalid input: bad arguments, an invalid scene, or a scene whose estimated memory
//! |   | per rank exceeds what the rank may use (nothing was computed or written) |
//! | 4 | a run stopped by SIGTERM or SIGINT after writing a checkpoint |
//! | 5 | a rank ended by `--watchdog` |

use crate::app::available_memory::{machine_share, parse_size};
use crate::app::commands::check::CheckReport;
use crate::app::log::Log;
use crate::app::memory::{self, Bytes, Command as Costed, Estimate};
use crate::scene::{Limits, Scene, SceneError, SceneErrors, DEFAULT_SOURCE};
use clap::{Parser, Subcommand};
use decomposition::Environment;
use std::ffi::OsString;
use std::io::Write;
use std::path::{Path, PathBuf};

pub const EXIT_OK: u8 = 0;
pub const EXIT_FAILED: u8 = 1;
pub const EXIT_INVALID: u8 = 2;
/// A run stopped by SIGTERM or SIGINT after writing a checkpoint (resume with `--restart`).
pub const EXIT_STOPPED: u8 = 4;

#[derive(Debug, Parser)]
#[command(
    name = "depsim",
    version,
    about = "2D DC dielectrophoresis: immersed interface electrostatics, Maxwell stress forces, \
             immersed boundary Stokes flow, MPI slabs",
    after_help = "Scene files are TOML (lengths in µm); see docs/scene.md. \
                  Exit codes: 0 ok, 1 failed, 2 invalid input (nothing written), 4 stopped \
                  by a signal after a checkpoint, 5 ended by --watchdog."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scene in time and write its outputs.
    Run {
        /// Scene file; without it, the embedded default scene (the paper's case 2c).
        scene: Option<PathBuf>,
        /// Continue from the newest checkpoint in this output directory.
        #[arg(long, value_name = "DIR")]
        restart: Option<PathBuf>,
        /// End this rank (exit code 5) when no step finishes for this long: a bounded wait
        /// when another rank hangs without dying. Must exceed the longest step.
        #[arg(long, value_name = "SECONDS")]
        watchdog: Option<f64>,
        /// Refuse to start when the estimated peak memory per rank exceeds SIZE (bytes, or
        /// with K, M, G, T: 512M, 1.5G), besides the memory the machine has available.
        #[arg(long, value_name = "SIZE", value_parser = parse_size)]
        max_memory: Option<f64>,
        /// Log the per-phase cost line (electric, hydro, output, communication) at every
        /// output time; it always goes to the run's log file.
        #[arg(long, short)]
        verbose: bool,
    },
    /// Validate a scene and report every problem found.
    Check {
        scene: PathBuf,
        /// Validate for this many MPI ranks (default: the ranks of this run).
        #[arg(long, value_name = "N")]
        ranks: Option<usize>,
    },
    /// Electrostatics only: DEP force and torque on every particle (SI, per metre of depth).
    Forces {
        scene: PathBuf,
        /// Print JSON on stdout instead of a table.
        #[arg(long)]
        json: bool,
        /// Refuse to start above this estimated peak memory per rank (see `run`).
        #[arg(long, value_name = "SIZE", value_parser = parse_size)]
        max_memory: Option<f64>,
    },
    /// One coupled evaluation: DEP force, torque and the rigid velocities they drive.
    Velocities {
        scene: PathBuf,
        /// Print JSON on stdout instead of a table.
        #[arg(long)]
        json: bool,
        /// Refuse to start above this estimated peak memory per rank (see `run`).
        #[arg(long, value_name = "SIZE", value_parser = parse_size)]
        max_memory: Option<f64>,
    },
    /// AC frequency sweep: time-averaged force and torque on every particle against frequency,
    /// and each particle's induced dipole alone in the cell against the analytic 2D
    /// Clausius–Mossotti factor, with the crossover frequencies.
    Spectrum {
        scene: PathBuf,
        /// Logarithmic sweep START:STOP:N, Hz (for example 1e3:1e8:26).
        #[arg(long, value_name = "START:STOP:N")]
        frequencies: crate::app::commands::spectrum::Sweep,
        /// Print JSON on stdout instead of a table.
        #[arg(long)]
        json: bool,
        /// Refuse to start above this estimated peak memory per rank (see `run`).
        #[arg(long, value_name = "SIZE", value_parser = parse_size)]
        max_memory: Option<f64>,
    },
    /// Run a solver benchmark (run time against error); prints markdown tables.
    Bench {
        /// What to benchmark: electric, hydro, coupled (one coupled velocity evaluation of
        /// case 2c against a fine reference) or run (a whole two-particle run to t = 2 s
        /// against a fine reference); without it, all four.
        what: Option<String>,
        /// Grids to measure, cells per side (comma-separated; for coupled and run, the last is
        /// the reference). Default: 64,128,256 (electric, hydro), 128,192,256,384,512,1024
        /// (coupled), 128,192,256,384 (run).
        #[arg(long, value_delimiter = ',')]
        cells: Option<Vec<usize>>,
        /// Also draw wall time against error (log-log PNG) of each benchmark into DIR.
        #[arg(long, value_name = "DIR")]
        plots: Option<PathBuf>,
        /// Refuse to start above this estimated peak memory per rank (see `run`).
        #[arg(long, value_name = "SIZE", value_parser = parse_size)]
        max_memory: Option<f64>,
    },
}

/// Longest `--watchdog` limit, s (116 days): longer than any batch job runs.
pub const MAX_WATCHDOG: f64 = 1e7;
/// Most cells per side of a benchmark grid.
pub const MAX_BENCH_CELLS: usize = 16384;

/// Why a subcommand did not succeed.
#[derive(Debug)]
pub enum Failure {
    /// Bad input; the messages name the key or argument at fault.
    Invalid(SceneErrors),
    /// The computation started and failed.
    Failed(Box<dyn std::error::Error + Send + Sync>),
    /// A run stopped early on request, its checkpoint written.
    Stopped,
}

impl Failure {
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::Invalid(_) => EXIT_INVALID,
            Self::Failed(_) => EXIT_FAILED,
            Self::Stopped => EXIT_STOPPED,
        }
    }

    /// The lines printed on stderr for this failure.
    pub fn lines(&self) -> Vec<String> {
        match self {
            Self::Invalid(e) => {
                let mut v: Vec<String> = e
                    .errors
                    .iter()
                    .map(|x| format!("error: {}: {x}", e.source))
                    .collect();
                let n = e.len();
                let s = if n == 1 { "" } else { "s" };
                v.push(format!("error: {}: {n} problem{s} found", e.source));
                v
            }
            Self::Failed(e) => vec![format!("error: {e}")],
            // The log has said where the checkpoint is.
            Self::Stopped => Vec::new(),
        }
    }
}

/// Any error raised by a computation is a [`Failure::Failed`], except scene errors, which
/// stay [`Failure::Invalid`].
impl<E: std::error::Error + Send + Sync + 'static> From<E> for Failure {
    fn from(e: E) -> Self {
        let boxed: Box<dyn std::error::Error + Send + Sync> = Box::new(e);
        match boxed.downcast::<SceneErrors>() {
            Ok(s) => Self::Invalid(*s),
            Err(other) => Self::Failed(other),
        }
    }
}

/// Parses `args` (program name first), runs the subcommand, prints on rank 0, and returns
/// the exit code; the same on every rank.
pub fn main(env: &Environment, args: impl IntoIterator<Item = OsString>) -> u8 {
    let log = Log::new(env.comm());
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            if log.speaks() {
                let _ = e.print();
            }
            return if e.use_stderr() {
                EXIT_INVALID
            } else {
                EXIT_OK
            };
        }
    };
    match dispatch(&cli.command, env, &log) {
        Ok(()) => EXIT_OK,
        Err(f) => {
            if log.speaks() {
                for line in f.lines() {
                    eprintln!("{line}");
                }
            }
            f.exit_code()
        }
    }
}

fn dispatch(command: &Command, env: &Environment, log: &Log) -> Result<(), Failure> {
    let limits = Limits::ranks(env.comm().size());
    match command {
        Command::Run {
            scene,
            restart,
            watchdog,
            max_memory,
            verbose,
        } => {
            let watchdog = match watchdog {
                Some(s) if !(s.is_finite() && *s > 0.0 && *s <= MAX_WATCHDOG) => {
                    return Err(invalid_argument(
                        "--watchdog",
                        format!(
                            "must be a positive number of seconds, at most {MAX_WATCHDOG:e} \
                             (116 days), got {s}"
                        ),
                    ))
                }
                Some(s) => Some(std::time::Duration::from_secs_f64(*s)),
                None => None,
            };
            if let Some(dir) = restart {
                if !dir.is_dir() {
                    return Err(invalid_argument(
                        "--restart",
                        format!("{} is not a directory", dir.display()),
                    ));
                }
            }
            // A restart without a scene runs the scene its checkpoint holds.
            let (scene, restart) = match restart {
                Some(dir) => {
                    let given = match scene {
                        Some(path) => Some(load_scene(Some(path), env, &limits)?),
                        None => None,
                    };
                    let (scene, chosen) =
                        crate::app::commands::restart::select(dir, given, env.comm(), &limits, log)
                            .map_err(Failure::Invalid)?;
                    (scene, Some(chosen))
                }
                None => (load_scene(scene.as_deref(), env, &limits)?, None),
            };
            let estimate = memory_gate(&scene, Costed::Run, env, *max_memory)?;
            log.info(format_args!("memory: {estimate}"));
            let log = log.verbose(*verbose);
            run_command(&scene, restart, watchdog, env, &log)
        }
        Command::Check { scene, ranks } => {
            let limits = match ranks {
                Some(0) => return Err(invalid_argument("--ranks", "must be at least 1")),
                Some(n) => Limits::ranks(*n),
                None => limits,
            };
            let scene = load_scene(Some(scene), env, &limits)?;
            check(&scene, &limits, env)
        }
        Command::Forces {
            scene,
            json,
            max_memory,
        } => {
            let scene = load_scene(Some(scene), env, &limits)?;
            memory_gate(&scene, Costed::Forces, env, *max_memory)?;
            forces(&scene, env, *json)
        }
        Command::Velocities {
            scene,
            json,
            max_memory,
        } => {
            let scene = load_scene(Some(scene), env, &limits)?;
            memory_gate(&scene, Costed::Velocities, env, *max_memory)?;
            velocities(&scene, env, *json)
        }
        Command::Spectrum {
            scene,
            frequencies,
            json,
            max_memory,
        } => {
            let scene = load_scene(Some(scene), env, &limits)?;
            spectrum_inputs(&scene)?;
            // Every solve of the sweep is AC, whatever the scene's own frequency.
            let mut ac = scene.clone();
            ac.electric = ac.electric.at_frequency(frequencies.start);
            memory_gate(&ac, Costed::Forces, env, *max_memory)?;
            spectrum(&scene, env, frequencies, *json)
        }
        Command::Bench {
            what,
            cells,
            plots,
            max_memory,
        } => bench(
            what.as_deref(),
            cells.as_deref(),
            plots.as_deref(),
            *max_memory,
            env,
        ),
    }
}

/// The memory this rank may use: the machine's share (collective: counts the ranks on
/// this node) and `--max-memory`, with what limits it.
fn memory_limit(env: &Environment, max_memory: Option<f64>) -> Option<(f64, String)> {
    let machine = machine_share(env.comm().ranks_on_node());
    let cap = max_memory.map(|m| (m, format!("--max-memory {}", Bytes(m))));
    match (machine, cap) {
        (Some(a), Some(c)) if c.0 < a.bytes => Some(c),
        (Some(a), _) => Some((a.bytes, a.source)),
        (None, c) => c,
    }
}

/// Refuses (invalid input, nothing written) a command whose estimated peak memory per rank
/// exceeds what some rank may use. Collective: every rank takes the least limit of all, so
/// all decide alike.
fn memory_gate(
    scene: &Scene,
    command: Costed,
    env: &Environment,
    max_memory: Option<f64>,
) -> Result<Estimate, Failure> {
    let comm = env.comm();
    let estimate = memory::estimate(scene, command, comm.size());
    let local = memory_limit(env, max_memory);
    let least = comm.min(local.as_ref().map_or(f64::INFINITY, |l| l.0));
    if estimate.peak() <= least {
        return Ok(estimate);
    }
    let why = match &local {
        Some((bytes, source)) if *bytes == least => format!("{} ({source})", Bytes(*bytes)),
        // Another rank (on this node, reading a moment apart, or on another) has less.
        Some((bytes, source)) => format!(
            "{}, the least of all ranks (this rank: {}, {source})",
            Bytes(least),
            Bytes(*bytes)
        ),
        None => format!("{}, the least of all ranks", Bytes(least)),
    };
    let key = match max_memory {
        Some(m) if m == least => "--max-memory",
        _ => "memory",
    };
    Err(Failure::Invalid(SceneErrors {
        source: scene.source.clone(),
        errors: vec![SceneError::new(
            key,
            None,
            format!(
                "the estimated peak of `depsim {estimate}` exceeds the {why} a rank may use; \
                 use more ranks (or nodes), fewer cells, or a shorter [solver] \
                 electric_restart"
            ),
        )],
    }))
}

fn invalid_argument(arg: &str, message: impl Into<String>) -> Failure {
    Failure::Invalid(SceneErrors {
        source: "command line".to_string(),
        errors: vec![SceneError::new(arg, None, message)],
    })
}

/// Reads the scene on rank 0, broadcasts the text, and validates it on every rank.
pub fn load_scene(
    path: Option<&Path>,
    env: &Environment,
    limits: &Limits,
) -> Result<Scene, Failure> {
    let Some(path) = path else {
        return Ok(Scene::default_scene(limits)?);
    };
    let comm = env.comm();
    let source = path.display().to_string();
    // First byte: 0 text follows, 1 a read error message follows.
    let packet = if comm.is_root() {
        match crate::scene::read_text(path) {
            Ok(text) => [&[0u8][..], text.as_bytes()].concat(),
            Err(msg) => [&[1u8][..], msg.as_bytes()].concat(),
        }
    } else {
        Vec::new()
    };
    let packet = comm.broadcast_bytes(0, &packet);
    let (flag, body) = packet.split_first().unwrap_or((&1, b"empty broadcast"));
    let body = String::from_utf8_lossy(body).into_owned();
    if *flag != 0 {
        return Err(Failure::Invalid(SceneErrors {
            source,
            errors: vec![SceneError::new("", None, body)],
        }));
    }
    Ok(Scene::from_toml(&body, &source, limits)?)
}

/// `depsim check`: the scene is valid; say what it holds and the memory each command
/// would need per rank, against what a rank may use here.
pub fn check(scene: &Scene, limits: &Limits, env: &Environment) -> Result<(), Failure> {
    let estimates: Vec<Estimate> = [Costed::Run, Costed::Velocities, Costed::Forces]
        .into_iter()
        .map(|c| memory::estimate(scene, c, limits.ranks))
        .collect();
    // This machine's share for the ranks of the run checked for, as if all ran here.
    let here = machine_share(limits.ranks.max(env.comm().ranks_on_node()));
    if env.comm().is_root() {
        let mut out = std::io::stdout();
        // A closed stdout (`| head -0`) is not worth a panic.
        let _ = writeln!(out, "{}", CheckReport { scene, limits });
        for e in &estimates {
            let _ = writeln!(out, "memory: {e}");
        }
        if let Some(a) = &here {
            let _ = writeln!(out, "memory available per rank here: {a}");
            for e in estimates.iter().filter(|e| e.peak() > a.bytes) {
                let _ = writeln!(
                    out,
                    "warning: `depsim {}` on {} rank(s) here would be refused: {} per rank \
                     estimated, {} available",
                    e.command.name(),
                    limits.ranks,
                    Bytes(e.peak()),
                    Bytes(a.bytes)
                );
            }
        }
    }
    Ok(())
}

/// `depsim run`: time stepping with outputs.
pub fn run_command(
    scene: &Scene,
    restart: Option<crate::app::commands::restart::Restart>,
    watchdog: Option<std::time::Duration>,
    env: &Environment,
    log: &Log,
) -> Result<(), Failure> {
    let from = if scene.source == DEFAULT_SOURCE {
        "the embedded default scene (case 2c)".to_string()
    } else {
        scene.source.clone()
    };
    log.info(format_args!(
        "scene: {from}, {} particles, {} x {} cells, {} rank(s)",
        scene.particles.len(),
        scene.grid.nx,
        scene.grid.ny,
        env.comm().size()
    ));
    let summary =
        crate::app::commands::simulate::simulate(scene, restart, watchdog, env.comm(), log)
            .map_err(Failure::Failed)?;
    match summary.stopped_at {
        Some(_) => Err(Failure::Stopped),
        None => Ok(()),
    }
}

/// `depsim forces`: electrostatics only; JSON or a table on stdout.
pub fn forces(scene: &Scene, env: &Environment, json: bool) -> Result<(), Failure> {
    let report =
        crate::app::commands::forces::forces(scene, env.comm()).map_err(Failure::Failed)?;
    print_report(env, &report, json)
}

/// `depsim velocities`: one coupled electric + fluid evaluation; JSON or a table on stdout.
pub fn velocities(scene: &Scene, env: &Environment, json: bool) -> Result<(), Failure> {
    let report =
        crate::app::commands::velocities::velocities(scene, env.comm()).map_err(Failure::Failed)?;
    print_report(env, &report, json)
}

/// A sweep needs every particle's permittivity, which a DC scene may leave out, and a field
/// (the dipole factors are relative to it).
fn spectrum_inputs(scene: &Scene) -> Result<(), Failure> {
    let mut errors: Vec<SceneError> = scene
        .particles
        .iter()
        .enumerate()
        .filter(|(_, p)| p.relative_permittivity.is_nan() || p.relative_permittivity <= 0.0)
        .map(|(i, _)| {
            SceneError::new(
                format!("particles[{i}].relative_permittivity"),
                None,
                "missing: a frequency sweep needs every particle's relative permittivity",
            )
        })
        .collect();
    if scene.electric.left_potential == scene.electric.right_potential {
        errors.push(SceneError::new(
            "electric.right_potential",
            None,
            "equals electric.left_potential: a frequency sweep needs a field between the electrodes",
        ));
    }
    if errors.is_empty() {
        Ok(())
    } else {
        Err(Failure::Invalid(SceneErrors {
            source: scene.source.clone(),
            errors,
        }))
    }
}

/// `depsim spectrum`: the sweep's report on stdout; its plots where the scene's `[output]`
/// asks for pictures.
pub fn spectrum(
    scene: &Scene,
    env: &Environment,
    sweep: &crate::app::commands::spectrum::Sweep,
    json: bool,
) -> Result<(), Failure> {
    use crate::app::commands::spectrum;
    let comm = env.comm();
    let report = spectrum::spectrum(scene, comm, sweep).map_err(Failure::Failed)?;
    if scene.output.png {
        // Rank 0 draws; every rank fails with it.
        let drawn = if comm.is_root() {
            let dir = &scene.output.directory;
            std::fs::create_dir_all(dir)
                .map_err(|e| format!("{}: {e}", dir.display()))
                .and_then(|()| spectrum::draw(&report, dir).map_err(|e| e.to_string()))
        } else {
            Ok(())
        };
        comm.agree_reason(drawn)
            .map_err(|e| Failure::Failed(e.into()))?;
    }
    print_report(env, &report, json)
}

/// A report on rank 0's stdout: pretty JSON, or its table (`Display`).
fn print_report(
    env: &Environment,
    report: &(impl serde::Serialize + std::fmt::Display),
    json: bool,
) -> Result<(), Failure> {
    if env.comm().is_root() {
        let mut out = std::io::stdout();
        // A closed stdout (`| head -0`) is not worth a panic.
        if json {
            let text =
                serde_json::to_string_pretty(report).map_err(|e| Failure::Failed(Box::new(e)))?;
            let _ = writeln!(out, "{text}");
        } else {
            let _ = write!(out, "{report}");
        }
    }
    Ok(())
}

/// `depsim bench [WHAT] [--cells N,...] [--plots DIR]`: markdown tables on stdout (rank 0),
/// and one PNG of time against error per benchmark in DIR.
pub fn bench(
    what: Option<&str>,
    cells: Option<&[usize]>,
    plots: Option<&Path>,
    max_memory: Option<f64>,
    env: &Environment,
) -> Result<(), Failure> {
    use crate::app::bench;
    let names: Vec<&str> = bench::KINDS.iter().map(|(k, _)| *k).collect();
    let kinds: Vec<(&str, &[usize])> = match what {
        None => bench::KINDS.to_vec(),
        Some(w) => match bench::KINDS.iter().find(|(k, _)| *k == w) {
            Some(&k) => vec![k],
            None => {
                return Err(invalid_argument(
                    "WHAT",
                    format!("unknown benchmark `{w}`; one of: {}", names.join(", ")),
                ))
            }
        },
    };
    if let Some(&n) = cells
        .unwrap_or_default()
        .iter()
        .find(|&&n| !(32..=MAX_BENCH_CELLS).contains(&n) || n % 8 != 0)
    {
        return Err(invalid_argument(
            "--cells",
            format!(
                "{n} cells: each grid needs 32 to {MAX_BENCH_CELLS} cells per side, a \
                 multiple of 8"
            ),
        ));
    }
    // Every grid of every benchmark asked for is checked, and must fit, before any runs.
    let comm = env.comm();
    for (kind, default) in &kinds {
        for &n in cells.unwrap_or(default) {
            let (scene, command) = bench::memory_scene(kind, n)
                .map_err(|e| invalid_argument("--cells", format!("{n} cells: {e}")))?;
            memory_gate(&scene, command, env, max_memory)?;
        }
    }
    if let Some(dir) = plots {
        std::fs::create_dir_all(dir)
            .map_err(|e| invalid_argument("--plots", format!("{}: {e}", dir.display())))?;
    }
    for (kind, default) in kinds {
        let cells = cells.unwrap_or(default);
        let (table, points, error_label) = match kind {
            "electric" => bench::electric(comm, cells).map(|(t, p)| (t, p, "force error")),
            "hydro" => bench::hydro(comm, cells).map(|(t, p)| (t, p, "drag error")),
            "coupled" => bench::coupled(comm, cells).map(|(t, p)| (t, p, "velocity error")),
            _ => bench::full_run(comm, cells).map(|(t, p)| (t, p, "position error / distance")),
        }
        .map_err(Failure::Failed)?;
        if comm.is_root() {
            println!("# depsim bench {kind} ({} rank(s))\n\n{table}", comm.size());
            if let Some(dir) = plots {
                let path = dir.join(format!("bench_{kind}.png"));
                bench::plot_pareto(&path, &format!("depsim bench {kind}"), error_label, &points)
                    .map_err(Failure::Failed)?;
                println!("(plot: {})\n", path.display());
            }
        }
    }
    Ok(())
}

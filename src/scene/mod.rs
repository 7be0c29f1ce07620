//! Scene files: TOML text → a validated [`Scene`] in SI units, or every problem found.
//!
//! ```text
//!   text ──read──▶ RawScene (µm, degrees, all keys optional) ──validate──▶ Scene (m, rad)
//!          syntax, unknown keys,          required keys, ranges, geometry,
//!          wrong types                    resolution, rank count
//! ```
//!
//! Both stages collect problems instead of stopping at the first; a scene is returned only
//! when there are none. The key reference is `docs/scene.md`.

mod checker;
pub mod compare;
mod error;
mod particles;
pub mod raw;
mod read;
mod validate;
pub use validate::{DEFAULT_DISPLACEMENT_CELLS, DEFAULT_TOLERANCE_CELLS, MAX_FREQUENCY};

pub use error::{SceneError, SceneErrors};

use crate::grid::Grid;
use crate::physics::hydrodynamics::HydroMethod;
use crate::physics::{ElectricParams, FluidParams, Particle};
use std::path::{Path, PathBuf};

/// The embedded default scene (the paper's case 2c: a large and a small circle, both less
/// conductive than the fluid), also shipped as `inputs/default.toml`.
pub const DEFAULT_SCENE: &str = include_str!("../../inputs/default.toml");

/// Name under which the embedded default scene reports problems.
pub const DEFAULT_SOURCE: &str = "<default scene>";

/// Fewest grid columns a rank may own: the IIM's widest stencil and interpolation reach
/// (the electric solver's ghost width) must fit inside one neighbouring slab.
pub const MIN_COLUMNS_PER_RANK: usize = crate::physics::electrostatics::GHOST;

/// What the scene is validated against besides itself: the run's rank count.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// MPI ranks the grid is split over (slabs of whole columns).
    pub ranks: usize,
    /// Fewest columns each rank must own.
    pub min_columns: usize,
}

impl Limits {
    pub fn new(ranks: usize, min_columns: usize) -> Self {
        Self { ranks, min_columns }
    }

    /// One rank, [`MIN_COLUMNS_PER_RANK`].
    pub fn serial() -> Self {
        Self::new(1, MIN_COLUMNS_PER_RANK)
    }

    /// `ranks` ranks, [`MIN_COLUMNS_PER_RANK`].
    pub fn ranks(ranks: usize) -> Self {
        Self::new(ranks, MIN_COLUMNS_PER_RANK)
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShapeKind {
    Circle,
    Ellipse,
}

impl ShapeKind {
    /// The name used in scene files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Circle => "circle",
            Self::Ellipse => "ellipse",
        }
    }
}

/// What a particle was declared as, for logs and output metadata.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParticleInfo {
    pub kind: ShapeKind,
    /// Semi-axes in the body frame, metres (both the radius for a circle).
    pub semi_axes: [f64; 2],
}

/// Time stepping limits, SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeParams {
    /// End time, s.
    pub end: f64,
    /// The user's cap on the step, s; infinite when the scene sets none.
    pub max_step: f64,
    /// Largest particle displacement per step, in grid cells.
    pub max_displacement: f64,
    /// Largest particle rotation per step, radians.
    pub max_rotation: f64,
    /// Local error tolerance per step, metres (default 5e-2 of a cell).
    pub tolerance: f64,
    /// Advective Courant number bound `max|u| Δt/h` of Navier–Stokes mode, in (0, 1].
    pub cfl: f64,
    /// The time-stepping scheme.
    pub scheme: TimeScheme,
}

/// The scene's `[time] scheme` (docs/dynamics.md compares them).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimeScheme {
    /// Variable-step second-order Adams–Bashforth, one evaluation per step (the default).
    Adams,
    /// Heun's method, two evaluations per step.
    Heun,
    /// The Bogacki–Shampine 3(2) pair, three evaluations per step.
    BogackiShampine,
}

/// What is written, and where.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputParams {
    /// Output directory (relative paths are relative to the working directory).
    pub directory: PathBuf,
    /// Interval between outputs, s.
    pub every: f64,
    /// Interval between checkpoints, s; `None`: no checkpoints.
    pub checkpoint_every: Option<f64>,
    /// Whether grid fields (φ, |E|, u, v, p) are written; particle data always is.
    pub fields: bool,
    /// Whether PNG snapshots are drawn.
    pub png: bool,
}

/// Short-range particle–particle repulsion acting when a surface gap falls below `range`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RepulsionParams {
    /// Force scale, N/m (0 switches the repulsion off).
    pub strength: f64,
    /// Gap below which it acts, metres.
    pub range: f64,
}

/// Iterative solver controls.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverParams {
    /// Relative residual at which the electric solve stops.
    pub electric_tolerance: f64,
    /// Relative residual at which the Stokes / rigid-body solves stop.
    pub fluid_tolerance: f64,
    /// Iteration cap of each Krylov solve.
    pub max_iterations: usize,
    /// GMRES restart length of the electric interface system: it keeps at most this many
    /// basis vectors, each with a grid field.
    pub electric_restart: usize,
    /// GMRES restart length of the rigid-body constraint system (vectors of two numbers per
    /// marker and three per particle).
    pub fluid_restart: usize,
}

/// A validated scene, SI units throughout.
#[derive(Debug, Clone)]
pub struct Scene {
    pub grid: Grid,
    pub electric: ElectricParams,
    pub fluid: FluidParams,
    /// `[fluid] coupling`: how the rigid particles enter the flow.
    pub coupling: HydroMethod,
    pub particles: Vec<Particle>,
    /// One entry per particle, same order.
    pub info: Vec<ParticleInfo>,
    pub time: TimeParams,
    pub output: OutputParams,
    pub repulsion: RepulsionParams,
    pub solver: SolverParams,
    /// The scene text as read, kept for output metadata and restarts.
    pub text: String,
    /// Where the text came from (a path or [`DEFAULT_SOURCE`]).
    pub source: String,
}

impl Scene {
    /// Parses and validates `text`; `source` names it in error reports.
    pub fn from_toml(text: &str, source: &str, limits: &Limits) -> Result<Scene, SceneErrors> {
        let mut errors = Vec::new();
        let scene = read::read(text, &mut errors)
            .and_then(|(raw, lines)| validate::validate(&raw, &lines, limits, &mut errors));
        match scene {
            Some(mut s) if errors.is_empty() => {
                s.text = text.to_string();
                s.source = source.to_string();
                Ok(s)
            }
            _ => {
                // File order; problems without a line (missing sections) last.
                errors.sort_by_key(|e| e.line.unwrap_or(usize::MAX));
                Err(SceneErrors {
                    source: source.to_string(),
                    errors,
                })
            }
        }
    }

    /// The embedded default scene.
    pub fn default_scene(limits: &Limits) -> Result<Scene, SceneErrors> {
        Self::from_toml(DEFAULT_SCENE, DEFAULT_SOURCE, limits)
    }

    /// Reads and validates the scene file at `path`.
    pub fn load(path: &Path, limits: &Limits) -> Result<Scene, SceneErrors> {
        let source = path.display().to_string();
        let text = read_text(path).map_err(|message| SceneErrors {
            source: source.clone(),
            errors: vec![SceneError::new("", None, message)],
        })?;
        Self::from_toml(&text, &source, limits)
    }

    /// Smallest surface gap between any two particles, metres (`None` with fewer than two).
    pub fn min_gap(&self) -> Option<f64> {
        crate::geometry::min_gap(&self.particles)
    }
}

/// Reads a scene file as UTF-8 text, with a message fit for the user on failure.
pub fn read_text(path: &Path) -> Result<String, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read scene file: {e}"))?;
    String::from_utf8(bytes).map_err(|e| {
        format!(
            "scene file is not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        )
    })
}

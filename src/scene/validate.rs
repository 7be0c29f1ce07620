//! [`RawScene`] → [`Scene`]: required keys, ranges, units, geometry, resolution, ranks.
//!
//! Lengths µm → m, angles degrees → radians. Every problem is reported with its key path;
//! checks that need other keys (particles against the grid, pairs of particles) run only on
//! the parts that passed their own checks, so one mistake does not cascade into many.

use super::checker::{Checker, UM};
use super::error::SceneError;
use super::particles::particles;
use super::raw::*;
use super::read::Lines;
use super::{Limits, OutputParams, RepulsionParams, Scene, SolverParams, TimeParams, TimeScheme};
use crate::grid::Grid;
use crate::physics::electrostatics::resolution::MIN_GAP_CELLS;
use crate::physics::hydrodynamics::HydroMethod;
use crate::physics::{check_conductivity, ElectricParams, FluidModel, FluidParams, NetFlux};
use decomposition::Partition;

/// Largest cell count per axis; whether the grid fits in memory is the memory estimate's
/// business (`app::memory`), checked before anything is allocated.
pub const MAX_CELLS: i64 = 1 << 20;
/// Fewest cell rows: the Fourier Stokes solve couples two rows at least.
pub const MIN_ROWS: i64 = 2;
/// Relative round-off allowed between the x and y cell sizes.
const SQUARE_TOLERANCE: f64 = 1e-9;
/// Domain sides, µm: 1 nm to 1 m, the scales of a continuum electrokinetic model.
pub const DOMAIN_UM: (f64, f64) = (1e-3, 1e6);
/// Largest electrode potential magnitude, V: forces go as V², and far beyond it the Poisson
/// data overflows.
pub const MAX_POTENTIAL: f64 = 1e9;
/// Most output and checkpoint times in a run: file names carry 6 digits, and every output's
/// particle states stay in memory for the summary.
pub const MAX_OUTPUTS: f64 = 1e6;
/// Most time steps a run may need at its largest step: beyond 1e9 steps `t + Δt` no longer
/// advances `t` (a step of 1e-9 of the largest is the smallest the stepper takes).
pub const MAX_STEPS: f64 = 1e9;
/// Tightest solver tolerance: below it double-precision round-off is the floor (measured
/// at 64²: 1e-16 was out of reach of both solves, 1e-13 converged).
pub const MIN_TOLERANCE: f64 = 1e-13;
/// Iteration cap of a Krylov solve: counts are grid-independent (3–42 measured), so a solve
/// that needs more than this has failed.
pub const MAX_ITERATIONS: i64 = 10_000;
/// Longest GMRES restart length: modified Gram–Schmidt keeps a basis orthogonal to a few
/// hundred vectors, and each electric vector is a whole grid field.
pub const MAX_RESTART: i64 = 1000;
/// Highest `[electric] frequency`, Hz: far above any DEP experiment (up to ~1e9 Hz), and
/// where the quasi-static limit of a 100 µm cell (wavelength ≫ cell) still holds.
pub const MAX_FREQUENCY: f64 = 1e11;
/// Default relative tolerance of the electric interface system. With
/// [`DEFAULT_FLUID_TOLERANCE`], case 2c to 5 s at 256² moves by at most 1.4e-4 of the
/// distance travelled and 0.0004° from its run at 1e-7 / 1e-8, 8 times less than that run's
/// largest deviation from its quarter-step reference (docs/performance.md, "Solver
/// tolerances and warm starts matched to the step").
pub const DEFAULT_ELECTRIC_TOLERANCE: f64 = 1e-5;
/// Default relative tolerance of the rigid-body constraint system (each Stokes solve goes
/// 100x tighter).
pub const DEFAULT_FLUID_TOLERANCE: f64 = 1e-6;
/// Default GMRES restart length of the electric interface system (each basis vector holds
/// a grid field; cold solves of the paper's cases take 5–9 iterations, of 256 particles 11).
pub const DEFAULT_ELECTRIC_RESTART: i64 = 12;
/// Default GMRES restart length of the rigid-body constraint system (basis vectors of two
/// numbers per marker; 15–42 iterations measured, 1024 bodies included).
pub const DEFAULT_FLUID_RESTART: i64 = 60;

pub fn validate(
    raw: &RawScene,
    lines: &Lines,
    limits: &Limits,
    errors: &mut Vec<SceneError>,
) -> Option<Scene> {
    let mut c = Checker::new(lines, errors);
    let grid = domain(&mut c, raw.domain.as_ref(), limits);
    let electric = electric(&mut c, raw.electric.as_ref());
    let fluid = fluid(&mut c, raw.fluid.as_ref());
    // The particles' AC rules follow the frequency as written (its own errors are reported
    // under `electric.frequency`).
    let ac = raw
        .electric
        .as_ref()
        .and_then(|e| e.frequency)
        .is_some_and(|f| f > 0.0);
    let (particles, info) = particles(&mut c, raw.particles.as_deref().unwrap_or(&[]), &grid, ac);
    let time = time(&mut c, raw.time.as_ref(), grid.as_ref());
    let output = output(&mut c, raw.output.as_ref());
    let (time, output) = match (time, output) {
        (Some(t), Some(o)) if counts(&mut c, &t, &o) => (Some(t), Some(o)),
        (Some(_), Some(_)) => (None, None),
        other => other,
    };
    let repulsion = repulsion(&mut c, raw.repulsion.as_ref(), grid.as_ref());
    let solver = solver(&mut c, raw.solver.as_ref());
    Some(Scene {
        grid: grid?,
        electric: electric?,
        fluid: fluid?,
        coupling: coupling(raw.fluid.as_ref()),
        particles: particles?,
        info,
        time: time?,
        output: output?,
        repulsion: repulsion?,
        solver: solver?,
        text: String::new(),
        source: String::new(),
    })
}

fn domain(c: &mut Checker, d: Option<&RawDomain>, limits: &Limits) -> Option<Grid> {
    let empty = RawDomain::default();
    let d = d.unwrap_or(&empty);
    let side = |c: &mut Checker, key: &str, v: Option<f64>| {
        let v = c.positive_or(key, v, 150.0, " µm")?;
        if v < DOMAIN_UM.0 {
            c.err(
                key,
                format!("must be at least {} µm (1 nm), got {v} µm", DOMAIN_UM.0),
            );
            return None;
        }
        c.at_most(key, v, DOMAIN_UM.1, " µm", "1 m")
    };
    let width = side(c, "domain.width", d.width);
    let height = side(c, "domain.height", d.height);
    let cells = c.required(
        "domain.cells",
        d.cells.as_deref(),
        "cells in x and y, e.g. [256, 256]",
    );
    let cells = cells
        .and_then(|v| c.two("domain.cells", v))
        .and_then(|[nx, ny]| {
            let mut ok = true;
            for (n, axis) in [(nx, "x"), (ny, "y")] {
                if n <= 0 {
                    c.err(
                        "domain.cells",
                        format!("cells in {axis} must be positive, got {n}"),
                    );
                    ok = false;
                } else if axis == "y" && n < MIN_ROWS {
                    c.err(
                        "domain.cells",
                        format!("{n} cell in y: the Stokes solve needs at least {MIN_ROWS} rows"),
                    );
                    ok = false;
                } else if axis == "x" && (n as usize) < limits.min_columns {
                    c.err(
                        "domain.cells",
                        format!(
                            "{n} cells in x: every rank needs at least {} columns (the electric \
                             solver's stencil reach)",
                            limits.min_columns
                        ),
                    );
                    ok = false;
                } else if n > MAX_CELLS {
                    c.err(
                        "domain.cells",
                        format!("{n} cells in {axis} is more than the supported {MAX_CELLS}"),
                    );
                    ok = false;
                }
            }
            ok.then_some((nx as usize, ny as usize))
        });
    let (width, height, (nx, ny)) = (width?, height?, cells?);
    let (hx, hy) = (width / nx as f64, height / ny as f64);
    if (hx - hy).abs() > SQUARE_TOLERANCE * hx.max(hy) {
        c.err(
            "domain.cells",
            format!(
                "cells must be square: width/nx = {width}/{nx} = {hx} µm but height/ny = \
                 {height}/{ny} = {hy} µm; choose cells in proportion to [width, height]"
            ),
        );
        return None;
    }
    if let Err(e) = Partition::new(nx, limits.ranks, limits.min_columns) {
        c.err("domain.cells", e.to_string());
        return None;
    }
    if let Err(e) = crate::solvers::multigrid::check_coarsening(nx, ny) {
        c.err("domain.cells", e.to_string());
        return None;
    }
    Some(Grid::new(width * UM, height * UM, nx, ny))
}

fn electric(c: &mut Checker, e: Option<&RawElectric>) -> Option<ElectricParams> {
    let empty = RawElectric::default();
    let e = e.unwrap_or(&empty);
    let potential = |c: &mut Checker, key: &str, v: f64| {
        let v = c.finite(key, v)?;
        if v.abs() <= MAX_POTENTIAL {
            Some(v)
        } else {
            c.err(
                key,
                format!(
                    "must lie within ±{MAX_POTENTIAL:e} V (forces go as the square of the \
                     potential), got {v} V"
                ),
            );
            None
        }
    };
    let left = potential(
        c,
        "electric.left_potential",
        e.left_potential.unwrap_or(-0.5),
    );
    let right = potential(
        c,
        "electric.right_potential",
        e.right_potential.unwrap_or(0.5),
    );
    let frequency = match e.frequency.unwrap_or(0.0) {
        f if f.is_finite() && (0.0..=MAX_FREQUENCY).contains(&f) => Some(f),
        f => {
            c.err(
                "electric.frequency",
                format!(
                    "must be 0 (DC) or a positive frequency up to {MAX_FREQUENCY:e} Hz (the \
                     quasi-static limit of a micrometre-scale cell), got {f} Hz"
                ),
            );
            None
        }
    };
    // Rms potentials of a sinusoid are 1/√2 of its amplitude; the solver takes amplitudes.
    let scale = match (e.potentials, frequency) {
        (Some(RawPotentials::Rms), Some(f)) if f > 0.0 => Some(std::f64::consts::SQRT_2),
        (Some(RawPotentials::Rms), Some(_)) => {
            c.err(
                "electric.potentials",
                "\"rms\" describes an AC field: set electric.frequency > 0, or drop the key",
            );
            None
        }
        _ => Some(1.0),
    };
    let (left, right, frequency, scale) = (left?, right?, frequency?, scale?);
    Some(ElectricParams::dc(scale * left, scale * right).at_frequency(frequency))
}

fn fluid(c: &mut Checker, f: Option<&RawFluid>) -> Option<FluidParams> {
    let empty = RawFluid::default();
    let f = f.unwrap_or(&empty);
    let w = FluidParams::water();
    let sigma = c.rule(
        "fluid.conductivity",
        f.conductivity.unwrap_or(w.conductivity),
        check_conductivity,
    );
    let eps = c.positive_or(
        "fluid.relative_permittivity",
        f.relative_permittivity,
        w.relative_permittivity,
        "",
    );
    let mu = c.positive_or("fluid.viscosity", f.viscosity, w.viscosity, " Pa s");
    let rho = c.positive_or("fluid.density", f.density, w.density, " kg/m^3");
    let model = match f.model.unwrap_or(RawModel::Auto) {
        RawModel::Stokes => FluidModel::Stokes,
        RawModel::NavierStokes => FluidModel::NavierStokes,
        RawModel::Auto => FluidModel::Auto,
    };
    let net_flux = match f.net_flux.unwrap_or(RawNetFlux::Free) {
        RawNetFlux::Free => NetFlux::Free,
        RawNetFlux::Zero => NetFlux::Zero,
    };
    Some(
        FluidParams::new(sigma?, eps?, mu?, rho?)
            .with_model(model)
            .with_net_flux(net_flux),
    )
}

/// `[fluid] coupling`, the interface method by default: second order against body-fitted
/// references where the multiblob method stalls at 1e-4 … 1e-3 (docs/hydrodynamics.md §10,
/// §11), as fast per evaluation on the scenes measured (0.86–1.01x), and distributed by
/// control point and body like the multiblob one. The multiblob method stays, as the paper's.
fn coupling(f: Option<&RawFluid>) -> HydroMethod {
    match f.and_then(|f| f.coupling) {
        Some(RawCoupling::Interface) | None => HydroMethod::Interface,
        Some(RawCoupling::Multiblob) => HydroMethod::Multiblob,
    }
}

/// Default local error tolerance per step, in cells.
pub const DEFAULT_TOLERANCE_CELLS: f64 = 5e-2;

/// Default displacement bound per step, in cells. It is the step control that keeps case 2c
/// within 0.1° of a quarter-step reference when the steps are free (no field outputs): there
/// 1, 1.5 and 2 cells give 0.11°, 0.19° and 0.20°, and a tighter error tolerance in its
/// place costs more evaluations for the same accuracy (docs/dynamics.md).
pub const DEFAULT_DISPLACEMENT_CELLS: f64 = 0.5;

fn time(c: &mut Checker, t: Option<&RawTime>, grid: Option<&Grid>) -> Option<TimeParams> {
    let h = grid.map(|g| g.h);
    let empty = RawTime::default();
    let t = t.unwrap_or(&empty);
    let end = c.positive_or("time.end", t.end, 5.0, " s");
    // No cap unless the scene sets one: the error control and the bounds set the steps.
    let max_step = match t.max_step {
        Some(v) => c.positive("time.max_step", v, " s"),
        None => Some(f64::INFINITY),
    };
    let disp = c.positive_or(
        "time.max_displacement",
        t.max_displacement,
        DEFAULT_DISPLACEMENT_CELLS,
        " cells",
    );
    // A large displacement, rotation or tolerance bound is allowed: it switches that
    // control off (the convergence tests step at a fixed size that way).
    let rot = c.positive_or("time.max_rotation", t.max_rotation, 2.0, " degrees");
    let cfl = c.positive_or("time.cfl", t.cfl, 0.5, "");
    let cfl = match cfl {
        Some(v) if v > 1.0 => {
            c.err(
                "time.cfl",
                format!("must not exceed 1 (explicit advection), got {v}"),
            );
            None
        }
        v => v,
    };
    let tolerance = match t.tolerance {
        Some(v) => c.positive("time.tolerance", v, " µm").map(|v| v * UM),
        // Unknown while the domain is invalid (then no scene is built).
        None => Some(h.map_or(0.0, |h| DEFAULT_TOLERANCE_CELLS * h)),
    };
    Some(TimeParams {
        end: end?,
        max_step: max_step?,
        max_displacement: disp?,
        max_rotation: rot?.to_radians(),
        tolerance: tolerance?,
        cfl: cfl?,
        scheme: match t.scheme.unwrap_or(RawScheme::Adams) {
            RawScheme::Adams => TimeScheme::Adams,
            RawScheme::Heun => TimeScheme::Heun,
            RawScheme::BogackiShampine => TimeScheme::BogackiShampine,
        },
    })
}

/// What `[time]` and `[output]` ask for together stays countable: at most [`MAX_STEPS`]
/// steps of `max_step` and [`MAX_OUTPUTS`] output and checkpoint times.
fn counts(c: &mut Checker, t: &TimeParams, o: &OutputParams) -> bool {
    let mut ok = true;
    let mut bound = |c: &mut Checker, key: &str, every: f64, max: f64, what: &str| {
        let n = t.end / every;
        if n > max {
            c.err(
                key,
                format!(
                    "{every} s asks for {n:.3e} {what} up to time.end = {} s, more than the \
                     {max:e} a run can take; raise it to at least {:e} s",
                    t.end,
                    t.end / max
                ),
            );
            ok = false;
        }
    };
    bound(c, "time.max_step", t.max_step, MAX_STEPS, "steps");
    bound(c, "output.every", o.every, MAX_OUTPUTS, "outputs");
    if let Some(k) = o.checkpoint_every {
        bound(c, "output.checkpoint_every", k, MAX_OUTPUTS, "checkpoints");
    }
    ok
}

fn output(c: &mut Checker, o: Option<&RawOutput>) -> Option<OutputParams> {
    let empty = RawOutput::default();
    let o = o.unwrap_or(&empty);
    let dir = o.directory.clone().unwrap_or_else(|| "out".to_string());
    let dir = if dir.trim().is_empty() {
        c.err("output.directory", "must not be empty");
        None
    } else {
        Some(dir)
    };
    let every = c.positive_or("output.every", o.every, 0.1, " s");
    // Absent: no checkpoints; present: must be valid.
    let checkpoint_every = match o.checkpoint_every {
        Some(v) => Some(c.positive("output.checkpoint_every", v, " s")?),
        None => None,
    };
    Some(OutputParams {
        directory: dir?.into(),
        every: every?,
        checkpoint_every,
        fields: o.fields.unwrap_or(true),
        png: o.png.unwrap_or(true),
    })
}

fn repulsion(
    c: &mut Checker,
    r: Option<&RawRepulsion>,
    grid: Option<&Grid>,
) -> Option<RepulsionParams> {
    let h = grid.map(|g| g.h);
    let empty = RawRepulsion::default();
    let r = r.unwrap_or(&empty);
    let strength = c
        .finite("repulsion.strength", r.strength.unwrap_or(1e-5))
        .and_then(|s| {
            if s >= 0.0 {
                Some(s)
            } else {
                c.err(
                    "repulsion.strength",
                    format!("must not be negative, got {s} N/m"),
                );
                None
            }
        });
    let range = match r.range {
        Some(v) => c
            .positive("repulsion.range", v, " µm")
            .and_then(|v| range_beyond_solver_gap(c, v, h))
            .map(|v| v * UM),
        // Four grid cells: the electric solver needs gaps of at least 2 cells between particles
        // and 3 to the walls, so the repulsion must hold them off before that. Unknown while
        // the domain is invalid (then no scene is built).
        None => Some(h.map_or(0.0, |h| 4.0 * h)),
    };
    Some(RepulsionParams {
        strength: strength?,
        range: range?,
    })
}

/// A repulsion range (µm) of at most 2 cells lets a pair reach a gap the electric solver
/// refuses (docs/dynamics.md). Not checked while the domain is invalid.
fn range_beyond_solver_gap(c: &mut Checker, v: f64, h: Option<f64>) -> Option<f64> {
    let Some(h) = h else { return Some(v) };
    let cells = v * UM / h;
    if cells > MIN_GAP_CELLS {
        Some(v)
    } else {
        c.err(
            "repulsion.range",
            format!(
                "{v} µm is {cells:.3} cells of {:.4} µm; it must exceed {MIN_GAP_CELLS} \
                 cells ({:.4} µm): the electric solver refuses particles closer than \
                 {MIN_GAP_CELLS} cells, so a shorter repulsion range lets a pair reach \
                 such a gap",
                h / UM,
                MIN_GAP_CELLS * h / UM
            ),
        );
        None
    }
}

fn solver(c: &mut Checker, s: Option<&RawSolver>) -> Option<SolverParams> {
    let empty = RawSolver::default();
    let s = s.unwrap_or(&empty);
    let tolerance = |c: &mut Checker, key: &str, v: Option<f64>, default: f64| {
        let v = c.finite(key, v.unwrap_or(default))?;
        if (MIN_TOLERANCE..1.0).contains(&v) {
            Some(v)
        } else {
            c.err(
                key,
                format!(
                    "must lie in [{MIN_TOLERANCE:e}, 1) (below {MIN_TOLERANCE:e} round-off is \
                     the floor), got {v}"
                ),
            );
            None
        }
    };
    let et = tolerance(
        c,
        "solver.electric_tolerance",
        s.electric_tolerance,
        DEFAULT_ELECTRIC_TOLERANCE,
    );
    let ft = tolerance(
        c,
        "solver.fluid_tolerance",
        s.fluid_tolerance,
        DEFAULT_FLUID_TOLERANCE,
    );
    let it = c.count(
        "solver.max_iterations",
        s.max_iterations.unwrap_or(500),
        (1, MAX_ITERATIONS),
        "iteration counts do not grow with the grid: a solve that needs more has failed",
    );
    let restart = |c: &mut Checker, key: &str, v: Option<i64>, default: i64| {
        c.count(
            key,
            v.unwrap_or(default),
            (1, MAX_RESTART),
            "a GMRES basis loses its orthogonality long before",
        )
    };
    let er = restart(
        c,
        "solver.electric_restart",
        s.electric_restart,
        DEFAULT_ELECTRIC_RESTART,
    );
    let fr = restart(
        c,
        "solver.fluid_restart",
        s.fluid_restart,
        DEFAULT_FLUID_RESTART,
    );
    Some(SolverParams {
        electric_tolerance: et?,
        fluid_tolerance: ft?,
        max_iterations: it?,
        electric_restart: er?,
        fluid_restart: fr?,
    })
}

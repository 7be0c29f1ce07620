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
use crate::physics::{check_conductivity, ElectricParams, FluidModel, FluidParams, NetFlux};
use decomposition::Partition;

/// Largest cell count per axis (memory, not numerics, is the limit).
pub const MAX_CELLS: i64 = 1 << 20;
/// Relative round-off allowed between the x and y cell sizes.
const SQUARE_TOLERANCE: f64 = 1e-9;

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
    let (particles, info) = particles(&mut c, raw.particles.as_deref().unwrap_or(&[]), &grid);
    let h = grid.as_ref().map(|g| g.h);
    let time = time(&mut c, raw.time.as_ref(), h);
    let output = output(&mut c, raw.output.as_ref());
    let repulsion = repulsion(&mut c, raw.repulsion.as_ref(), h);
    let solver = solver(&mut c, raw.solver.as_ref());
    Some(Scene {
        grid: grid?,
        electric: electric?,
        fluid: fluid?,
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
    let width = c.positive_or("domain.width", d.width, 150.0, " µm");
    let height = c.positive_or("domain.height", d.height, 150.0, " µm");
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
    let left = c.finite("electric.left_potential", e.left_potential.unwrap_or(-0.5));
    let right = c.finite("electric.right_potential", e.right_potential.unwrap_or(0.5));
    Some(ElectricParams {
        left_potential: left?,
        right_potential: right?,
    })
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

/// Default local error tolerance per step, in cells.
pub const DEFAULT_TOLERANCE_CELLS: f64 = 5e-2;

fn time(c: &mut Checker, t: Option<&RawTime>, h: Option<f64>) -> Option<TimeParams> {
    let empty = RawTime::default();
    let t = t.unwrap_or(&empty);
    let end = c.positive_or("time.end", t.end, 5.0, " s");
    // No cap unless the scene sets one: the error control and the bounds set the steps.
    let max_step = match t.max_step {
        Some(v) => c.positive("time.max_step", v, " s"),
        None => Some(f64::INFINITY),
    };
    let disp = c.positive_or("time.max_displacement", t.max_displacement, 0.5, " cells");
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

fn repulsion(c: &mut Checker, r: Option<&RawRepulsion>, h: Option<f64>) -> Option<RepulsionParams> {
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
        if v > 0.0 && v < 1.0 {
            Some(v)
        } else {
            c.err(key, format!("must lie strictly between 0 and 1, got {v}"));
            None
        }
    };
    let et = tolerance(c, "solver.electric_tolerance", s.electric_tolerance, 1e-7);
    let ft = tolerance(c, "solver.fluid_tolerance", s.fluid_tolerance, 1e-8);
    let it = match s.max_iterations.unwrap_or(500) {
        n if n > 0 => Some(n as usize),
        n => {
            c.err(
                "solver.max_iterations",
                format!("must be positive, got {n}"),
            );
            None
        }
    };
    Some(SolverParams {
        electric_tolerance: et?,
        fluid_tolerance: ft?,
        max_iterations: it?,
    })
}

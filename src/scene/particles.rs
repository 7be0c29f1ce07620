//! Validation of `[[particles]]`: own keys, placement in the domain, grid resolution, overlaps.
//!
//! A particle whose shape, size and centre are valid takes part in the placement and overlap
//! checks even if another of its keys (its conductivity, say) is wrong, so that one file
//! reports all of its problems; the scene is built only if every check passed.

use super::checker::{Checker, UM};
use super::raw::{RawParticle, RawShape};
use super::{ParticleInfo, ShapeKind};
use crate::geometry::{Circle, Ellipse, Pose, Shape};
use crate::grid::Grid;
use crate::physics::electrostatics::resolution::{
    MIN_GAP_CELLS, MIN_HALF_WIDTH_CELLS, MIN_WALL_CELLS,
};
use crate::physics::{check_ac_conductivity, check_conductivity, Particle};
use std::sync::Arc;

/// Fewest cells across a particle's smallest semi-axis, the scene's own rule: twice the least
/// the electric solver accepts ([`MIN_HALF_WIDTH_CELLS`]).
pub const MIN_CELLS_ACROSS: f64 = 2.0 * MIN_HALF_WIDTH_CELLS;

/// A particle's geometry, if its shape, size and centre are valid, and whether all its keys are.
type Checked = (Option<(Particle, ParticleInfo)>, bool);

fn key(i: usize, k: &str) -> String {
    format!("particles[{i}].{k}")
}

/// Semi-axes in µm from `shape` and `radius` / `semi_axes`, or `None` with the reason
/// reported. Each size key present is checked even when `shape` is missing or conflicts.
fn semi_axes(
    c: &mut Checker,
    i: usize,
    shape: Option<RawShape>,
    p: &RawParticle,
) -> Option<[f64; 2]> {
    let radius = p
        .radius
        .and_then(|r| c.positive(&key(i, "radius"), r, " µm"));
    let axes = p.semi_axes.as_deref().and_then(|s| {
        let [a, b] = c.finite_pair(&key(i, "semi_axes"), s)?;
        if a > 0.0 && b > 0.0 {
            Some([a, b])
        } else {
            c.err(
                &key(i, "semi_axes"),
                format!("degenerate ellipse: both semi-axes must be positive, got [{a}, {b}] µm"),
            );
            None
        }
    });
    match shape? {
        RawShape::Circle => {
            if p.semi_axes.is_some() {
                c.err(
                    &key(i, "semi_axes"),
                    "a circle takes `radius`, not `semi_axes`",
                );
                return None;
            }
            c.required(&key(i, "radius"), p.radius, "circle radius in µm");
            radius.map(|r| [r, r])
        }
        RawShape::Ellipse => {
            if p.radius.is_some() {
                c.err(
                    &key(i, "radius"),
                    "an ellipse takes `semi_axes`, not `radius`",
                );
                return None;
            }
            c.required(&key(i, "semi_axes"), p.semi_axes.as_ref(), "[a, b] in µm");
            axes
        }
    }
}

/// Largest orientation angle magnitude, degrees (a turn either way; larger values only lose
/// precision).
pub const MAX_ANGLE_DEG: f64 = 360.0;

fn particle(c: &mut Checker, i: usize, p: &RawParticle, grid: Option<&Grid>, ac: bool) -> Checked {
    let shape = c.required(&key(i, "shape"), p.shape, "\"circle\" or \"ellipse\"");
    let axes = semi_axes(c, i, shape, p);
    let angle = c
        .finite(&key(i, "angle"), p.angle.unwrap_or(0.0))
        .and_then(|a| {
            if a.abs() <= MAX_ANGLE_DEG {
                Some(a)
            } else {
                c.err(
                    &key(i, "angle"),
                    format!(
                        "must lie within ±{MAX_ANGLE_DEG} degrees (a turn either way), got {a}"
                    ),
                );
                None
            }
        });
    let center = c
        .required(&key(i, "center"), p.center.as_deref(), "[x, y] in µm")
        .and_then(|v| c.finite_pair(&key(i, "center"), v));
    // In AC a pure dielectric (σ = 0) has the admittivity iωε_0ε_r.
    let sigma = c
        .required(&key(i, "conductivity"), p.conductivity, "S/m")
        .and_then(|s| {
            if ac {
                c.rule(&key(i, "conductivity"), s, check_ac_conductivity)
            } else {
                c.rule(&key(i, "conductivity"), s, check_conductivity)
            }
        });
    let eps = match p.relative_permittivity {
        Some(e) => c.positive(&key(i, "relative_permittivity"), e, ""),
        None if ac => c.required(
            &key(i, "relative_permittivity"),
            None,
            "a relative permittivity (electric.frequency > 0 makes the field AC)",
        ),
        None => Some(0.0),
    };
    let force = match p.external_force.as_deref() {
        Some(f) => c.finite_pair(&key(i, "external_force"), f),
        None => Some([0.0; 2]),
    };
    let torque = c.finite(&key(i, "external_torque"), p.external_torque.unwrap_or(0.0));
    let mut ok = shape.is_some()
        && axes.is_some()
        && angle.is_some()
        && center.is_some()
        && sigma.is_some()
        && eps.is_some()
        && force.is_some()
        && torque.is_some();
    let center = center.map(|[x, y]| [x * UM, y * UM]);
    if let (Some(g), Some(x)) = (grid, center) {
        if !inside(c, i, x, g) {
            return (None, false);
        }
    }
    let (Some(shape), Some([a, b]), Some(angle), Some(center)) = (shape, axes, angle, center)
    else {
        return (None, false);
    };
    let (kind, body): (_, Arc<dyn Shape>) = match shape {
        RawShape::Circle => (ShapeKind::Circle, Arc::new(Circle::new(a * UM))),
        RawShape::Ellipse => (ShapeKind::Ellipse, Arc::new(Ellipse::new(a * UM, b * UM))),
    };
    // Placeholders only when `ok` is false, and then no scene is built.
    let particle = Particle::new(
        body,
        Pose::new(center, angle.to_radians()),
        sigma.unwrap_or(f64::NAN),
    )
    .with_permittivity(eps.unwrap_or(f64::NAN))
    .with_external_load(force.unwrap_or([0.0; 2]), torque.unwrap_or(0.0));
    let info = ParticleInfo {
        kind,
        semi_axes: [a * UM, b * UM],
    };
    if let Some(g) = grid {
        ok &= fits(c, i, &particle, &info, g);
    }
    (Some((particle, info)), ok)
}

fn inside(c: &mut Checker, i: usize, [x, y]: [f64; 2], g: &Grid) -> bool {
    let ok = x > 0.0 && x < g.width && y > 0.0 && y < g.height;
    if !ok {
        c.err(
            &key(i, "center"),
            format!(
                "center [{}, {}] µm is outside the domain [0, {}] x [0, {}] µm",
                x / UM,
                y / UM,
                g.width / UM,
                g.height / UM
            ),
        );
    }
    ok
}

/// Clear of the domain boundary, and resolved by the grid.
fn fits(c: &mut Checker, i: usize, p: &Particle, info: &ParticleInfo, g: &Grid) -> bool {
    let gaps = p.body.wall_gaps(g.width, g.height);
    let sides: Vec<(f64, &str)> = gaps
        .iter()
        .zip(["x = 0", "x = width", "y = 0", "y = height"])
        .map(|((gap, _), side)| (*gap, side))
        .collect();
    let crossed: Vec<String> = sides
        .iter()
        .filter(|(clearance, _)| *clearance <= 0.0)
        .map(|(clearance, side)| format!("{side} (by {} µm)", -clearance / UM))
        .collect();
    let mut ok = crossed.is_empty();
    if !ok {
        c.err(
            &key(i, "center"),
            format!(
                "particle crosses or touches the domain boundary at {}",
                crossed.join(", ")
            ),
        );
    } else {
        let least = MIN_WALL_CELLS * g.h;
        let near: Vec<String> = sides
            .iter()
            .filter(|(clearance, _)| *clearance < least)
            .map(|(clearance, side)| format!("{side} ({:.4} µm)", clearance / UM))
            .collect();
        if !near.is_empty() {
            c.err(
                &key(i, "center"),
                format!(
                    "particle comes closer to the domain boundary than {MIN_WALL_CELLS} \
                     grid cells ({} µm), the least clearance the electric solver resolves, at \
                     {}; move it or refine the grid",
                    least / UM,
                    near.join(", ")
                ),
            );
            ok = false;
        }
    }
    let cells = p.body.shape.min_half_width() / g.h;
    if cells < MIN_CELLS_ACROSS {
        let size_key = match info.kind {
            ShapeKind::Circle => "radius",
            ShapeKind::Ellipse => "semi_axes",
        };
        c.err(
            &key(i, size_key),
            format!(
                "particle too small for the grid: its smallest semi-axis {} µm spans {cells:.2} \
                 cells of {} µm, fewer than {MIN_CELLS_ACROSS}; use more cells or a larger particle",
                p.body.shape.min_half_width() / UM,
                g.h / UM
            ),
        );
        ok = false;
    }
    ok
}

/// All particles, or `None` if any check failed; with their descriptions.
pub(super) fn particles(
    c: &mut Checker,
    raw: &[RawParticle],
    grid: &Option<Grid>,
    ac: bool,
) -> (Option<Vec<Particle>>, Vec<ParticleInfo>) {
    let mut placed = Vec::new();
    let mut all_ok = true;
    for (i, rp) in raw.iter().enumerate() {
        let (geometry, ok) = particle(c, i, rp, grid.as_ref(), ac);
        all_ok &= ok;
        if let Some((p, info)) = geometry {
            placed.push((i, p, info));
        }
    }
    for (n, (i, pi, ii)) in placed.iter().enumerate() {
        for (j, pj, ij) in &placed[n + 1..] {
            // Bounding discs apart: no contact possible, skip the costly gap.
            let size = ii
                .semi_axes
                .iter()
                .chain(&ij.semi_axes)
                .fold(0.0, |m: f64, &s| m.max(s));
            // The electric solver needs this much fluid between two surfaces.
            let min_gap = grid.as_ref().map_or(0.0, |g| MIN_GAP_CELLS * g.h);
            if pi.body.gap_lower_bound(&pj.body) > (1e-9 * size).max(min_gap) {
                continue;
            }
            let g = pi.body.gap(&pj.body);
            if g.abs() <= 1e-9 * size {
                c.err(
                    &format!("particles[{j}]"),
                    format!("touches particles[{i}] (surface gap 0)"),
                );
                all_ok = false;
            } else if g < 0.0 {
                c.err(
                    &format!("particles[{j}]"),
                    format!(
                        "overlaps particles[{i}] (boundaries {:.4} µm deep into each other)",
                        -g / UM
                    ),
                );
                all_ok = false;
            } else if g < min_gap {
                c.err(
                    &format!("particles[{j}]"),
                    format!(
                        "is {:.4} µm from particles[{i}], closer than {} grid cells ({:.4} µm), \
                         the least gap the electric solver resolves; move it or refine the grid",
                        g / UM,
                        MIN_GAP_CELLS,
                        min_gap / UM
                    ),
                );
                all_ok = false;
            }
        }
    }
    let info = placed.iter().map(|(_, _, info)| *info).collect();
    let particles = all_ok.then(|| placed.into_iter().map(|(_, p, _)| p).collect());
    (particles, info)
}

//! What the electric solver needs of a scene on its grid, and the check of it: the rules
//! scene validation imports, so that a scene that passes validation is one the solver accepts.
//!
//! ```text
//!   smallest half-width of a particle   ≥ 1.5 h   (a least-squares fit on each side)
//!   particle boundary to the box walls  ≥ 3 h     (fit stencils of ~2.6 h inside the box)
//!   gap between two particle boundaries ≥ 2 h     (fits that see one interface only)
//! ```

use super::ElectricError;
use crate::grid::SlabGrid;
use crate::physics::{check_ac_conductivity, check_conductivity, Particle};

/// Fewest grid cells across a particle's smallest half-width.
pub const MIN_HALF_WIDTH_CELLS: f64 = 1.5;

/// Fewest grid cells between a particle boundary and the domain boundary.
pub const MIN_WALL_CELLS: f64 = 3.0;

/// Fewest grid cells between the boundaries of two particles.
pub const MIN_GAP_CELLS: f64 = 2.0;

/// Checks the particles against the grid: positive conductivity, resolved, inside the box
/// with room for the IIM stencils, and apart from each other.
pub fn validate(slab: &SlabGrid, particles: &[Particle]) -> Result<(), ElectricError> {
    validate_materials(particles, false)?;
    validate_resolution(slab, particles)
}

/// The materials' rules: DC needs σ > 0 ([`check_conductivity`]); AC (`ac`) allows σ = 0
/// and needs a positive, finite relative permittivity.
pub fn validate_materials(particles: &[Particle], ac: bool) -> Result<(), ElectricError> {
    for (k, p) in particles.iter().enumerate() {
        let sigma = if ac {
            check_ac_conductivity(p.conductivity).map_err(|e| e.to_string())
        } else {
            check_conductivity(p.conductivity).map_err(|e| e.to_string())
        };
        if let Err(e) = sigma {
            return Err(ElectricError::Input(format!(
                "particle {k}: conductivity {e}"
            )));
        }
        let eps = p.relative_permittivity;
        if ac && !(eps > 0.0 && eps.is_finite()) {
            return Err(ElectricError::Input(format!(
                "particle {k}: an AC field needs a positive, finite relative permittivity, got {eps}"
            )));
        }
    }
    Ok(())
}

/// The grid's rules: each particle resolved, inside the walls, and apart from the others.
pub fn validate_resolution(slab: &SlabGrid, particles: &[Particle]) -> Result<(), ElectricError> {
    let g = &slab.grid;
    let h = g.h;
    for (k, p) in particles.iter().enumerate() {
        let [cx, cy] = p.body.pose.center;
        if !(cx.is_finite() && cy.is_finite() && p.body.pose.angle.is_finite()) {
            return Err(ElectricError::Input(format!(
                "particle {k}: centre and angle must be finite, got ({cx}, {cy}), {}",
                p.body.pose.angle
            )));
        }
        let w = p.body.shape.min_half_width();
        if !(w.is_finite() && w >= MIN_HALF_WIDTH_CELLS * h) {
            return Err(ElectricError::Input(format!(
                "particle {k}: smallest half-width {w:e} m is below {MIN_HALF_WIDTH_CELLS} grid cells ({:e} m); refine the grid",
                MIN_HALF_WIDTH_CELLS * h
            )));
        }
        let clear = p.body.wall_clearance(g.width, g.height);
        if clear.is_nan() || clear < MIN_WALL_CELLS * h {
            return Err(ElectricError::Input(format!(
                "particle {k}: boundary comes within {clear:e} m of the box walls; it must stay {MIN_WALL_CELLS} grid cells ({:e} m) inside",
                MIN_WALL_CELLS * h
            )));
        }
    }
    for a in 0..particles.len() {
        for b in a + 1..particles.len() {
            let (pa, pb) = (&particles[a].body, &particles[b].body);
            // Bounding discs this far apart cannot be closer than the limit.
            if pa.gap_lower_bound(pb) >= MIN_GAP_CELLS * h {
                continue;
            }
            let gap = pa.gap(pb);
            if gap.is_nan() || gap < MIN_GAP_CELLS * h {
                return Err(ElectricError::Input(format!(
                    "particles {a} and {b} overlap or are closer than {MIN_GAP_CELLS} grid cells (gap {gap:e} m, {MIN_GAP_CELLS} h = {:e} m)",
                    MIN_GAP_CELLS * h
                )));
            }
        }
    }
    Ok(())
}

//! Analytic AC responses of a lone particle in a uniform field, the reference the AC solver is
//! checked against (docs/electric.md, "AC fields").
//!
//! A 2D ellipse with depolarisation factor `L` along a principal axis (`L = b/(a+b)` along the
//! semi-axis `a`, `L = ½` for a circle) in a uniform field `Ê₀` along that axis has, outside,
//! the potential of a line dipole whose strength is set by
//! ```text
//!   K_L(ω) = (σ*_p − σ*_f) / (2 (σ*_f + L (σ*_p − σ*_f))),   σ* = σ + iωε
//! ```
//! so that for a circle `K = (σ*_p − σ*_f)/(σ*_p + σ*_f)`, the 2D Clausius–Mossotti factor, and
//! `φ̂ = −Ê₀ r cos θ (1 − K a²/r²)` outside. The sign of `Re K_L` decides positive or
//! negative DEP; it vanishes at the crossover
//! ```text
//!   ω_c² = −Δσ (σ_f + L Δσ) / (Δε (ε_f + L Δε)),   Δσ = σ_p − σ_f, Δε = ε_p − ε_f
//! ```
//! (`L = ½`: `ω_c = √((σ_p² − σ_f²)/(ε_f² − ε_p²))`).

use super::properties::{admittivity, EPSILON_0};
use num_complex::Complex64;

/// `K_L(ω)` for admittivities `sp` (particle) and `sf` (fluid) and depolarisation factor `l`.
pub fn dipole_factor(sp: Complex64, sf: Complex64, l: f64) -> Complex64 {
    (sp - sf) / (2.0 * (sf + l * (sp - sf)))
}

/// The 2D Clausius–Mossotti factor of a circle, `(σ*_p − σ*_f)/(σ*_p + σ*_f)`.
pub fn clausius_mossotti(sp: Complex64, sf: Complex64) -> Complex64 {
    dipole_factor(sp, sf, 0.5)
}

/// Depolarisation factors of an ellipse of semi-axes `a` (body x) and `b` (body y):
/// `(b/(a+b), a/(a+b))`.
pub fn depolarisation(a: f64, b: f64) -> [f64; 2] {
    [b / (a + b), a / (a + b)]
}

/// A material: conductivity σ (S/m) and relative permittivity ε_r.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    pub conductivity: f64,
    pub relative_permittivity: f64,
}

impl Material {
    /// `σ + iωε_0ε_r` at frequency `f` (Hz).
    pub fn admittivity(&self, f: f64) -> Complex64 {
        admittivity(
            self.conductivity,
            self.relative_permittivity,
            std::f64::consts::TAU * f,
        )
    }
}

/// The materials of the AC verification (the tests, docs/electric.md §9).
pub mod reference {
    use super::Material;

    /// The fluid: 1e-4 S/m, ε_r 80.
    pub const FLUID: Material = Material {
        conductivity: 1e-4,
        relative_permittivity: 80.0,
    };
    /// A polystyrene-like bead (effective σ 1e-3 S/m, ε_r 2.5): positive DEP in [`FLUID`]
    /// below its crossover near 224 kHz, negative above.
    pub const BEAD: Material = Material {
        conductivity: 1e-3,
        relative_permittivity: 2.5,
    };
    /// A particle less conductive and less polarisable than [`FLUID`] (1e-5 S/m, ε_r 2.5):
    /// negative DEP at every frequency.
    pub const LESS_CONDUCTIVE: Material = Material {
        conductivity: 1e-5,
        relative_permittivity: 2.5,
    };
}

/// The crossover frequency (Hz) of `Re K_L` for a particle in a fluid, or `None` when
/// `Re K_L` keeps one sign at every frequency.
pub fn crossover(particle: Material, fluid: Material, l: f64) -> Option<f64> {
    let ds = particle.conductivity - fluid.conductivity;
    let de = EPSILON_0 * (particle.relative_permittivity - fluid.relative_permittivity);
    let ef = EPSILON_0 * fluid.relative_permittivity;
    let w2 = -ds * (fluid.conductivity + l * ds) / (de * (ef + l * de));
    (w2.is_finite() && w2 > 0.0).then(|| w2.sqrt() / std::f64::consts::TAU)
}

#[cfg(test)]
mod tests {
    use super::reference::{BEAD, FLUID};
    use super::*;

    #[test]
    fn circle_crossover_is_the_closed_form_and_zeroes_re_k() {
        let fc = crossover(BEAD, FLUID, 0.5).unwrap();
        let (sp, sf) = (BEAD.conductivity, FLUID.conductivity);
        let (ep, ef) = (2.5 * EPSILON_0, 80.0 * EPSILON_0);
        let closed = ((sp * sp - sf * sf) / (ef * ef - ep * ep)).sqrt() / std::f64::consts::TAU;
        assert!((fc - closed).abs() < 1e-12 * closed, "{fc} vs {closed}");
        // The issue's polystyrene-like bead crosses over near 224 kHz.
        assert!((fc / 224e3 - 1.0).abs() < 5e-3, "{fc}");
        let k = clausius_mossotti(BEAD.admittivity(fc), FLUID.admittivity(fc));
        assert!(k.re.abs() < 1e-12, "{k}");
        // Positive DEP below, negative above.
        let at = |f| clausius_mossotti(BEAD.admittivity(f), FLUID.admittivity(f)).re;
        assert!(at(0.5 * fc) > 0.0 && at(2.0 * fc) < 0.0);
    }

    #[test]
    fn limits_are_the_conductivity_and_permittivity_ratios() {
        let k0 = clausius_mossotti(BEAD.admittivity(1e-6), FLUID.admittivity(1e-6));
        assert!((k0.re - 9.0 / 11.0).abs() < 1e-12 && k0.im.abs() < 1e-9);
        let kinf = clausius_mossotti(BEAD.admittivity(1e15), FLUID.admittivity(1e15));
        assert!((kinf.re - (2.5 - 80.0) / 82.5).abs() < 1e-9);
    }

    #[test]
    fn ellipse_factors_reduce_to_the_circle_and_sum_to_one() {
        let [lx, ly] = depolarisation(9.0, 4.5);
        assert!((lx + ly - 1.0).abs() < 1e-15 && (lx - 1.0 / 3.0).abs() < 1e-15);
        let (sp, sf) = (BEAD.admittivity(1e5), FLUID.admittivity(1e5));
        let d = dipole_factor(sp, sf, 0.5) - clausius_mossotti(sp, sf);
        assert!(d.norm() < 1e-15);
        // Each axis crosses over where its own Re K_L vanishes.
        for l in [lx, ly] {
            let fc = crossover(BEAD, FLUID, l).unwrap();
            let k = dipole_factor(BEAD.admittivity(fc), FLUID.admittivity(fc), l);
            assert!(k.re.abs() < 1e-12 * k.norm(), "L = {l}: {k}");
        }
    }

    #[test]
    fn no_crossover_when_both_ratios_agree() {
        // More conductive and more polarisable than the fluid: positive DEP at every ω.
        let p = Material {
            conductivity: 1e-3,
            relative_permittivity: 100.0,
        };
        assert_eq!(crossover(p, FLUID, 0.5), None);
    }
}

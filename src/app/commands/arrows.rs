//! Maxwell-stress traction arrows for the snapshots, sized to the particles and kept outside
//! them.
//!
//! ```text
//!   length of an arrow = |T·n| / max |T·n| · ARROW_FRACTION · mean bounding radius
//!   T·n outward (T·n · n ≥ 0):  tail on the boundary, head away from it
//!   T·n inward:                 head on the boundary, tail outside
//! ```
//!
//! One scale for all particles, so that arrows compare across them; the longest is half a
//! typical particle radius, so that no arrow reaches across a particle or to its centre.

use crate::io::Arrow;
use crate::physics::electrostatics::mst::MarkerRecord;
use crate::physics::Particle;

/// Longest arrow, as a fraction of the particles' mean bounding radius.
pub const ARROW_FRACTION: f64 = 0.5;

/// Arrows (metres, already scaled) of every `stride`-th marker, and the longest one's length
/// (`0` when every traction is zero).
pub fn traction_arrows(
    particles: &[Particle],
    markers: &[MarkerRecord],
    stride: usize,
) -> (Vec<Arrow>, f64) {
    let norm = |v: [f64; 2]| v[0].hypot(v[1]);
    let picked: Vec<&MarkerRecord> = markers.iter().step_by(stride.max(1)).collect();
    let vmax = picked
        .iter()
        .map(|m| norm(m.traction))
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    if vmax == 0.0 || particles.is_empty() {
        return (Vec::new(), 0.0);
    }
    let radius = particles
        .iter()
        .map(|p| p.body.shape.bounding_radius())
        .sum::<f64>()
        / particles.len() as f64;
    let longest = ARROW_FRACTION * radius;
    let scale = longest / vmax;
    let arrows = picked
        .iter()
        .filter(|m| norm(m.traction).is_finite())
        .map(|m| {
            let v = [m.traction[0] * scale, m.traction[1] * scale];
            let outward = v[0] * m.normal[0] + v[1] * m.normal[1] >= 0.0;
            let at = if outward {
                m.position
            } else {
                [m.position[0] - v[0], m.position[1] - v[1]]
            };
            Arrow { at, vector: v }
        })
        .collect();
    (arrows, longest)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Markers on a circle of radius `r` at `c` with tractions `f(θ)`.
    fn ring(c: [f64; 2], r: f64, f: impl Fn(f64) -> [f64; 2]) -> Vec<MarkerRecord> {
        (0..64)
            .map(|k| {
                let t = std::f64::consts::TAU * k as f64 / 64.0;
                let n = [t.cos(), t.sin()];
                MarkerRecord {
                    particle: 0,
                    index: k,
                    position: [c[0] + r * n[0], c[1] + r * n[1]],
                    normal: n,
                    weight: r * std::f64::consts::TAU / 64.0,
                    field_fluid: [0.0; 2],
                    field_particle: [0.0; 2],
                    traction: f(t),
                }
            })
            .collect()
    }

    #[test]
    fn arrows_are_a_fraction_of_the_radius_and_stay_outside() {
        let (c, r) = ([50e-6, 40e-6], 9e-6);
        let p = Particle::circle(r, c, 1e-5);
        // Pulled out along x, pushed in along y, with a tangential part: a DEP traction's
        // shape, of magnitude 1e3 N/m² (any: the drawing scale is relative).
        let markers = ring(c, r, |t| {
            let (n, s) = ([t.cos(), t.sin()], (2.0 * t).cos());
            [1e3 * s * n[0] - 2e2 * n[1], 1e3 * s * n[1] + 2e2 * n[0]]
        });
        let (arrows, longest) = traction_arrows(std::slice::from_ref(&p), &markers, 1);
        assert_eq!(arrows.len(), 64);
        assert!((longest - 0.5 * r).abs() < 1e-18, "{longest}");
        let lengths: Vec<f64> = arrows
            .iter()
            .map(|a| a.vector[0].hypot(a.vector[1]))
            .collect();
        let max = lengths.iter().copied().fold(0.0, f64::max);
        assert!((max - longest).abs() < 1e-15, "{max} {longest}");
        let outside = |q: [f64; 2]| p.body.shape.level_set(p.body.pose.to_body(q)) >= -1e-12;
        for a in &arrows {
            let tip = [a.at[0] + a.vector[0], a.at[1] + a.vector[1]];
            assert!(outside(a.at) && outside(tip), "{a:?} enters the particle");
        }
        // Inward tractions end on the boundary: their heads touch it.
        let inward = arrows.iter().filter(|a| {
            let tip = [a.at[0] + a.vector[0], a.at[1] + a.vector[1]];
            ((tip[0] - c[0]).hypot(tip[1] - c[1]) - r).abs() < 1e-12
        });
        assert!(inward.count() >= 16);
        // No traction, no arrows.
        let none = ring(c, r, |_| [0.0; 2]);
        assert!(traction_arrows(&[p], &none, 4).0.is_empty());
    }
}

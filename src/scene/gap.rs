//! The surface gap between two placed shapes, for the overlap check.
//!
//! The gap itself is [`crate::geometry::contact`] (closed form for discs, two-sided sampled
//! projection otherwise); this module adds the pruned search over all pairs.

use crate::geometry::contact;
use crate::physics::Particle;

/// A lower bound on [`gap`] from the bounding discs: `|c_a − c_b| − R_a − R_b`.
pub fn gap_lower_bound(a: &Particle, b: &Particle) -> f64 {
    let (ca, cb) = (a.body.pose.center, b.body.pose.center);
    (ca[0] - cb[0]).hypot(ca[1] - cb[1])
        - a.body.shape.bounding_radius()
        - b.body.shape.bounding_radius()
}

/// Smallest [`gap`] over all pairs (`None` with fewer than two particles). Pairs are visited
/// by increasing [`gap_lower_bound`] and the search stops once the bound exceeds the best gap,
/// so only near pairs cost a gap computation.
pub fn min_gap(particles: &[Particle]) -> Option<f64> {
    let n = particles.len();
    let mut pairs: Vec<(f64, usize, usize)> = (0..n)
        .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
        .map(|(i, j)| (gap_lower_bound(&particles[i], &particles[j]), i, j))
        .collect();
    pairs.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut best: Option<f64> = None;
    for (bound, i, j) in pairs {
        if best.is_some_and(|b| bound > b) {
            break;
        }
        let g = gap(&particles[i], &particles[j]);
        best = Some(best.map_or(g, |b| b.min(g)));
    }
    best
}

/// Surface-to-surface gap, metres: positive apart, zero touching, negative overlapping (then
/// minus the deepest penetration of one boundary into the other).
pub fn gap(a: &Particle, b: &Particle) -> f64 {
    contact(
        a.body.shape.as_ref(),
        &a.body.pose,
        b.body.shape.as_ref(),
        &b.body.pose,
    )
    .gap
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Circle, Ellipse, Pose, Shape, Vec2};
    use std::f64::consts::TAU;
    use std::sync::Arc;

    fn particle(shape: Arc<dyn Shape>, c: Vec2, angle: f64) -> Particle {
        Particle::new(shape, Pose::new(c, angle), 1.0)
    }

    #[test]
    fn ellipse_tip_to_circle_gap_is_exact() {
        // Ellipse 9 x 4.5 along x at the origin, circle r = 2 at (15, 0): gap 15 - 9 - 2.
        let e = particle(Arc::new(Ellipse::new(9.0, 4.5)), [0.0, 0.0], 0.0);
        let c = particle(Arc::new(Circle::new(2.0)), [15.0, 0.0], 0.0);
        assert!((gap(&e, &c) - 4.0).abs() < 1e-12, "{}", gap(&e, &c));
        // Rotated by 90°, the short semi-axis faces the circle: gap 15 - 4.5 - 2.
        let e = particle(
            Arc::new(Ellipse::new(9.0, 4.5)),
            [0.0, 0.0],
            std::f64::consts::FRAC_PI_2,
        );
        assert!((gap(&e, &c) - 8.5).abs() < 1e-12, "{}", gap(&e, &c));
    }

    #[test]
    fn side_by_side_ellipses_and_containment() {
        // Two 9 x 4.5 ellipses stacked in y, 10 apart: the flat sides are 1 apart.
        let a = particle(Arc::new(Ellipse::new(9.0, 4.5)), [0.0, 0.0], 0.0);
        let b = particle(Arc::new(Ellipse::new(9.0, 4.5)), [0.0, 10.0], 0.0);
        assert!((gap(&a, &b) - 1.0).abs() < 1e-12, "{}", gap(&a, &b));
        // Overlap by 1 along y.
        let b = particle(Arc::new(Ellipse::new(9.0, 4.5)), [0.0, 8.0], 0.0);
        assert!((gap(&a, &b) + 1.0).abs() < 1e-12, "{}", gap(&a, &b));
        // A small circle wholly inside the ellipse: negative although ∂A never enters B.
        let c = particle(Arc::new(Circle::new(1.0)), [1.0, 0.5], 0.0);
        assert!(gap(&a, &c) < -1.0);
        assert!(gap(&c, &a) < -1.0);
    }

    #[test]
    fn matches_brute_force_on_random_ellipse_pairs() {
        // Brute force: all pairs of 1500 + 1500 boundary samples, an upper bound on the true
        // gap that is within (sample spacing)²·curvature of it. 2π·9/1500 ≈ 0.04, so the
        // refined gap must lie in [brute − 1e-3, brute] (units of µm here).
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let n = 1500;
        let sample = |p: &Particle| -> Vec<Vec2> {
            (0..n)
                .map(|k| {
                    p.body
                        .pose
                        .to_world(p.body.shape.point(k as f64 * TAU / n as f64))
                })
                .collect()
        };
        let mut checked = 0;
        while checked < 12 {
            let make = |c: Vec2, u: [f64; 3]| {
                let a = 3.0 + 6.0 * u[0];
                let b = a * (0.3 + 0.7 * u[1]);
                particle(Arc::new(Ellipse::new(a, b)), c, TAU * u[2])
            };
            let p = make([0.0, 0.0], [rnd(), rnd(), rnd()]);
            let (r, t) = (8.0 + 14.0 * rnd(), TAU * rnd());
            let q = make([r * t.cos(), r * t.sin()], [rnd(), rnd(), rnd()]);
            let (sp, sq) = (sample(&p), sample(&q));
            let brute = sp
                .iter()
                .flat_map(|x| sq.iter().map(move |y| (x[0] - y[0]).hypot(x[1] - y[1])))
                .fold(f64::INFINITY, f64::min);
            let g = gap(&p, &q);
            if g > 0.05 {
                assert!(
                    g <= brute + 1e-12 && g >= brute - 1e-3,
                    "gap {g}, brute {brute}"
                );
                checked += 1;
            } else {
                // Overlapping: some sample of one lies inside the other.
                assert!(
                    sp.iter().any(|&x| q.body.level_set(x) < 1e-9)
                        || sq.iter().any(|&x| p.body.level_set(x) < 1e-9)
                );
            }
        }
    }

    #[test]
    fn min_gap_prunes_without_missing_the_closest_pair() {
        // The stacked pair has the smallest bounding-disc bound (−6) but a gap of 3; the
        // tip-to-tip pair has bound and gap 1. Pruning must not stop at the first pair.
        let ps: Vec<Particle> = [
            (0.0, 0.0, 0.0),
            (0.0, 12.0, 0.0),
            (19.0, 0.0, 0.0),
            (50.0, 0.0, 1.0),
        ]
        .iter()
        .map(|&(x, y, a)| particle(Arc::new(Ellipse::new(9.0, 4.5)), [x, y], a))
        .collect();
        let all = (0..ps.len())
            .flat_map(|i| (i + 1..ps.len()).map(move |j| (i, j)))
            .map(|(i, j)| gap(&ps[i], &ps[j]))
            .fold(f64::INFINITY, f64::min);
        assert_eq!(min_gap(&ps), Some(all));
        assert!((all - 1.0).abs() < 1e-12, "{all}");
        assert_eq!(min_gap(&ps[..1]), None);
    }
}

//! The surface gap between two placed shapes, for the overlap check.
//!
//! Two discs: exactly `|c_a − c_b| − r_a − r_b`. Otherwise the gap is the smaller of the two
//! one-sided values `min_{x ∈ ∂A} d_B(x)` and `min_{x ∈ ∂B} d_A(x)`, where `d_B` is the distance
//! to ∂B (from [`closest_parameter`]) signed by B's level set (negative inside B). Both sides
//! are needed: if B lies inside A, every point of ∂A is outside B but every point of ∂B is
//! inside A. Each minimum is found on a dense sampling of the curve parameter and then refined
//! by golden-section search around the best sample, so smooth minima are found to round-off.

use crate::geometry::{closest_parameter, Vec2};
use crate::physics::Particle;
use std::f64::consts::TAU;

const SAMPLES: usize = 720;

fn is_disc(p: &Particle) -> bool {
    p.shape.is_rotation_invariant() && p.shape.bounding_radius() == p.shape.min_half_width()
}

/// Signed distance from world point `x` to the boundary of `p` (negative inside).
fn signed_distance(p: &Particle, x: Vec2) -> f64 {
    let q = p.pose.to_body(x);
    let t = closest_parameter(p.shape.as_ref(), q);
    let y = p.shape.point(t);
    let d = (q[0] - y[0]).hypot(q[1] - y[1]);
    if p.shape.level_set(q) < 0.0 {
        -d
    } else {
        d
    }
}

/// `min_t d_B(X_A(t))`.
fn one_sided(a: &Particle, b: &Particle) -> f64 {
    let f = |t: f64| signed_distance(b, a.pose.to_world(a.shape.point(t)));
    let dt = TAU / SAMPLES as f64;
    let (mut k_best, mut f_best) = (0, f64::INFINITY);
    for k in 0..SAMPLES {
        let v = f(k as f64 * dt);
        if v < f_best {
            (k_best, f_best) = (k, v);
        }
    }
    // Golden-section search on the bracket around the best sample.
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut lo, mut hi) = ((k_best as f64 - 1.0) * dt, (k_best as f64 + 1.0) * dt);
    let (mut x1, mut x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..60 {
        if f1 < f2 {
            hi = x2;
            (x2, f2) = (x1, f1);
            x1 = hi - g * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            (x1, f1) = (x2, f2);
            x2 = lo + g * (hi - lo);
            f2 = f(x2);
        }
    }
    f_best.min(f1).min(f2)
}

/// A lower bound on [`gap`] from the bounding discs: `|c_a − c_b| − R_a − R_b`.
pub fn gap_lower_bound(a: &Particle, b: &Particle) -> f64 {
    let (ca, cb) = (a.pose.center, b.pose.center);
    (ca[0] - cb[0]).hypot(ca[1] - cb[1]) - a.shape.bounding_radius() - b.shape.bounding_radius()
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
    let (ca, cb) = (a.pose.center, b.pose.center);
    let dist = (ca[0] - cb[0]).hypot(ca[1] - cb[1]);
    if is_disc(a) && is_disc(b) {
        return dist - a.shape.bounding_radius() - b.shape.bounding_radius();
    }
    one_sided(a, b).min(one_sided(b, a))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Circle, Ellipse, Pose, Shape};
    use std::sync::Arc;

    fn particle(shape: Arc<dyn Shape>, c: Vec2, angle: f64) -> Particle {
        Particle {
            shape,
            pose: Pose::new(c, angle),
            conductivity: 1.0,
            external_force: [0.0; 2],
            external_torque: 0.0,
        }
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
                .map(|k| p.pose.to_world(p.shape.point(k as f64 * TAU / n as f64)))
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
                    sp.iter().any(|&x| q.level_set(x) < 1e-9)
                        || sq.iter().any(|&x| p.level_set(x) < 1e-9)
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

//! A placed shape: the geometry of one rigid particle, `x = c + R(α) X` for the body-frame
//! curve `X(t)` of its [`Shape`].
//!
//! Everything the grid operators need of a particle is here; what it is made of (its
//! conductivity, its loads) belongs to `physics::Particle`, which wraps a [`Body`].
//!
//! The gaps of a body are measured here only, for every user (scene validation, the electric
//! solver's resolution check, the Maxwell-stress contour, the repulsion):
//!
//! ```text
//!   gap to another body     contact(): closed form for two discs, else the smaller one-sided
//!                           sampled and refined minimum of the signed distance (~1e-10 of the size)
//!   lower bound on it       |c_a − c_b| − R_a − R_b   (bounding discs; equal to the gap for discs)
//!   gap to a box side       n·x = level minus the support point's reach along n
//! ```

use super::{contact, Contact, Pose, Shape, Vec2};
use std::sync::Arc;

#[derive(Debug, Clone)]
pub struct Body {
    pub shape: Arc<dyn Shape>,
    pub pose: Pose,
}

impl Body {
    pub fn new(shape: Arc<dyn Shape>, pose: Pose) -> Self {
        Self { shape, pose }
    }

    /// The pose that places the shape on the grid: the body's own, except that a shape
    /// a rotation leaves unchanged (a circle) is placed unrotated. Its markers, control points
    /// and contours then stay where they are as it spins, so its discretisation, and every
    /// force and velocity computed from it, do not depend on its angle: a spinning circle
    /// sees the same interface data at every angle.
    pub fn frame(&self) -> Pose {
        if self.shape.is_rotation_invariant() {
            Pose::new(self.pose.center, 0.0)
        } else {
            self.pose
        }
    }

    /// Level set in domain coordinates: negative inside.
    pub fn level_set(&self, x: Vec2) -> f64 {
        self.shape.level_set(self.frame().to_body(x))
    }

    /// Closest approach to `other` ([`contact`] of the two frames).
    pub fn contact(&self, other: &Body) -> Contact {
        contact(
            self.shape.as_ref(),
            &self.frame(),
            other.shape.as_ref(),
            &other.frame(),
        )
    }

    /// Surface-to-surface gap to `other`, metres: positive apart, zero touching, negative
    /// overlapping (then minus the deepest penetration of one boundary into the other).
    pub fn gap(&self, other: &Body) -> f64 {
        self.contact(other).gap
    }

    /// A lower bound on [`Body::gap`] from the bounding discs, `|c_a − c_b| − R_a − R_b`
    /// (the gap itself for two discs).
    pub fn gap_lower_bound(&self, other: &Body) -> f64 {
        let (ca, cb) = (self.pose.center, other.pose.center);
        (ca[0] - cb[0]).hypot(ca[1] - cb[1])
            - self.shape.bounding_radius()
            - other.shape.bounding_radius()
    }

    /// Gap to each side of the box `[0, width] x [0, height]` (x = 0, x = width, y = 0,
    /// y = height) with the boundary point that comes closest to it: the support point along
    /// the side's outward normal (exact for circles and ellipses).
    pub fn wall_gaps(&self, width: f64, height: f64) -> [(f64, Vec2); 4] {
        let frame = self.frame();
        // Outward normal n of each side, the side at `n · x = level`.
        [
            ([-1.0, 0.0], 0.0),
            ([1.0, 0.0], width),
            ([0.0, -1.0], 0.0),
            ([0.0, 1.0], height),
        ]
        .map(|(n, level): (Vec2, f64)| {
            let at = frame.to_world(self.shape.support_point(frame.unrotate(n)));
            (level * (n[0] + n[1]) - (at[0] * n[0] + at[1] * n[1]), at)
        })
    }

    /// The least of [`Body::wall_gaps`].
    pub fn wall_clearance(&self, width: f64, height: f64) -> f64 {
        self.wall_gaps(width, height)
            .iter()
            .map(|(g, _)| *g)
            .fold(f64::INFINITY, f64::min)
    }
}

/// Smallest [`Body::gap`] over all pairs (`None` with fewer than two bodies). Pairs are
/// visited by increasing [`Body::gap_lower_bound`] and the search stops once the bound
/// exceeds the best gap, so only near pairs cost a gap computation.
pub fn min_gap(bodies: &[impl AsRef<Body>]) -> Option<f64> {
    let b: Vec<&Body> = bodies.iter().map(AsRef::as_ref).collect();
    let n = b.len();
    let mut pairs: Vec<(f64, usize, usize)> = (0..n)
        .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
        .map(|(i, j)| (b[i].gap_lower_bound(b[j]), i, j))
        .collect();
    pairs.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut best: Option<f64> = None;
    for (bound, i, j) in pairs {
        if best.is_some_and(|g| bound > g) {
            break;
        }
        let g = b[i].gap(b[j]);
        best = Some(best.map_or(g, |m| m.min(g)));
    }
    best
}

impl AsRef<Body> for Body {
    fn as_ref(&self) -> &Body {
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Circle, Ellipse};
    use std::f64::consts::TAU;

    fn particle(shape: Arc<dyn Shape>, c: Vec2, angle: f64) -> Body {
        Body::new(shape, Pose::new(c, angle))
    }

    fn gap(a: &Body, b: &Body) -> f64 {
        a.gap(b)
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
        let sample = |p: &Body| -> Vec<Vec2> {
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
        let ps: Vec<Body> = [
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

//! Closest approach of two placed shapes: the gap between them and the closest points.
//!
//! Circles in closed form; otherwise the smaller of the two one-sided values
//! `min_{x ∈ ∂A} d_B(x)` and `min_{x ∈ ∂B} d_A(x)`, `d_B` the distance to ∂B from
//! [`closest_parameter`] signed by B's level set: each minimum on a dense sampling of the
//! curve parameter, refined by golden-section search around the best sample. For convex smooth shapes the result is accurate to
//! ~1e-10 of their size; a negative gap means the shapes overlap (its size is then a
//! penetration estimate, not a distance).

use super::{closest_parameter, Pose, Shape, Vec2};
use std::f64::consts::TAU;

/// Boundary samples of the one-sided search before refinement.
const SAMPLES: usize = 720;

/// Closest approach of A and B: `gap`, the closest points, and the unit direction from A to B.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    pub gap: f64,
    pub on_a: Vec2,
    pub on_b: Vec2,
    pub direction: Vec2,
}

/// Signed distance from a domain point `p` to shape `s` at `pose`, and B's closest point.
fn signed_distance(s: &dyn Shape, pose: &Pose, p: Vec2) -> (f64, Vec2) {
    let pb = pose.to_body(p);
    let t = closest_parameter(s, pb);
    let q = s.point(t);
    let d = (pb[0] - q[0]).hypot(pb[1] - q[1]);
    (if s.level_set(pb) < 0.0 { -d } else { d }, pose.to_world(q))
}

pub fn contact(a: &dyn Shape, pa: &Pose, b: &dyn Shape, pb: &Pose) -> Contact {
    let dc = [pb.center[0] - pa.center[0], pb.center[1] - pa.center[1]];
    let dist = dc[0].hypot(dc[1]);
    if a.is_rotation_invariant() && b.is_rotation_invariant() && dist > 0.0 {
        let (ra, rb) = (a.bounding_radius(), b.bounding_radius());
        let u = [dc[0] / dist, dc[1] / dist];
        return Contact {
            gap: dist - ra - rb,
            on_a: [pa.center[0] + ra * u[0], pa.center[1] + ra * u[1]],
            on_b: [pb.center[0] - rb * u[0], pb.center[1] - rb * u[1]],
            direction: u,
        };
    }
    // Both sides are needed: if B lies inside A, every point of ∂A is outside B but every
    // point of ∂B is inside A.
    let ab = one_sided(a, pa, b, pb);
    let ba = one_sided(b, pb, a, pa);
    if ab.gap <= ba.gap {
        ab
    } else {
        Contact {
            gap: ba.gap,
            on_a: ba.on_b,
            on_b: ba.on_a,
            direction: [-ba.direction[0], -ba.direction[1]],
        }
    }
}

/// `min over ∂A of the signed distance to ∂B`, with the points where it is attained.
fn one_sided(a: &dyn Shape, pa: &Pose, b: &dyn Shape, pb: &Pose) -> Contact {
    let eval = |t: f64| {
        let p = pa.to_world(a.point(t));
        let (d, q) = signed_distance(b, pb, p);
        (d, p, q)
    };
    let n = SAMPLES;
    let dt = TAU / n as f64;
    let (mut best_t, mut best) = (0.0, f64::INFINITY);
    for k in 0..n {
        let t = k as f64 * dt;
        let d = eval(t).0;
        if d < best {
            best = d;
            best_t = t;
        }
    }
    // Golden-section refinement on [t - dt, t + dt].
    let (mut lo, mut hi) = (best_t - dt, best_t + dt);
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let (mut x1, mut x2) = (hi - r * (hi - lo), lo + r * (hi - lo));
    let (mut f1, mut f2) = (eval(x1).0, eval(x2).0);
    for _ in 0..60 {
        if f1 < f2 {
            hi = x2;
            (x2, f2) = (x1, f1);
            x1 = hi - r * (hi - lo);
            f1 = eval(x1).0;
        } else {
            lo = x1;
            (x1, f1) = (x2, f2);
            x2 = lo + r * (hi - lo);
            f2 = eval(x2).0;
        }
    }
    let t = if best < f1.min(f2) {
        best_t
    } else {
        0.5 * (lo + hi)
    };
    let (gap, on_a, on_b) = eval(t);
    let d = [on_b[0] - on_a[0], on_b[1] - on_a[1]];
    let len = d[0].hypot(d[1]);
    let direction = if len > 1e-14 * a.bounding_radius() {
        let s = gap.signum();
        [s * d[0] / len, s * d[1] / len]
    } else {
        let g = pa.rotate(a.level_set_gradient(pa.to_body(on_a)));
        let gl = g[0].hypot(g[1]);
        [g[0] / gl, g[1] / gl]
    };
    Contact {
        gap,
        on_a,
        on_b,
        direction,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Circle, Ellipse};

    #[test]
    fn ellipse_and_circle_gap_matches_the_closed_form_along_an_axis() {
        // Ellipse a=9, b=4.5 at the origin; circle r=2 on the x axis at 15: gap 15-9-2 = 4.
        let e = Ellipse::new(9.0, 4.5);
        let c = Circle::new(2.0);
        let k = contact(
            &e,
            &Pose::new([0.0, 0.0], 0.0),
            &c,
            &Pose::new([15.0, 0.0], 0.0),
        );
        assert!((k.gap - 4.0).abs() < 1e-9, "{k:?}");
        assert!((k.direction[0] - 1.0).abs() < 1e-9);
        // Rotated by 90°: the circle now faces the minor axis... at y = 15 it sees 4.5.
        let k = contact(
            &e,
            &Pose::new([0.0, 0.0], std::f64::consts::FRAC_PI_2),
            &c,
            &Pose::new([0.0, 15.0], 0.0),
        );
        assert!((k.gap - (15.0 - 9.0 - 2.0)).abs() < 1e-9, "{k:?}");
        let k = contact(
            &e,
            &Pose::new([0.0, 0.0], 0.0),
            &c,
            &Pose::new([0.0, 15.0], 0.0),
        );
        assert!((k.gap - (15.0 - 4.5 - 2.0)).abs() < 1e-9, "{k:?}");
    }

    #[test]
    fn overlapping_shapes_have_negative_gap_and_circles_are_exact() {
        let e = Ellipse::new(9.0, 4.5);
        let k = contact(
            &e,
            &Pose::new([0.0, 0.0], 0.0),
            &e,
            &Pose::new([17.0, 0.0], 0.0),
        );
        assert!((k.gap + 1.0).abs() < 1e-9, "{k:?}");
        let c = Circle::new(1.0);
        let k = contact(
            &c,
            &Pose::new([0.0, 0.0], 0.0),
            &Circle::new(2.0),
            &Pose::new([3.0, 4.0], 0.0),
        );
        assert_eq!(k.gap, 2.0);
        assert_eq!(k.direction, [0.6, 0.8]);
    }
}

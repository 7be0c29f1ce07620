//! Particle boundaries: smooth closed curves behind one trait, and markers on them.
//!
//! Every shape is given in a body frame (centre at the origin, orientation angle 0) and placed
//! by a [`Pose`]. Parametrisations are `t ∈ [0, 2π)`, counter-clockwise, so the outward
//! normal is the tangent turned clockwise by 90°.

mod body;
mod circle;
mod ellipse;
mod gap;
mod markers;
mod pose;

pub use body::{min_gap, Body};
pub use circle::Circle;
pub use ellipse::Ellipse;
pub use gap::{contact, Contact};
pub use markers::{symmetric_count, Marker, MarkerSet};
pub use pose::Pose;

/// A 2D point or vector, metres.
pub type Vec2 = [f64; 2];

/// A smooth closed curve in its body frame (centre at the origin).
pub trait Shape: Send + Sync + std::fmt::Debug {
    /// Point on the curve at parameter `t` (counter-clockwise, period 2π).
    fn point(&self, t: f64) -> Vec2;
    /// Derivative of [`Shape::point`] with respect to `t`.
    fn tangent(&self, t: f64) -> Vec2;
    /// Second derivative of [`Shape::point`] with respect to `t`.
    fn second_derivative(&self, t: f64) -> Vec2;
    /// Signed level set: negative inside, positive outside, zero on the curve. Not
    /// necessarily a distance, but smooth with a non-vanishing gradient near the curve.
    fn level_set(&self, p: Vec2) -> f64;
    /// Gradient of [`Shape::level_set`].
    fn level_set_gradient(&self, p: Vec2) -> Vec2;
    /// Radius of the smallest origin-centred disc containing the shape.
    fn bounding_radius(&self) -> f64;
    /// Half the smallest width (the smallest semi-axis for an ellipse): what the grid must resolve.
    fn min_half_width(&self) -> f64;
    /// Whether a rotation about the centre leaves the shape unchanged (a circle).
    fn is_rotation_invariant(&self) -> bool {
        false
    }
    /// Parameter of a point near `p`, to start [`closest_parameter`]'s Newton iteration.
    fn initial_parameter(&self, p: Vec2) -> f64 {
        p[1].atan2(p[0])
    }

    /// Outward unit normal at `t`.
    fn normal(&self, t: f64) -> Vec2 {
        let [tx, ty] = self.tangent(t);
        let s = tx.hypot(ty);
        [ty / s, -tx / s]
    }
    /// Signed curvature at `t` (positive for a convex curve traversed counter-clockwise).
    fn curvature(&self, t: f64) -> f64 {
        let [xp, yp] = self.tangent(t);
        let [xpp, ypp] = self.second_derivative(t);
        (xp * ypp - yp * xpp) / (xp * xp + yp * yp).powf(1.5)
    }
    /// Support point: the point of the curve farthest along the unit body-frame `dir`.
    /// Default: dense sampling refined by parabolic interpolation in the parameter; circles
    /// and ellipses override it in closed form.
    fn support_point(&self, dir: Vec2) -> Vec2 {
        let n = 2048;
        let dt = std::f64::consts::TAU / n as f64;
        let f = |t: f64| {
            let p = self.point(t);
            p[0] * dir[0] + p[1] * dir[1]
        };
        let k = (0..n)
            .max_by(|&a, &b| f(a as f64 * dt).total_cmp(&f(b as f64 * dt)))
            .unwrap();
        let t = k as f64 * dt;
        let (fm, f0, fp) = (f(t - dt), f(t), f(t + dt));
        let denom = fm - 2.0 * f0 + fp;
        let shift = if denom < 0.0 {
            0.5 * (fm - fp) / denom
        } else {
            0.0
        };
        self.point(t + shift * dt)
    }
    /// Support function `max over the curve of X · dir`: how far the shape reaches along `dir`.
    fn extent(&self, dir: Vec2) -> f64 {
        let p = self.support_point(dir);
        p[0] * dir[0] + p[1] * dir[1]
    }
    /// Arc-length speed |dX/dt|.
    fn speed(&self, t: f64) -> f64 {
        let [tx, ty] = self.tangent(t);
        tx.hypot(ty)
    }
    /// Perimeter by the trapezoidal rule (spectrally accurate for smooth periodic curves).
    fn perimeter(&self) -> f64 {
        let n = 512;
        let dt = std::f64::consts::TAU / n as f64;
        (0..n).map(|k| self.speed(k as f64 * dt)).sum::<f64>() * dt
    }
}

/// Parameter of the point of `shape` closest to `p` (body frame), by Newton's method on
/// `(X(t) - p) · X'(t) = 0` from the shape's initial guess, safeguarded by step halving
/// while steps are large. Accurate to round-off for points within the shape's curvature radius.
pub fn closest_parameter(shape: &dyn Shape, p: Vec2) -> f64 {
    let mut t = shape.initial_parameter(p);
    let g = |t: f64| {
        let x = shape.point(t);
        let d = shape.tangent(t);
        (x[0] - p[0]) * d[0] + (x[1] - p[1]) * d[1]
    };
    let dist2 = |t: f64| {
        let x = shape.point(t);
        (x[0] - p[0]).powi(2) + (x[1] - p[1]).powi(2)
    };
    for _ in 0..50 {
        let x = shape.point(t);
        let d = shape.tangent(t);
        let dd = shape.second_derivative(t);
        let gv = (x[0] - p[0]) * d[0] + (x[1] - p[1]) * d[1];
        let gp = d[0] * d[0] + d[1] * d[1] + (x[0] - p[0]) * dd[0] + (x[1] - p[1]) * dd[1];
        let mut step = if gp > 0.0 {
            -gv / gp
        } else {
            -gv.signum() * 0.1
        };
        let f0 = dist2(t);
        let mut k = 0;
        // Guard large steps only: near the minimum dist2 is flat to round-off.
        while step.abs() > 1e-3 && dist2(t + step) > f0 && k < 30 {
            step *= 0.5;
            k += 1;
        }
        t += step;
        if step.abs() < 1e-15 * (1.0 + t.abs()) || g(t) == 0.0 {
            break;
        }
    }
    t.rem_euclid(std::f64::consts::TAU)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_parameter_recovers_points_off_an_ellipse() {
        let e = Ellipse::new(9e-6, 4.5e-6);
        for k in 0..64 {
            let t = k as f64 * std::f64::consts::TAU / 64.0;
            let x = e.point(t);
            let n = e.normal(t);
            for off in [-1e-6, 0.0, 1.5e-6] {
                let p = [x[0] + off * n[0], x[1] + off * n[1]];
                let s = closest_parameter(&e, p);
                let y = e.point(s);
                let err = (y[0] - x[0]).hypot(y[1] - x[1]);
                assert!(err < 1e-15, "t = {t}, off = {off}, err = {err}");
            }
        }
    }

    #[test]
    fn ellipse_curvature_and_perimeter_match_closed_forms() {
        let (a, b) = (9.0, 4.5);
        let e = Ellipse::new(a, b);
        assert!((e.curvature(0.0) - a / (b * b)).abs() < 1e-12);
        assert!((e.curvature(std::f64::consts::FRAC_PI_2) - b / (a * a)).abs() < 1e-12);
        // Ramanujan's second approximation, relative error ~1e-10 at this aspect ratio.
        let h = ((a - b) / (a + b)).powi(2);
        let ram =
            std::f64::consts::PI * (a + b) * (1.0 + 3.0 * h / (10.0 + (4.0 - 3.0 * h).sqrt()));
        assert!((e.perimeter() - ram).abs() / ram < 1e-9);
        let c = Circle::new(2.0);
        assert!((c.perimeter() - 4.0 * std::f64::consts::PI).abs() < 1e-12);
        assert!((c.curvature(1.0) - 0.5).abs() < 1e-14);
    }

    #[test]
    fn sampled_extent_matches_the_ellipse_closed_form() {
        #[derive(Debug)]
        struct Sampled(Ellipse);
        impl Shape for Sampled {
            fn point(&self, t: f64) -> Vec2 {
                self.0.point(t)
            }
            fn tangent(&self, t: f64) -> Vec2 {
                self.0.tangent(t)
            }
            fn second_derivative(&self, t: f64) -> Vec2 {
                self.0.second_derivative(t)
            }
            fn level_set(&self, p: Vec2) -> f64 {
                self.0.level_set(p)
            }
            fn level_set_gradient(&self, p: Vec2) -> Vec2 {
                self.0.level_set_gradient(p)
            }
            fn bounding_radius(&self) -> f64 {
                self.0.bounding_radius()
            }
            fn min_half_width(&self) -> f64 {
                self.0.min_half_width()
            }
        }
        let e = Ellipse::new(9.0, 4.5);
        for k in 0..37 {
            let a = k as f64 * 0.17;
            let d = [a.cos(), a.sin()];
            let exact = e.extent(d);
            assert!(
                (Sampled(e).extent(d) - exact).abs() < 1e-9 * exact,
                "direction {a}"
            );
        }
    }
}

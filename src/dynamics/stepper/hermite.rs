//! Dense output between two accepted steps: cubic Hermite interpolation of the states from the
//! states and rates at both ends (every scheme has them: the rates at an accepted state are its
//! evaluation), `s = (t − t₀)/Δt ∈ [0, 1]`:
//!
//! ```text
//!   y(s)  = (2s³ − 3s² + 1) y₀ + (s³ − 2s² + s) Δt f₀ + (−2s³ + 3s²) y₁ + (s³ − s²) Δt f₁
//!   y'(s) = [6(s² − s)(y₀ − y₁)]/Δt + (3s² − 4s + 1) f₀ + (3s² − 2s) f₁
//! ```
//!
//! Its error is `Δt⁴ max|y⁗|/384` (de Boor, *A Practical Guide to Splines*, ch. II), one order
//! above the second-order schemes' local error, so interpolated outputs are as accurate as the
//! steps. The loads (force, torque) are interpolated linearly. Exact at both ends.

use super::{BodyState, Evaluation};

/// States and evaluations at `t` in `[t0, t1]`, from both ends of a step.
pub fn interpolate(
    (t0, y0, f0): (f64, &[BodyState], &[Evaluation]),
    (t1, y1, f1): (f64, &[BodyState], &[Evaluation]),
    t: f64,
) -> (Vec<BodyState>, Vec<Evaluation>) {
    if t == t1 {
        return (y1.to_vec(), f1.to_vec());
    }
    if t == t0 {
        return (y0.to_vec(), f0.to_vec());
    }
    let dt = t1 - t0;
    let s = (t - t0) / dt;
    let (s2, s3) = (s * s, s * s * s);
    let (h00, h10, h01, h11) = (
        2.0 * s3 - 3.0 * s2 + 1.0,
        s3 - 2.0 * s2 + s,
        3.0 * s2 - 2.0 * s3,
        s3 - s2,
    );
    let (d00, d10, d11) = (
        6.0 * (s2 - s) / dt,
        3.0 * s2 - 4.0 * s + 1.0,
        3.0 * s2 - 2.0 * s,
    );
    let value =
        |a: f64, fa: f64, b: f64, fb: f64| h00 * a + h10 * dt * fa + h01 * b + h11 * dt * fb;
    let slope = |a: f64, fa: f64, b: f64, fb: f64| d00 * (a - b) + d10 * fa + d11 * fb;
    let lerp = |a: f64, b: f64| a + s * (b - a);
    let mut states = Vec::with_capacity(y0.len());
    let mut rates = Vec::with_capacity(y0.len());
    for ((a, b), (fa, fb)) in y0.iter().zip(y1).zip(f0.iter().zip(f1)) {
        states.push(BodyState {
            center: [
                value(a.center[0], fa.velocity[0], b.center[0], fb.velocity[0]),
                value(a.center[1], fa.velocity[1], b.center[1], fb.velocity[1]),
            ],
            angle: value(a.angle, fa.angular_velocity, b.angle, fb.angular_velocity),
        });
        rates.push(Evaluation {
            velocity: [
                slope(a.center[0], fa.velocity[0], b.center[0], fb.velocity[0]),
                slope(a.center[1], fa.velocity[1], b.center[1], fb.velocity[1]),
            ],
            angular_velocity: slope(a.angle, fa.angular_velocity, b.angle, fb.angular_velocity),
            force: [
                lerp(fa.force[0], fb.force[0]),
                lerp(fa.force[1], fb.force[1]),
            ],
            torque: lerp(fa.torque, fb.torque),
        });
    }
    (states, rates)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(t: f64, y: impl Fn(f64) -> f64, f: impl Fn(f64) -> f64) -> (BodyState, Evaluation) {
        (
            BodyState {
                center: [y(t), 2.0 * y(t)],
                angle: -y(t),
            },
            Evaluation {
                velocity: [f(t), 2.0 * f(t)],
                angular_velocity: -f(t),
                force: [t, 0.0],
                torque: 3.0 * t,
            },
        )
    }

    fn interpolated(
        t0: f64,
        t1: f64,
        t: f64,
        y: impl Fn(f64) -> f64 + Copy,
        f: impl Fn(f64) -> f64 + Copy,
    ) -> (BodyState, Evaluation) {
        let (a, fa) = at(t0, y, f);
        let (b, fb) = at(t1, y, f);
        let (s, e) = interpolate((t0, &[a], &[fa]), (t1, &[b], &[fb]), t);
        (s[0], e[0])
    }

    /// A cubic is reproduced exactly (states, rates, and the linear loads), at both ends too.
    #[test]
    fn a_cubic_is_reproduced() {
        let y = |t: f64| 1.0 - 2.0 * t + 0.5 * t * t + 3.0 * t * t * t;
        let f = |t: f64| -2.0 + t + 9.0 * t * t;
        for t in [0.3, 0.31, 0.4, 0.5, 0.55] {
            let (s, e) = interpolated(0.3, 0.55, t, y, f);
            assert!((s.center[0] - y(t)).abs() < 1e-14, "{t}");
            assert!((s.center[1] - 2.0 * y(t)).abs() < 1e-14);
            assert!((s.angle + y(t)).abs() < 1e-14);
            assert!((e.velocity[0] - f(t)).abs() < 1e-12, "{t}");
            assert!((e.angular_velocity + f(t)).abs() < 1e-12);
            assert!((e.force[0] - t).abs() < 1e-15 && (e.torque - 3.0 * t).abs() < 1e-14);
        }
    }

    /// On y = sin t the mid-step error falls 16-fold per halving of the step (fourth order)
    /// and stays below the bound Δt⁴/384.
    #[test]
    fn the_interpolation_error_is_fourth_order() {
        let errs: Vec<f64> = [0.4, 0.2, 0.1]
            .iter()
            .map(|&dt| {
                let t = 1.0 + 0.5 * dt;
                let (s, _) = interpolated(1.0, 1.0 + dt, t, f64::sin, f64::cos);
                let e = (s.center[0] - t.sin()).abs();
                assert!(e <= dt.powi(4) / 384.0, "dt {dt}: {e}");
                e
            })
            .collect();
        for w in errs.windows(2) {
            let ratio = w[0] / w[1];
            assert!((15.0..17.0).contains(&ratio), "{errs:?}");
        }
    }
}

//! Short-range repulsion that keeps particles apart from each other and from the walls and
//! electrodes when the grid can no longer resolve the gap between them.
//!
//! For a surface gap `g` below the range `R` (scene: `[repulsion] range`, in µm), a
//! force of magnitude
//!
//! ```text
//!   F(g) = F0 (1 - g/R)²        (g < R),     F(g) = 0   (g ≥ R)
//! ```
//!
//! acts along the line of closest approach, on the two closest points (so an ellipse can also
//! feel a torque), equal and opposite on the pair. `F` and `dF/dg` vanish at `g = R`, so the
//! particle ODE stays smooth for the adaptive stepper. `F0` (N/m, scene: `[repulsion]
//! strength`) defaults to a multiple of the DEP force scale `ε_f E0² a` of the smallest
//! particle, so it dominates DEP attraction before contact (Glowinski et al. 2001 use the same
//! quadratic form for particle–particle and particle–wall collisions in fictitious-domain
//! particulate flow).

use crate::geometry::Vec2;
use crate::physics::Particle;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Repulsion {
    /// F0, N/m.
    pub strength: f64,
    /// R, metres.
    pub range: f64,
}

impl Repulsion {
    fn magnitude(&self, gap: f64) -> f64 {
        if gap >= self.range {
            0.0
        } else {
            self.strength * (1.0 - gap / self.range).powi(2)
        }
    }

    /// Repulsive force and torque on every particle from every other and from the four sides
    /// of the `width x height` box. Pairs are visited in index order (deterministic).
    pub fn loads(&self, particles: &[Particle], width: f64, height: f64) -> Vec<(Vec2, f64)> {
        let mut out = vec![([0.0, 0.0], 0.0); particles.len()];
        let add = |out: &mut Vec<(Vec2, f64)>, k: usize, at: Vec2, f: Vec2| {
            let c = particles[k].body.pose.center;
            out[k].0[0] += f[0];
            out[k].0[1] += f[1];
            out[k].1 += (at[0] - c[0]) * f[1] - (at[1] - c[1]) * f[0];
        };
        for (i, a) in particles.iter().enumerate() {
            for (j, b) in particles.iter().enumerate().skip(i + 1) {
                if a.body.gap_lower_bound(&b.body) > self.range {
                    continue;
                }
                let k = a.body.contact(&b.body);
                let m = self.magnitude(k.gap);
                if m > 0.0 {
                    let f = [m * k.direction[0], m * k.direction[1]];
                    add(&mut out, j, k.on_b, f);
                    add(&mut out, i, k.on_a, [-f[0], -f[1]]);
                }
            }
            // Walls: pushed against the outward normal n of each side, at the closest point.
            let outward = [[-1.0, 0.0], [1.0, 0.0], [0.0, -1.0], [0.0, 1.0]];
            for ((gap, at), n) in a.body.wall_gaps(width, height).into_iter().zip(outward) {
                let m = self.magnitude(gap);
                if m > 0.0 {
                    add(&mut out, i, at, [-m * n[0], -m * n[1]]);
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Circle, Ellipse, Pose};
    use std::sync::Arc;

    fn particle(shape: Arc<dyn crate::geometry::Shape>, c: Vec2, angle: f64) -> Particle {
        Particle::new(shape, Pose::new(c, angle), 1.0)
    }

    #[test]
    fn pair_force_is_equal_opposite_short_ranged_and_monotone() {
        let rep = Repulsion {
            strength: 2.0,
            range: 1.0,
        };
        let mut last = 0.0;
        for gap in [1.5, 1.0, 0.75, 0.5, 0.1, 0.0] {
            let ps = [
                particle(Arc::new(Circle::new(3.0)), [50.0, 50.0], 0.0),
                particle(
                    Arc::new(Circle::new(2.0)),
                    [50.0 + (5.0 + gap) * 0.6, 50.0 + (5.0 + gap) * 0.8],
                    0.0,
                ),
            ];
            let l = rep.loads(&ps, 100.0, 100.0);
            assert_eq!(l[0].0, [-l[1].0[0], -l[1].0[1]]);
            let m = l[1].0[0].hypot(l[1].0[1]);
            let expect = if gap >= 1.0 {
                0.0
            } else {
                2.0 * (1.0 - gap).powi(2)
            };
            assert!((m - expect).abs() < 1e-12, "gap {gap}: {m} vs {expect}");
            assert!(m >= last);
            last = m;
            // Along the line of centres, pushing 1 away from 0; circles feel no torque.
            assert!(
                (l[1].0[0] * 0.8 - l[1].0[1] * 0.6).abs() < 1e-12 && l[1].0[0] > 0.0 || m == 0.0
            );
            assert!(l[0].1.abs() < 1e-12 && l[1].1.abs() < 1e-12);
        }
    }

    #[test]
    fn walls_push_inward_with_the_ellipse_reach() {
        let rep = Repulsion {
            strength: 1.0,
            range: 1.0,
        };
        // Ellipse a=4 along y after a 90° turn, 0.5 from the bottom wall.
        let p = particle(
            Arc::new(Ellipse::new(4.0, 1.0)),
            [50.0, 4.5],
            std::f64::consts::FRAC_PI_2,
        );
        let l = rep.loads(&[p], 100.0, 100.0);
        assert!(
            (l[0].0[1] - 0.25).abs() < 1e-12 && l[0].0[0].abs() < 1e-12,
            "{:?}",
            l[0]
        );
        // Far from every wall: nothing.
        let p = particle(Arc::new(Ellipse::new(4.0, 1.0)), [50.0, 50.0], 0.3);
        assert_eq!(rep.loads(&[p], 100.0, 100.0)[0], ([0.0, 0.0], 0.0));
        // Tilted ellipse near the bottom wall: it touches off-centre, so the push turns it
        // toward lying flat (a=4 axis at 30° above +x: the low tip is at -x, pushed up: CW).
        let p = particle(
            Arc::new(Ellipse::new(4.0, 1.0)),
            [50.0, 2.5],
            30f64.to_radians(),
        );
        let l = rep.loads(&[p], 100.0, 100.0)[0];
        assert!(l.0[1] > 0.0 && l.1 < 0.0, "{l:?}");
    }
}

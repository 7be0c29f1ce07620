//! Reference solution: circular cylinders of any conductivity in a uniform field in the
//! unbounded plane, by a multipole (Rayleigh) expansion — an independent check of the IIM
//! solver and its forces.
//!
//! With `z = x + iy` and `w_k = z − z_k`, the potential outside all cylinders is
//!
//! ```text
//!   φ = Re[ −Ē0 z + Σ_k Σ_{n=1..N} s_{k,n} w_k^{−n} ],     Ē0 = E0x − i E0y,
//! ```
//!
//! and inside cylinder `k`, `φ = Re[ c_{k,0} + (1 − K_k) Σ_n c_{k,n} w_k^n ]`, where
//! `c_{k,n}` are the Taylor coefficients about `z_k` of everything but cylinder k's own
//! singular part, and `K_k = (σ_k − σ_f)/(σ_k + σ_f)`. Continuity of φ and of `σ ∂φ/∂r` on
//! `|w_k| = a_k`, mode by mode, gives the reflection law
//!
//! ```text
//!   s_{k,n} = −K_k a_k^{2n} conj(c_{k,n}),
//!   c_{k,n} = −Ē0 δ_{n1} + Σ_{j≠k} Σ_m s_{j,m} (−1)^n C(m+n−1, n) d^{−m−n},  d = z_k − z_j,
//! ```
//!
//! solved by fixed-point iteration (a contraction for non-touching cylinders, faster the
//! larger the gaps). The force and torque on each cylinder follow from the Maxwell stress of
//! the fluid-side field on its boundary by the trapezoidal rule (spectrally accurate). For one
//! cylinder this reduces to DESIGN §6's `φ = −E0 (r − K a²/r) cos t` outside.

use crate::geometry::Vec2;

#[derive(Debug, Clone, Copy, PartialEq)]
struct C {
    re: f64,
    im: f64,
}

impl C {
    const ZERO: C = C { re: 0.0, im: 0.0 };
    fn new(re: f64, im: f64) -> Self {
        Self { re, im }
    }
    fn add(self, o: C) -> C {
        C::new(self.re + o.re, self.im + o.im)
    }
    fn mul(self, o: C) -> C {
        C::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
    fn scale(self, s: f64) -> C {
        C::new(self.re * s, self.im * s)
    }
    fn conj(self) -> C {
        C::new(self.re, -self.im)
    }
    fn inv(self) -> C {
        let d = self.re * self.re + self.im * self.im;
        C::new(self.re / d, -self.im / d)
    }
    fn norm(self) -> f64 {
        self.re.hypot(self.im)
    }
}

/// One cylinder: centre (m), radius (m), conductivity (S/m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cylinder {
    pub center: Vec2,
    pub radius: f64,
    pub conductivity: f64,
}

#[derive(Debug, Clone)]
pub struct MultipoleSolution {
    cylinders: Vec<Cylinder>,
    e0: Vec2,
    /// s[k][n-1], n = 1..=order.
    s: Vec<Vec<C>>,
    /// Regular coefficients c[k][n], n = 0..=order, about each centre.
    c: Vec<Vec<C>>,
    kappa: Vec<f64>,
    /// Largest coefficient change in the last sweep, relative (convergence report).
    pub residual: f64,
    pub sweeps: usize,
}

fn binom(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

impl MultipoleSolution {
    /// Solves for `order` multipoles per cylinder in the uniform applied field `e0` (V/m).
    pub fn solve(cylinders: &[Cylinder], fluid_conductivity: f64, e0: Vec2, order: usize) -> Self {
        let nc = cylinders.len();
        let kappa: Vec<f64> = cylinders
            .iter()
            .map(|c| (c.conductivity - fluid_conductivity) / (c.conductivity + fluid_conductivity))
            .collect();
        let z: Vec<C> = cylinders
            .iter()
            .map(|c| C::new(c.center[0], c.center[1]))
            .collect();
        let mut s = vec![vec![C::ZERO; order]; nc];
        let mut c = vec![vec![C::ZERO; order + 1]; nc];
        let e0bar = C::new(e0[0], -e0[1]);
        let scale: f64 =
            cylinders.iter().map(|c| c.radius).fold(0.0, f64::max) * e0[0].hypot(e0[1]);
        let (mut residual, mut sweeps) = (f64::INFINITY, 0);
        while residual > 1e-15 && sweeps < 10_000 {
            residual = 0.0;
            // Gauss–Seidel sweep over cylinders.
            for k in 0..nc {
                let mut ck = vec![C::ZERO; order + 1];
                // −Ē0 z = −Ē0 z_k − Ē0 w.
                ck[0] = e0bar.mul(z[k]).scale(-1.0);
                ck[1] = e0bar.scale(-1.0);
                for j in (0..nc).filter(|&j| j != k) {
                    let d = z[k].add(z[j].scale(-1.0));
                    let dinv = d.inv();
                    // dpow[p] = d^{-p}
                    let mut dpow = vec![C::new(1.0, 0.0); 2 * order + 2];
                    for p in 1..dpow.len() {
                        dpow[p] = dpow[p - 1].mul(dinv);
                    }
                    for (n, ckn) in ck.iter_mut().enumerate() {
                        let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
                        for m in 1..=order {
                            let coef = sign * binom(m + n - 1, n);
                            *ckn = ckn.add(s[j][m - 1].mul(dpow[m + n]).scale(coef));
                        }
                    }
                }
                let a2 = cylinders[k].radius.powi(2);
                let mut a2n = 1.0;
                for n in 1..=order {
                    a2n *= a2;
                    let new = ck[n].conj().scale(-kappa[k] * a2n);
                    // Compare in field units: s_n w^{-n-1} at |w| = a.
                    let change = new.add(s[k][n - 1].scale(-1.0)).norm()
                        / cylinders[k].radius.powi(n as i32);
                    residual = residual.max(change / scale.max(f64::MIN_POSITIVE));
                    s[k][n - 1] = new;
                }
                c[k] = ck;
            }
            sweeps += 1;
        }
        Self {
            cylinders: cylinders.to_vec(),
            e0,
            s,
            c,
            kappa,
            residual,
            sweeps,
        }
    }

    /// Index of the cylinder containing `x`, if any.
    fn inside(&self, x: Vec2) -> Option<usize> {
        self.cylinders
            .iter()
            .position(|c| (x[0] - c.center[0]).hypot(x[1] - c.center[1]) < c.radius)
    }

    /// Φ'(z) outside all cylinders (φ = Re Φ, so ∂φ/∂x − i ∂φ/∂y = Φ').
    fn derivative_outside(&self, x: Vec2) -> C {
        let z = C::new(x[0], x[1]);
        let mut d = C::new(-self.e0[0], self.e0[1]);
        for (k, cyl) in self.cylinders.iter().enumerate() {
            let w = z.add(C::new(-cyl.center[0], -cyl.center[1]));
            let winv = w.inv();
            let mut p = winv; // w^{-n-1} starts at w^{-2} after one multiply
            for (n, sn) in self.s[k].iter().enumerate() {
                p = p.mul(winv);
                d = d.add(sn.mul(p).scale(-((n + 1) as f64)));
            }
        }
        d
    }

    /// Potential φ(x), V, inside or outside the cylinders.
    pub fn potential(&self, x: Vec2) -> f64 {
        let z = C::new(x[0], x[1]);
        match self.inside(x) {
            Some(k) => {
                let cyl = &self.cylinders[k];
                let w = z.add(C::new(-cyl.center[0], -cyl.center[1]));
                let mut p = C::new(1.0, 0.0);
                let mut phi = self.c[k][0];
                for n in 1..self.c[k].len() {
                    p = p.mul(w);
                    phi = phi.add(self.c[k][n].mul(p).scale(1.0 - self.kappa[k]));
                }
                phi.re
            }
            None => {
                let mut phi = C::new(self.e0[0], -self.e0[1]).mul(z).scale(-1.0);
                for (k, cyl) in self.cylinders.iter().enumerate() {
                    let winv = z.add(C::new(-cyl.center[0], -cyl.center[1])).inv();
                    let mut p = C::new(1.0, 0.0);
                    for sn in &self.s[k] {
                        p = p.mul(winv);
                        phi = phi.add(sn.mul(p));
                    }
                }
                phi.re
            }
        }
    }

    /// Fluid-side electric field E = −∇φ at a point outside (or on) the cylinders.
    pub fn field_outside(&self, x: Vec2) -> Vec2 {
        let d = self.derivative_outside(x);
        [-d.re, d.im]
    }

    /// DEP force (N/m) and torque (N m/m) on cylinder `k`: Maxwell stress
    /// `ε_f (E E − ½|E|² I)` of the fluid-side field integrated over the boundary with `m`
    /// trapezoid points.
    pub fn force_torque(&self, k: usize, permittivity: f64, m: usize) -> (Vec2, f64) {
        let cyl = &self.cylinders[k];
        let (mut f, mut tq) = ([0.0, 0.0], 0.0);
        let ds = std::f64::consts::TAU * cyl.radius / m as f64;
        for q in 0..m {
            let t = std::f64::consts::TAU * q as f64 / m as f64;
            let n = [t.cos(), t.sin()];
            let x = [
                cyl.center[0] + cyl.radius * n[0],
                cyl.center[1] + cyl.radius * n[1],
            ];
            let e = self.field_outside(x);
            let en = e[0] * n[0] + e[1] * n[1];
            let e2 = e[0] * e[0] + e[1] * e[1];
            let tr = [
                permittivity * (en * e[0] - 0.5 * e2 * n[0]),
                permittivity * (en * e[1] - 0.5 * e2 * n[1]),
            ];
            f[0] += tr[0] * ds;
            f[1] += tr[1] * ds;
            tq += cyl.radius * (n[0] * tr[1] - n[1] * tr[0]) * ds;
        }
        (f, tq)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const EPS: f64 = 80.0 * crate::physics::EPSILON_0;

    #[test]
    fn one_cylinder_reproduces_the_closed_form_and_feels_nothing() {
        for (sp, sf) in [(1e-5, 1e-4), (1e-3, 1e-4), (1e-7, 1e-4)] {
            let a = 9e-6;
            let cyl = Cylinder {
                center: [7e-5, 8e-5],
                radius: a,
                conductivity: sp,
            };
            let e0 = 6.0e3;
            let sol = MultipoleSolution::solve(&[cyl], sf, [e0, 0.0], 8);
            let k = (sp - sf) / (sp + sf);
            for (r, t) in [(0.5 * a, 0.3), (1.5 * a, 2.0), (3.0 * a, -1.0)] {
                let x = [
                    cyl.center[0] + r * f64::cos(t),
                    cyl.center[1] + r * f64::sin(t),
                ];
                // DESIGN §6, shifted so that φ = −E0 x far away.
                let base = -e0 * cyl.center[0];
                let exact = if r > a {
                    -e0 * (r - k * a * a / r) * t.cos()
                } else {
                    -e0 * (1.0 - k) * r * t.cos()
                } + base;
                assert!((sol.potential(x) - exact).abs() < 1e-12 * e0 * a, "r = {r}");
            }
            let (f, tq) = sol.force_torque(0, EPS, 256);
            let scale = EPS * e0 * e0 * a;
            assert!(
                f[0].abs() < 1e-12 * scale
                    && f[1].abs() < 1e-12 * scale
                    && tq.abs() < 1e-12 * scale * a
            );
        }
    }

    #[test]
    fn far_apart_cylinders_obey_the_line_dipole_law() {
        // DESIGN §6: F_r = −4π ε K1 K2 a1² a2² E0² cos2θ / r³, F_θ = −4π ε K1 K2 a1² a2² E0² sin2θ / r³
        // on particle 2, with corrections of relative order (a/r)².
        let (a1, a2, sf, e0) = (9e-6, 4.5e-6, 1e-4, 6.0e3);
        for &(s1, s2) in &[(1e-5, 1e-5), (1e-3, 1e-5), (1e-3, 1e-3)] {
            for &theta in &[0.0f64, 0.5, 1.2, std::f64::consts::FRAC_PI_2] {
                let r = 40.0 * a1;
                let c1 = Cylinder {
                    center: [0.0, 0.0],
                    radius: a1,
                    conductivity: s1,
                };
                let c2 = Cylinder {
                    center: [r * theta.cos(), r * theta.sin()],
                    radius: a2,
                    conductivity: s2,
                };
                let sol = MultipoleSolution::solve(&[c1, c2], sf, [e0, 0.0], 6);
                let (f, _) = sol.force_torque(1, EPS, 256);
                let (k1, k2) = ((s1 - sf) / (s1 + sf), (s2 - sf) / (s2 + sf));
                let amp = -4.0 * std::f64::consts::PI * EPS * k1 * k2 * a1 * a1 * a2 * a2 * e0 * e0
                    / r.powi(3);
                let (fr, ft) = (amp * (2.0 * theta).cos(), amp * (2.0 * theta).sin());
                let (er, et) = ([theta.cos(), theta.sin()], [-theta.sin(), theta.cos()]);
                let got_r = f[0] * er[0] + f[1] * er[1];
                let got_t = f[0] * et[0] + f[1] * et[1];
                let tol = 0.01 * amp.abs();
                assert!(
                    (got_r - fr).abs() < tol && (got_t - ft).abs() < tol,
                    "θ={theta} σ=({s1},{s2}): got ({got_r:e}, {got_t:e}) want ({fr:e}, {ft:e})"
                );
            }
        }
    }

    #[test]
    fn close_pair_converges_in_the_multipole_order() {
        // Paper case 2c geometry: gap 8.5 µm between radii 9 and 4.5 µm.
        let d = 21.25e-6;
        let c1 = Cylinder {
            center: [0.0, 0.0],
            radius: 9e-6,
            conductivity: 1e-5,
        };
        let c2 = Cylinder {
            center: [d * 0.5f64.sqrt(), d * 0.5f64.sqrt()],
            radius: 4.5e-6,
            conductivity: 1e-5,
        };
        let forces: Vec<f64> = [4, 8, 16, 32]
            .iter()
            .map(|&n| {
                MultipoleSolution::solve(&[c1, c2], 1e-4, [6.0e3, 0.0], n)
                    .force_torque(1, EPS, 512)
                    .0[0]
            })
            .collect();
        let d1 = (forces[1] - forces[3]).abs();
        let d2 = (forces[2] - forces[3]).abs();
        assert!(
            d2 < 1e-3 * d1.max(1e-30) || d2 < 1e-12 * forces[3].abs(),
            "{forces:?}"
        );
        assert!(d2 < 1e-10 * forces[3].abs(), "{forces:?}");
    }

    #[test]
    fn close_circles_feel_no_torque_obey_action_reaction_and_turn_as_the_paper_says() {
        // Unbounded plane: no electrodes take momentum, so F1 = −F2; circles feel no DC torque.
        // Similar pairs at θ = 45° turn clockwise (F_θ < 0 on particle 2), dissimilar ones
        // counter-clockwise (DESIGN §5).
        let d = 21.25e-6;
        let e0 = 1.0 / 150e-6;
        let scale = EPS * e0 * e0 * 9e-6;
        for (s1, s2, sense) in [(1e-5, 1e-5, -1.0), (1e-3, 1e-3, -1.0), (1e-3, 1e-5, 1.0)] {
            let c1 = Cylinder {
                center: [0.0, 0.0],
                radius: 9e-6,
                conductivity: s1,
            };
            let c2 = Cylinder {
                center: [d * 0.5f64.sqrt(), d * 0.5f64.sqrt()],
                radius: 4.5e-6,
                conductivity: s2,
            };
            let sol = MultipoleSolution::solve(&[c1, c2], 1e-4, [e0, 0.0], 30);
            let (f1, t1) = sol.force_torque(0, EPS, 512);
            let (f2, t2) = sol.force_torque(1, EPS, 512);
            assert!(t1.abs() < 1e-12 * scale * 9e-6 && t2.abs() < 1e-12 * scale * 9e-6);
            assert!((f1[0] + f2[0]).abs() < 1e-10 * scale && (f1[1] + f2[1]).abs() < 1e-10 * scale);
            let f_theta = (-f2[0] + f2[1]) * 0.5f64.sqrt();
            assert!(
                f_theta * sense > 0.1 * scale,
                "σ = ({s1}, {s2}): F_θ = {f_theta:e}"
            );
        }
    }
}

//! Reference solution: circular cylinders of any conductivity (or, in AC, any complex
//! admittivity) in a uniform field in the unbounded plane, by a multipole (Rayleigh)
//! expansion — an independent check of the IIM solver and its forces.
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
//!
//! **AC.** The amplitude `φ̂ = φ_R + j φ_I` (`j` the phase unit, apart from the `i` of `z`)
//! solves `div(σ* grad φ̂) = 0`, `σ* = σ + jωε`, and `K_k = (σ*_k − σ*_f)/(σ*_k + σ*_f)
//! = K_r + j K_i`. Each part is harmonic, `φ_P = Re Φ_P(z)`, so every coefficient becomes a
//! pair `c = c_R + j c_I` of z-complex numbers, with `conj` acting on `z` only. Mode `n` of
//! cylinder k, on `w = a e^{iθ}`, with `Re(s w^{−n}) = a^{−n} Re(conj(s) e^{inθ})`:
//!
//! ```text
//!   φ̂ continuous:            a^n c_n + a^{−n} conj(s_n) = a^n b_n          (b_n: inside)
//!   σ* ∂_r φ̂ continuous:     σ*_f (a^n c_n − a^{−n} conj(s_n)) = σ*_k a^n b_n
//!   ⇒ conj(s_n) = −K a^{2n} c_n,  b_n = (1 − K) c_n   (K passes through conj: it is j-complex),
//!   s_R = −a^{2n} (K_r conj(c_R) − K_i conj(c_I)),  s_I = −a^{2n} (K_r conj(c_I) + K_i conj(c_R)),
//! ```
//!
//! the DC law with the product by `K` taken in `j`; the applied field is real, so `φ_I` has
//! no `Ē0` term. The period-averaged stress is `½ (T(∇φ_R) + T(∇φ_I))`
//! ([`MultipoleSolution::mean_force_torque`]). DC solves keep one part and the same
//! arithmetic, so their results do not depend on the AC extension.

use crate::geometry::Vec2;
use num_complex::Complex64;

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

/// One cylinder in an AC field: centre (m), radius (m) and its 2D Clausius–Mossotti factor
/// `K = (σ*_k − σ*_f)/(σ*_k + σ*_f)` in the phase unit ([`crate::physics::ac::clausius_mossotti`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AcCylinder {
    pub center: Vec2,
    pub radius: f64,
    pub factor: Complex64,
}

/// The coefficients of one part of the potential (DC φ, or Re φ̂ and Im φ̂).
#[derive(Debug, Clone)]
struct Part {
    /// s[k][n-1], n = 1..=order.
    s: Vec<Vec<C>>,
    /// Regular coefficients c[k][n], n = 0..=order, about each centre.
    c: Vec<Vec<C>>,
}

#[derive(Debug, Clone)]
pub struct MultipoleSolution {
    cylinders: Vec<(Vec2, f64)>,
    e0: Vec2,
    /// One part in DC, two (Re, Im) in AC.
    parts: Vec<Part>,
    kappa: Vec<Complex64>,
    /// Largest coefficient change in the last sweep, relative (convergence report).
    pub residual: f64,
    pub sweeps: usize,
}

fn binom(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

/// The product by `k` in the phase unit as a real 2 x 2 matrix on (Re, Im) parts.
fn times(k: Complex64) -> [[f64; 2]; 2] {
    [[k.re, -k.im], [k.im, k.re]]
}

impl MultipoleSolution {
    /// Solves for `order` multipoles per cylinder in the uniform applied field `e0` (V/m).
    pub fn solve(cylinders: &[Cylinder], fluid_conductivity: f64, e0: Vec2, order: usize) -> Self {
        let kappa = cylinders
            .iter()
            .map(|c| {
                let k =
                    (c.conductivity - fluid_conductivity) / (c.conductivity + fluid_conductivity);
                Complex64::new(k, 0.0)
            })
            .collect();
        let geometry = cylinders.iter().map(|c| (c.center, c.radius)).collect();
        Self::iterate(geometry, kappa, e0, order, 1)
    }

    /// The AC amplitude in the applied field amplitude `e0` (V/m, real: the phase origin):
    /// `Re φ̂` and `Im φ̂` ([`MultipoleSolution::potential`], [`MultipoleSolution::potential_im`]).
    pub fn solve_ac(cylinders: &[AcCylinder], e0: Vec2, order: usize) -> Self {
        let kappa = cylinders.iter().map(|c| c.factor).collect();
        let geometry = cylinders.iter().map(|c| (c.center, c.radius)).collect();
        Self::iterate(geometry, kappa, e0, order, 2)
    }

    fn iterate(
        cylinders: Vec<(Vec2, f64)>,
        kappa: Vec<Complex64>,
        e0: Vec2,
        order: usize,
        nparts: usize,
    ) -> Self {
        let nc = cylinders.len();
        let z: Vec<C> = cylinders.iter().map(|c| C::new(c.0[0], c.0[1])).collect();
        let empty = Part {
            s: vec![vec![C::ZERO; order]; nc],
            c: vec![vec![C::ZERO; order + 1]; nc],
        };
        let mut parts = vec![empty; nparts];
        let e0bar = C::new(e0[0], -e0[1]);
        let scale: f64 = cylinders.iter().map(|c| c.1).fold(0.0, f64::max) * e0[0].hypot(e0[1]);
        let (mut residual, mut sweeps) = (f64::INFINITY, 0);
        while residual > 1e-15 && sweeps < 10_000 {
            residual = 0.0;
            // Gauss–Seidel sweep over cylinders.
            for k in 0..nc {
                let mut ck = vec![vec![C::ZERO; order + 1]; nparts];
                // −Ē0 z = −Ē0 z_k − Ē0 w; the applied field is real in AC.
                ck[0][0] = e0bar.mul(z[k]).scale(-1.0);
                ck[0][1] = e0bar.scale(-1.0);
                for j in (0..nc).filter(|&j| j != k) {
                    let d = z[k].add(z[j].scale(-1.0));
                    let dinv = d.inv();
                    // dpow[p] = d^{-p}
                    let mut dpow = vec![C::new(1.0, 0.0); 2 * order + 2];
                    for p in 1..dpow.len() {
                        dpow[p] = dpow[p - 1].mul(dinv);
                    }
                    for (ckp, part) in ck.iter_mut().zip(&parts) {
                        for (n, ckn) in ckp.iter_mut().enumerate() {
                            let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
                            for m in 1..=order {
                                let coef = sign * binom(m + n - 1, n);
                                *ckn = ckn.add(part.s[j][m - 1].mul(dpow[m + n]).scale(coef));
                            }
                        }
                    }
                }
                let a = cylinders[k].1;
                let a2 = a.powi(2);
                let kk = times(kappa[k]);
                let mut a2n = 1.0;
                for n in 1..=order {
                    a2n *= a2;
                    for p in 0..nparts {
                        // s_p = −a^{2n} Σ_q (K)_{pq} conj(c_q): the product by K in j.
                        let mut new = ck[0][n].conj().scale(-kk[p][0] * a2n);
                        for (q, ckq) in ck.iter().enumerate().skip(1) {
                            new = new.add(ckq[n].conj().scale(-kk[p][q] * a2n));
                        }
                        // Compare in field units: s_n w^{-n-1} at |w| = a.
                        let change =
                            new.add(parts[p].s[k][n - 1].scale(-1.0)).norm() / a.powi(n as i32);
                        residual = residual.max(change / scale.max(f64::MIN_POSITIVE));
                        parts[p].s[k][n - 1] = new;
                    }
                }
                for (part, ckp) in parts.iter_mut().zip(ck) {
                    part.c[k] = ckp;
                }
            }
            sweeps += 1;
        }
        Self {
            cylinders,
            e0,
            parts,
            kappa,
            residual,
            sweeps,
        }
    }

    /// Index of the cylinder containing `x`, if any.
    fn inside(&self, x: Vec2) -> Option<usize> {
        self.cylinders
            .iter()
            .position(|c| (x[0] - c.0[0]).hypot(x[1] - c.0[1]) < c.1)
    }

    /// The applied part of `Φ` (`p` = 0) or nothing (`Im φ̂`).
    fn applied(&self, p: usize, value: C) -> C {
        if p == 0 {
            value
        } else {
            C::ZERO
        }
    }

    /// Φ_p'(z) outside all cylinders (φ_p = Re Φ_p, so ∂φ/∂x − i ∂φ/∂y = Φ').
    fn derivative_outside(&self, p: usize, x: Vec2) -> C {
        let z = C::new(x[0], x[1]);
        let mut d = self.applied(p, C::new(-self.e0[0], self.e0[1]));
        for (k, cyl) in self.cylinders.iter().enumerate() {
            let w = z.add(C::new(-cyl.0[0], -cyl.0[1]));
            let winv = w.inv();
            let mut pw = winv; // w^{-n-1} starts at w^{-2} after one multiply
            for (n, sn) in self.parts[p].s[k].iter().enumerate() {
                pw = pw.mul(winv);
                d = d.add(sn.mul(pw).scale(-((n + 1) as f64)));
            }
        }
        d
    }

    /// Part `p` of the potential at `x`, inside or outside the cylinders.
    fn part_potential(&self, p: usize, x: Vec2) -> f64 {
        let z = C::new(x[0], x[1]);
        let Some(part) = self.parts.get(p) else {
            return 0.0;
        };
        match self.inside(x) {
            Some(k) => {
                let cyl = &self.cylinders[k];
                let w = z.add(C::new(-cyl.0[0], -cyl.0[1]));
                // Inside, b_n = (1 − K) c_n, the product taken in j.
                let t = times(Complex64::new(1.0, 0.0) - self.kappa[k]);
                let mut pw = C::new(1.0, 0.0);
                let mut phi = part.c[k][0];
                for n in 1..part.c[k].len() {
                    pw = pw.mul(w);
                    for (q, other) in self.parts.iter().enumerate() {
                        phi = phi.add(other.c[k][n].mul(pw).scale(t[p][q]));
                    }
                }
                phi.re
            }
            None => {
                let mut phi = self.applied(p, C::new(self.e0[0], -self.e0[1]).mul(z).scale(-1.0));
                for (k, cyl) in self.cylinders.iter().enumerate() {
                    let winv = z.add(C::new(-cyl.0[0], -cyl.0[1])).inv();
                    let mut pw = C::new(1.0, 0.0);
                    for sn in &part.s[k] {
                        pw = pw.mul(winv);
                        phi = phi.add(sn.mul(pw));
                    }
                }
                phi.re
            }
        }
    }

    /// Potential φ(x), V, inside or outside the cylinders; in AC `Re φ̂`.
    pub fn potential(&self, x: Vec2) -> f64 {
        self.part_potential(0, x)
    }

    /// `Im φ̂(x)`, V (zero in DC).
    pub fn potential_im(&self, x: Vec2) -> f64 {
        self.part_potential(1, x)
    }

    /// Fluid-side electric field E = −∇φ at a point outside (or on) the cylinders; in AC
    /// `Re Ê`.
    pub fn field_outside(&self, x: Vec2) -> Vec2 {
        let d = self.derivative_outside(0, x);
        [-d.re, d.im]
    }

    /// DEP force (N/m) and torque (N m/m) on cylinder `k`: Maxwell stress
    /// `ε_f (E E − ½|E|² I)` of the fluid-side field integrated over the boundary with `m`
    /// trapezoid points. In AC that of `Re Ê` alone: see [`MultipoleSolution::mean_force_torque`].
    pub fn force_torque(&self, k: usize, permittivity: f64, m: usize) -> (Vec2, f64) {
        self.stress(0, k, permittivity, m)
    }

    /// The period-averaged force and torque `½ (F(Re Ê) + F(Im Ê))` on cylinder `k` of an AC
    /// solution (in DC, half of [`MultipoleSolution::force_torque`]).
    pub fn mean_force_torque(&self, k: usize, permittivity: f64, m: usize) -> (Vec2, f64) {
        let (mut f, mut tq) = ([0.0, 0.0], 0.0);
        for p in 0..self.parts.len() {
            let (fp, tp) = self.stress(p, k, permittivity, m);
            f = [f[0] + 0.5 * fp[0], f[1] + 0.5 * fp[1]];
            tq += 0.5 * tp;
        }
        (f, tq)
    }

    fn stress(&self, p: usize, k: usize, permittivity: f64, m: usize) -> (Vec2, f64) {
        let (center, radius) = self.cylinders[k];
        let (mut f, mut tq) = ([0.0, 0.0], 0.0);
        let ds = std::f64::consts::TAU * radius / m as f64;
        for q in 0..m {
            let t = std::f64::consts::TAU * q as f64 / m as f64;
            let n = [t.cos(), t.sin()];
            let x = [center[0] + radius * n[0], center[1] + radius * n[1]];
            let d = self.derivative_outside(p, x);
            let e = [-d.re, d.im];
            let en = e[0] * n[0] + e[1] * n[1];
            let e2 = e[0] * e[0] + e[1] * e[1];
            let tr = [
                permittivity * (en * e[0] - 0.5 * e2 * n[0]),
                permittivity * (en * e[1] - 0.5 * e2 * n[1]),
            ];
            f[0] += tr[0] * ds;
            f[1] += tr[1] * ds;
            tq += radius * (n[0] * tr[1] - n[1] * tr[0]) * ds;
        }
        (f, tq)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::ac::reference::{BEAD, FLUID, LESS_CONDUCTIVE};
    use crate::physics::ac::{clausius_mossotti, Material};

    const EPS: f64 = 80.0 * crate::physics::EPSILON_0;

    /// Below, near and above the bead's crossover.
    const FREQUENCIES: [f64; 3] = [1e4, 2.24e5, 1e6];

    fn factor(m: Material, f: f64) -> Complex64 {
        clausius_mossotti(m.admittivity(f), FLUID.admittivity(f))
    }

    #[test]
    fn one_ac_cylinder_reproduces_the_closed_form_and_feels_nothing() {
        for m in [BEAD, LESS_CONDUCTIVE] {
            for f in FREQUENCIES {
                let a = 9e-6;
                let k = factor(m, f);
                let cyl = AcCylinder {
                    center: [7e-5, 8e-5],
                    radius: a,
                    factor: k,
                };
                let e0 = 6.0e3;
                let sol = MultipoleSolution::solve_ac(&[cyl], [e0, 0.0], 8);
                for (r, t) in [(0.5 * a, 0.3), (1.5 * a, 2.0), (3.0 * a, -1.0)] {
                    let x = [
                        cyl.center[0] + r * f64::cos(t),
                        cyl.center[1] + r * f64::sin(t),
                    ];
                    // φ̂ = −E0 (r − K a²/r) cos t outside, −E0 (1 − K) r cos t inside,
                    // shifted so that φ̂ = −E0 x far away.
                    let exact = if r > a {
                        -e0 * (r - k * a * a / r) * t.cos()
                    } else {
                        -e0 * (1.0 - k) * r * t.cos()
                    } - e0 * cyl.center[0];
                    let got = Complex64::new(sol.potential(x), sol.potential_im(x));
                    assert!(
                        (got - exact).norm() < 1e-12 * e0 * a,
                        "r = {r}: {got} vs {exact}"
                    );
                }
                let (fm, tq) = sol.mean_force_torque(0, EPS, 256);
                let scale = EPS * e0 * e0 * a;
                assert!(fm[0].hypot(fm[1]) < 1e-12 * scale && tq.abs() < 1e-12 * scale * a);
            }
        }
    }

    #[test]
    fn real_factors_reproduce_the_dc_solution_bit_for_bit() {
        // K_i = 0: Im φ̂ stays zero, Re φ̂ is the DC potential and the mean loads are half
        // the DC loads, to the bit.
        let sf = 1e-4;
        let geometry = [([0.0, 0.0], 9e-6, 1e-3), ([1.3e-5, 1.6e-5], 4.5e-6, 1e-5)];
        let dc: Vec<Cylinder> = geometry
            .iter()
            .map(|&(center, radius, conductivity)| Cylinder {
                center,
                radius,
                conductivity,
            })
            .collect();
        let ac: Vec<AcCylinder> = geometry
            .iter()
            .map(|&(center, radius, s)| AcCylinder {
                center,
                radius,
                factor: Complex64::new((s - sf) / (s + sf), 0.0),
            })
            .collect();
        let (e0, order) = ([6.0e3, 1.0e3], 20);
        let a = MultipoleSolution::solve(&dc, sf, e0, order);
        let b = MultipoleSolution::solve_ac(&ac, e0, order);
        assert_eq!(a.sweeps, b.sweeps);
        for x in [[1e-6, 2e-6], [1.3e-5, 1.7e-5], [-2e-5, 3e-6], [4e-5, 4e-5]] {
            assert_eq!(a.potential(x), b.potential(x));
            assert_eq!(b.potential_im(x), 0.0);
            assert_eq!(a.field_outside(x), b.field_outside(x));
        }
        for k in 0..2 {
            let (f, t) = a.force_torque(k, EPS, 256);
            assert_eq!((f, t), b.force_torque(k, EPS, 256));
            assert_eq!(
                ([0.5 * f[0], 0.5 * f[1]], 0.5 * t),
                b.mean_force_torque(k, EPS, 256)
            );
        }
    }

    #[test]
    fn far_apart_ac_cylinders_obey_the_mean_dipole_laws() {
        // The induced line dipoles p̂_k = 2π ε K_k a_k² Ê and the period average
        // ½ Re(F[p̂₂, Ê₁*]) turn DESIGN §6's law into ½ Re(K₁K₂*) times it. The torque
        // ½ Re(p̂₂ × Ê*) on cylinder 2 in Ê = E0 x̂ + K₁ g (g: cylinder 1's dipole field per
        // unit K₁, g_y = E0 a₁² sin2θ / r²) is 2π ε a₁² a₂² Im K₁ Im K₂ E0² sin2θ / r², zero
        // in DC. Corrections are of relative order (a/r)².
        let (a1, a2, e0) = (9e-6, 4.5e-6, 6.0e3);
        let r = 40.0 * a1;
        for f in FREQUENCIES {
            for (m1, m2) in [
                (BEAD, LESS_CONDUCTIVE),
                (BEAD, BEAD),
                (LESS_CONDUCTIVE, BEAD),
            ] {
                let (k1, k2) = (factor(m1, f), factor(m2, f));
                for theta in [0.0f64, 0.5, 1.2, std::f64::consts::FRAC_PI_2] {
                    let centres = [[0.0, 0.0], [r * theta.cos(), r * theta.sin()]];
                    let cyl: Vec<AcCylinder> = [(a1, k1), (a2, k2)]
                        .iter()
                        .zip(centres)
                        .map(|(&(radius, factor), center)| AcCylinder {
                            center,
                            radius,
                            factor,
                        })
                        .collect();
                    let sol = MultipoleSolution::solve_ac(&cyl, [e0, 0.0], 6);
                    let (fm, tq) = sol.mean_force_torque(1, EPS, 256);
                    let dc =
                        -4.0 * std::f64::consts::PI * EPS * a1 * a1 * a2 * a2 * e0 * e0 / r.powi(3);
                    let amp = 0.5 * (k1 * k2.conj()).re * dc;
                    let (fr, ft) = (amp * (2.0 * theta).cos(), amp * (2.0 * theta).sin());
                    let (er, et) = ([theta.cos(), theta.sin()], [-theta.sin(), theta.cos()]);
                    let got_r = fm[0] * er[0] + fm[1] * er[1];
                    let got_t = fm[0] * et[0] + fm[1] * et[1];
                    // The corrections scale with |K₁K₂| (a/r)², not with Re(K₁K₂*), which
                    // vanishes near a crossover: measured ≤ 1.2 (a₁/r)² |K₁K₂| (0.5 at 224 kHz).
                    let tol = 4.0 * (a1 / r).powi(2) * 0.5 * (k1 * k2).norm() * dc.abs();
                    assert!(
                        (got_r - fr).abs() < tol && (got_t - ft).abs() < tol,
                        "{f} Hz θ={theta}: got ({got_r:e}, {got_t:e}) want ({fr:e}, {ft:e})"
                    );
                    let t_amp =
                        2.0 * std::f64::consts::PI * EPS * (a1 * a2 * e0).powi(2) * k1.im * k2.im
                            / (r * r);
                    let t_want = t_amp * (2.0 * theta).sin();
                    // Measured ≤ 0.35 (a₁/r)⁴ of t_amp.
                    assert!(
                        (tq - t_want).abs() < 2.0 * (a1 / r).powi(4) * t_amp.abs(),
                        "{f} Hz θ={theta}: torque {tq:e} want {t_want:e}"
                    );
                }
            }
        }
    }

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

//! Independent reference: Rayleigh multipole solution for circular cylinders in a uniform
//! field `E0 x̂` in an unbounded medium (complex potential, φ = Re w):
//! ```text
//!   w(z) = −E0 z + Σ_k Σ_{m=1..M} d_km (z − z_k)^(−m)
//! ```
//! Around cylinder k the incident field is `Σ_m c_km ζ^m`, `ζ = z − z_k`; continuity of φ
//! and of σ ∂φ/∂r on |ζ| = a_k give `d_km = −K_k a_k^(2m) conj(c_km)` (`K_k` the
//! Clausius–Mossotti factor). Solved by fixed-point iteration; forces by the trapezoidal
//! rule on each circle with the exact fluid-side field (spectrally accurate).

use std::ops::{Add, AddAssign, Mul, Sub, SubAssign};

/// A minimal complex number (the tests avoid extra dependencies).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct C {
    pub re: f64,
    pub im: f64,
}

impl C {
    pub fn new(re: f64, im: f64) -> Self {
        Self { re, im }
    }
    pub fn conj(self) -> Self {
        Self::new(self.re, -self.im)
    }
    pub fn norm(self) -> f64 {
        self.re.hypot(self.im)
    }
    fn inv(self) -> Self {
        let d = self.re * self.re + self.im * self.im;
        Self::new(self.re / d, -self.im / d)
    }
    pub fn powi(self, n: i32) -> Self {
        let (mut b, mut e) = if n < 0 { (self.inv(), -n) } else { (self, n) };
        let mut r = C::new(1.0, 0.0);
        while e > 0 {
            if e & 1 == 1 {
                r = r * b;
            }
            b = b * b;
            e >>= 1;
        }
        r
    }
}

impl Add for C {
    type Output = C;
    fn add(self, o: C) -> C {
        C::new(self.re + o.re, self.im + o.im)
    }
}
impl Sub for C {
    type Output = C;
    fn sub(self, o: C) -> C {
        C::new(self.re - o.re, self.im - o.im)
    }
}
impl Mul for C {
    type Output = C;
    fn mul(self, o: C) -> C {
        C::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
}
impl Mul<C> for f64 {
    type Output = C;
    fn mul(self, o: C) -> C {
        C::new(self * o.re, self * o.im)
    }
}
impl Mul<f64> for C {
    type Output = C;
    fn mul(self, o: f64) -> C {
        C::new(self.re * o, self.im * o)
    }
}
impl AddAssign for C {
    fn add_assign(&mut self, o: C) {
        *self = *self + o;
    }
}
impl SubAssign for C {
    fn sub_assign(&mut self, o: C) {
        *self = *self - o;
    }
}

pub struct Multipole {
    pub z: Vec<C>,
    pub a: Vec<f64>,
    pub k: Vec<f64>,
    pub e0: f64,
    pub d: Vec<Vec<C>>,
}

fn binom(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

impl Multipole {
    pub fn solve(centres: &[[f64; 2]], radii: &[f64], ks: &[f64], e0: f64, order: usize) -> Self {
        let z: Vec<C> = centres.iter().map(|c| C::new(c[0], c[1])).collect();
        let n = z.len();
        let mut d = vec![vec![C::new(0.0, 0.0); order + 1]; n];
        for _ in 0..500 {
            let mut next = d.clone();
            let mut change = 0.0f64;
            for k in 0..n {
                for m in 1..=order {
                    // Incident coefficient of ζ^m at z_k.
                    let mut c = if m == 1 {
                        C::new(-e0, 0.0)
                    } else {
                        C::new(0.0, 0.0)
                    };
                    for l in 0..n {
                        if l == k {
                            continue;
                        }
                        let dd = z[k] - z[l];
                        for (nn, dl) in d[l].iter().enumerate().skip(1) {
                            let sign = if m % 2 == 0 { 1.0 } else { -1.0 };
                            c += *dl * (sign * binom(nn + m - 1, m)) * dd.powi(-((nn + m) as i32));
                        }
                    }
                    let v = (-ks[k] * radii[k].powi(2 * m as i32)) * c.conj();
                    change = change.max((v - d[k][m]).norm());
                    next[k][m] = v;
                }
            }
            d = next;
            if change < 1e-16 * e0 * radii[0] {
                break;
            }
        }
        Self {
            z,
            a: radii.to_vec(),
            k: ks.to_vec(),
            e0,
            d,
        }
    }

    /// φ at a point outside every cylinder.
    pub fn phi(&self, x: [f64; 2]) -> f64 {
        let zz = C::new(x[0], x[1]);
        let mut w = (-self.e0) * zz;
        for (zk, dk) in self.z.iter().zip(&self.d) {
            for (m, dm) in dk.iter().enumerate().skip(1) {
                w += *dm * (zz - *zk).powi(-(m as i32));
            }
        }
        w.re
    }

    /// Fluid-side E at `x`.
    pub fn field(&self, x: [f64; 2]) -> [f64; 2] {
        let zz = C::new(x[0], x[1]);
        let mut dw = C::new(-self.e0, 0.0);
        for (zk, dk) in self.z.iter().zip(&self.d) {
            for (m, dm) in dk.iter().enumerate().skip(1) {
                dw -= *dm * (m as f64) * (zz - *zk).powi(-(m as i32) - 1);
            }
        }
        // w' = φ_x − i φ_y, E = −∇φ.
        [-dw.re, dw.im]
    }

    /// Maxwell-stress force on cylinder k (permittivity `eps`), N/m.
    pub fn force(&self, k: usize, eps: f64) -> [f64; 2] {
        let n = 512;
        let mut f = [0.0; 2];
        for i in 0..n {
            let t = std::f64::consts::TAU * i as f64 / n as f64;
            let nrm = [t.cos(), t.sin()];
            let x = [
                self.z[k].re + self.a[k] * nrm[0],
                self.z[k].im + self.a[k] * nrm[1],
            ];
            let e = self.field(x);
            let en = e[0] * nrm[0] + e[1] * nrm[1];
            let e2 = e[0] * e[0] + e[1] * e[1];
            let w = self.a[k] * std::f64::consts::TAU / n as f64;
            f[0] += w * eps * (en * e[0] - 0.5 * e2 * nrm[0]);
            f[1] += w * eps * (en * e[1] - 0.5 * e2 * nrm[1]);
        }
        f
    }
}

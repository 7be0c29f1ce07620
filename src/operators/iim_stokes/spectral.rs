//! Trigonometric interpolation and differentiation of data at equally spaced curve
//! parameters `t_m = 2πm/N` (N even): spectrally accurate for the smooth periodic force
//! densities of smooth closed boundaries.
//!
//! ```text
//!   q(t) = Σ_m q_m S_N(t − t_m),   S_N(x) = sin(N x/2) / (N tan(x/2))   (S_N(0) = 1)
//! ```
//! (the periodic sinc: the trigonometric interpolant with the Nyquist mode split evenly,
//! Trefethen, *Spectral Methods in MATLAB*, 2000, ch. 3). Derivatives at the nodes multiply
//! the discrete Fourier coefficients by `ik` and `−k²` (the Nyquist mode dropped from the
//! first derivative).

use rustfft::num_complex::Complex64 as C;
use rustfft::FftPlanner;

/// Interpolation weights of the N nodes at parameter `t` (N even).
pub fn weights(n: usize, t: f64) -> Vec<f64> {
    let dt = std::f64::consts::TAU / n as f64;
    // sin(N (t − t_m)/2) = (−1)^m sin(N t/2): one sine for all nodes.
    let s0 = (0.5 * n as f64 * t).sin();
    (0..n)
        .map(|m| {
            let half = 0.5 * (t - m as f64 * dt);
            let tn = half.tan();
            if tn.abs() < 1e-14 {
                1.0
            } else {
                let sign = if m % 2 == 0 { 1.0 } else { -1.0 };
                sign * s0 / (n as f64 * tn)
            }
        })
        .collect()
}

/// The interpolants of D data sets on the same N nodes (N even) as Fourier series
/// `q(t) = Σ_{k=0}^{N/2} (a_k cos kt + b_k sin kt)`, with `a_k − i b_k = 2 q̂_k / N`
/// (`q̂` the DFT) but `a_0 = q̂_0/N`, `a_{N/2} = q̂_{N/2}/N`, `b_{N/2} = 0` (the Nyquist mode
/// split evenly between ±N/2): the same function as `Σ_m q_m S_N(t − t_m)` ([`weights`]), in
/// N + 2 numbers per data set instead of N weights per evaluation point.
#[derive(Debug, Clone, PartialEq)]
pub struct TrigSeries<const D: usize> {
    /// `[a_k, b_k]` of every data set, by k.
    ab: Vec<[[f64; D]; 2]>,
}

impl<const D: usize> TrigSeries<D> {
    pub fn new(q: &[Vec<f64>; D]) -> Self {
        let n = q[0].len();
        // Control counts are multiples of 4; an odd N would need the other kernel.
        assert!(n % 2 == 0 && n > 0, "an even number of nodes");
        let fwd = FftPlanner::new().plan_fft_forward(n);
        let mut ab = vec![[[0.0; D]; 2]; n / 2 + 1];
        let s = 1.0 / n as f64;
        for (d, qd) in q.iter().enumerate() {
            assert_eq!(qd.len(), n, "data sets on the same nodes");
            let mut c: Vec<C> = qd.iter().map(|&v| C::new(v, 0.0)).collect();
            fwd.process(&mut c);
            for (k, e) in ab.iter_mut().enumerate() {
                // The Nyquist mode (k = N/2) is split evenly between ±N/2: cos only.
                let f = if k == 0 || 2 * k == n { s } else { 2.0 * s };
                e[0][d] = f * c[k].re;
                if 2 * k != n {
                    e[1][d] = -f * c[k].im;
                }
            }
        }
        Self { ab }
    }

    /// The D interpolants at the parameter t of `(cos t, sin t)`: `cos kt`, `sin kt` by the
    /// rotation recurrence (error O(k ε), rounding level for the few hundred modes of a
    /// boundary).
    pub fn eval(&self, [c1, s1]: [f64; 2]) -> [f64; D] {
        let mut out = self.ab[0][0];
        let (mut c, mut s) = (1.0, 0.0);
        for [a, b] in &self.ab[1..] {
            (c, s) = (c * c1 - s * s1, s * c1 + c * s1);
            for d in 0..D {
                out[d] += a[d] * c + b[d] * s;
            }
        }
        out
    }
}

/// `(dq/dt, d²q/dt²)` at the nodes.
pub fn derivatives(q: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = q.len();
    let mut planner = FftPlanner::new();
    let (fwd, inv) = (planner.plan_fft_forward(n), planner.plan_fft_inverse(n));
    let mut c: Vec<C> = q.iter().map(|&v| C::new(v, 0.0)).collect();
    fwd.process(&mut c);
    let wave = |k: usize| {
        if 2 * k < n {
            k as f64
        } else {
            k as f64 - n as f64
        }
    };
    let mut d1: Vec<C> = (0..n)
        .map(|k| {
            if 2 * k == n {
                C::new(0.0, 0.0)
            } else {
                c[k] * C::new(0.0, wave(k))
            }
        })
        .collect();
    let mut d2: Vec<C> = (0..n).map(|k| c[k] * (-wave(k) * wave(k))).collect();
    inv.process(&mut d1);
    inv.process(&mut d2);
    let s = 1.0 / n as f64;
    (
        d1.iter().map(|z| z.re * s).collect(),
        d2.iter().map(|z| z.re * s).collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_and_differentiates_trigonometric_polynomials_exactly() {
        let n = 16;
        let f = |t: f64| 0.3 + (2.0 * t).cos() - 0.7 * (5.0 * t).sin() + 0.2 * (7.0 * t).cos();
        let df = |t: f64| -2.0 * (2.0 * t).sin() - 3.5 * (5.0 * t).cos() - 1.4 * (7.0 * t).sin();
        let d2f = |t: f64| -4.0 * (2.0 * t).cos() + 17.5 * (5.0 * t).sin() - 9.8 * (7.0 * t).cos();
        let q: Vec<f64> = (0..n)
            .map(|m| f(m as f64 * std::f64::consts::TAU / n as f64))
            .collect();
        for t in [0.0, 0.1, 1.3, 4.0, 6.2] {
            let w = weights(n, t);
            let v: f64 = w.iter().zip(&q).map(|(a, b)| a * b).sum();
            assert!((v - f(t)).abs() < 1e-13, "t = {t}: {v} vs {}", f(t));
        }
        let g: Vec<f64> = (0..n).map(|m| (m as f64 * 0.9).sin().exp()).collect();
        let series = TrigSeries::new(&[q.clone(), g.clone()]);
        for t in [
            0.0,
            0.1,
            1.3,
            4.0,
            6.2,
            std::f64::consts::TAU / n as f64 * 3.0,
        ] {
            let [vf, vg] = series.eval([t.cos(), t.sin()]);
            assert!((vf - f(t)).abs() < 1e-13, "t = {t}: {vf} vs {}", f(t));
            // Arbitrary data: the same interpolant as the weights, Nyquist mode included.
            let w = weights(n, t);
            let wg: f64 = w.iter().zip(&g).map(|(a, b)| a * b).sum();
            assert!((vg - wg).abs() < 1e-13, "t = {t}: {vg} vs {wg}");
        }
        let (d1, d2) = derivatives(&q);
        for m in 0..n {
            let t = m as f64 * std::f64::consts::TAU / n as f64;
            assert!((d1[m] - df(t)).abs() < 1e-12);
            assert!((d2[m] - d2f(t)).abs() < 1e-11);
        }
    }
}

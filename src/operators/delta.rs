//! Peskin's 4-point regularised delta kernel (Peskin, Acta Numerica 11, 2002, §6):
//!
//! ```text
//!   φ(r) = (3 − 2|r| + √(1 + 4|r| − 4r²)) / 8        |r| ≤ 1
//!   φ(r) = (5 − 2|r| − √(−7 + 12|r| − 4r²)) / 8      1 ≤ |r| ≤ 2
//!   φ(r) = 0                                           otherwise
//! ```
//!
//! It satisfies `Σ_i φ(s − i) = 1`, `Σ_i (s − i) φ(s − i) = 0` and `Σ_i φ(s − i)² = 3/8` for
//! every shift s (even–odd sums ½ each), so interpolation is exact for linear fields and the
//! kernel's self-interaction does not depend on the marker's position within a cell. The 2D
//! kernel is the tensor product `δ_h(x) = φ(x/h) φ(y/h) / h²`.

/// The 1D kernel.
#[inline]
pub fn peskin4(r: f64) -> f64 {
    let a = r.abs();
    if a <= 1.0 {
        (3.0 - 2.0 * a + (1.0 + 4.0 * a - 4.0 * a * a).sqrt()) * 0.125
    } else if a < 2.0 {
        (5.0 - 2.0 * a - (-7.0 + 12.0 * a - 4.0 * a * a).max(0.0).sqrt()) * 0.125
    } else {
        0.0
    }
}

/// Width of the kernel's support in grid points.
pub const SUPPORT: usize = 4;

/// First grid index and the four weights for a point at grid coordinate `s` (the points sit
/// at integer coordinates): indices `base .. base + 4`.
#[inline]
pub fn stencil(s: f64) -> (isize, [f64; SUPPORT]) {
    let base = s.floor() as isize - 1;
    let mut w = [0.0; SUPPORT];
    for (k, wk) in w.iter_mut().enumerate() {
        *wk = peskin4(s - (base + k as isize) as f64);
    }
    (base, w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moment_conditions_hold_for_any_shift() {
        for k in 0..50 {
            let s = 3.0 + k as f64 / 49.0;
            let (base, w) = stencil(s);
            let m0: f64 = w.iter().sum();
            let m1: f64 = (0..4)
                .map(|q| (s - (base + q as isize) as f64) * w[q])
                .sum();
            let m2: f64 = w.iter().map(|x| x * x).sum();
            assert!((m0 - 1.0).abs() < 1e-14, "{m0}");
            assert!(m1.abs() < 1e-14, "{m1}");
            assert!((m2 - 0.375).abs() < 1e-14, "{m2}");
        }
    }
}

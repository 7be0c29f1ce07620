//! Exact, order-independent summation of f64 values: a fixed-point superaccumulator.
//!
//! A finite double is `m · 2^e` with an integer `|m| < 2^53` and `−1074 ≤ e ≤ 971`, so every
//! double is an integer multiple of `2^−1074` below `2^1024`. [`ExactSum`] keeps the sum as
//! that integer, in 32-bit digits held in i64 limbs (Kulisch's long accumulator; the same
//! idea as the reproducible sums of climate codes such as E3SM, and ReproBLAS's binned sums
//! without their truncation):
//!
//! ```text
//!   sum = Σ_i limb_i · 2^(32 i − 1074),   i = 0 … 67       (68 · 32 = 2176 bits)
//! ```
//!
//! Adding a double touches three limbs (53 bits shifted by up to 31), with no carry. Integer
//! addition is associative, so the limbs, and the correctly rounded double they stand for
//! ([`ExactSum::value`]), do not depend on the order of the terms: a sum over ranks formed by
//! adding each rank's accumulator (an MPI integer reduction, [`crate::Comm::exact_sums`]) is
//! bitwise the same for any rank count and any distribution of the terms.
//!
//! Headroom: each limb absorbs at most `2^32` per term, so [`ExactSum::add`] carries the limbs
//! every `2^30` terms and an i64 never overflows; the top limb keeps 78 bits above the largest
//! double for the sign and for sums of up to `2^70` terms. Non-finite terms are counted apart:
//! the value is NaN if any NaN or both infinities were added, else the infinity.

/// Limbs of 32-bit digits from `2^−1074` upwards.
pub(crate) const LIMBS: usize = 68;
/// Weight of limb 0.
const BASE: i32 = -1074;
/// Terms between carry propagations (each adds < 2^32 to a limb, so limbs stay below 2^62).
const CARRY_EVERY: u32 = 1 << 30;
/// Words of an accumulator as sent through an integer reduction: limbs, NaNs, +∞, −∞.
pub(crate) const WORDS: usize = LIMBS + 3;

/// An exact sum of doubles; see the module documentation.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExactSum {
    limbs: [i64; LIMBS],
    nan: i64,
    pos_inf: i64,
    neg_inf: i64,
    pending: u32,
}

impl Default for ExactSum {
    fn default() -> Self {
        Self::new()
    }
}

impl ExactSum {
    pub const fn new() -> Self {
        Self {
            limbs: [0; LIMBS],
            nan: 0,
            pos_inf: 0,
            neg_inf: 0,
            pending: 0,
        }
    }

    /// Adds `x` exactly.
    #[inline]
    pub fn add(&mut self, x: f64) {
        let bits = x.to_bits();
        let field = ((bits >> 52) & 0x7ff) as i32;
        let frac = bits & ((1u64 << 52) - 1);
        if field == 0x7ff {
            if frac != 0 {
                self.nan += 1;
            } else if x > 0.0 {
                self.pos_inf += 1;
            } else {
                self.neg_inf += 1;
            }
            return;
        }
        let (m, e) = if field == 0 {
            (frac, -1074)
        } else {
            (frac | (1u64 << 52), field - 1075)
        };
        if m == 0 {
            return;
        }
        let b = (e - BASE) as usize;
        let (i, s) = (b / 32, b % 32);
        let v = u128::from(m) << s;
        let digits = [
            (v & 0xffff_ffff) as i64,
            ((v >> 32) & 0xffff_ffff) as i64,
            (v >> 64) as i64,
        ];
        if bits >> 63 == 0 {
            for (l, d) in self.limbs[i..i + 3].iter_mut().zip(digits) {
                *l += d;
            }
        } else {
            for (l, d) in self.limbs[i..i + 3].iter_mut().zip(digits) {
                *l -= d;
            }
        }
        self.pending += 1;
        if self.pending == CARRY_EVERY {
            self.carry();
        }
    }

    /// Adds every value of `xs`.
    pub fn add_all(&mut self, xs: &[f64]) {
        for &x in xs {
            self.add(x);
        }
    }

    /// Adds another accumulator (exact).
    pub fn merge(&mut self, other: &ExactSum) {
        let mut o = other.clone();
        o.carry();
        self.carry();
        for (a, b) in self.limbs.iter_mut().zip(&o.limbs) {
            *a += b;
        }
        self.nan += o.nan;
        self.pos_inf += o.pos_inf;
        self.neg_inf += o.neg_inf;
        self.carry();
    }

    /// Propagates carries so that limbs 0 … 66 lie in `[0, 2^32)`; the top limb holds the
    /// sign. The number represented does not change.
    fn carry(&mut self) {
        for i in 0..LIMBS - 1 {
            let c = self.limbs[i] >> 32;
            self.limbs[i] -= c << 32;
            self.limbs[i + 1] += c;
        }
        self.pending = 0;
    }

    /// The accumulator as integer words for a sum reduction (carried, so that adding up to
    /// 2^30 of them cannot overflow).
    pub(crate) fn to_words(&self) -> [i64; WORDS] {
        let mut a = self.clone();
        a.carry();
        let mut w = [0i64; WORDS];
        w[..LIMBS].copy_from_slice(&a.limbs);
        w[LIMBS] = a.nan;
        w[LIMBS + 1] = a.pos_inf;
        w[LIMBS + 2] = a.neg_inf;
        w
    }

    /// The accumulator of a reduced sum of [`ExactSum::to_words`].
    pub(crate) fn from_words(w: &[i64]) -> Self {
        let mut limbs = [0i64; LIMBS];
        limbs.copy_from_slice(&w[..LIMBS]);
        let mut a = Self {
            limbs,
            nan: w[LIMBS],
            pos_inf: w[LIMBS + 1],
            neg_inf: w[LIMBS + 2],
            pending: 0,
        };
        a.carry();
        a
    }

    /// The exact sum rounded to the nearest double (ties to even); ±∞ beyond the range.
    pub fn value(&self) -> f64 {
        if self.nan > 0 || (self.pos_inf > 0 && self.neg_inf > 0) {
            return f64::NAN;
        }
        if self.pos_inf > 0 {
            return f64::INFINITY;
        }
        if self.neg_inf > 0 {
            return f64::NEG_INFINITY;
        }
        let mut a = self.clone();
        a.carry();
        let negative = a.limbs[LIMBS - 1] < 0;
        if negative {
            // −x: negate every limb and carry again; the top limb becomes non-negative.
            a.limbs.iter_mut().for_each(|l| *l = -*l);
            a.carry();
        }
        let Some(t) = a.limbs.iter().rposition(|&l| l != 0) else {
            return 0.0;
        };
        // The top 96 bits (limbs t, t−1, t−2) and a sticky flag for everything below.
        let digit = |i: isize| -> u128 {
            if i < 0 {
                0
            } else {
                a.limbs[i as usize] as u128
            }
        };
        let t = t as isize;
        let top = (digit(t) << 64) | (digit(t - 1) << 32) | digit(t - 2);
        let sticky = t >= 3 && a.limbs[..(t - 2) as usize].iter().any(|&l| l != 0);
        let low = 32 * (t - 2) as i32 + BASE; // weight of top's lowest bit
        let len = 128 - top.leading_zeros() as i32;
        let lead = low + len - 1; // exponent of the leading bit
        if lead > 1023 {
            return if negative {
                f64::NEG_INFINITY
            } else {
                f64::INFINITY
            };
        }
        // Bits kept: 53, or down to 2^−1074 for a subnormal result.
        let keep = if lead >= -1022 { 53 } else { lead + 1075 };
        let shift = len - keep;
        let (mut mant, mut weight) = if shift > 0 {
            let m = top >> shift;
            let rem = top & ((1u128 << shift) - 1);
            let half = 1u128 << (shift - 1);
            let up = rem > half || (rem == half && (sticky || m & 1 == 1));
            (m + u128::from(up), low + shift)
        } else {
            (top << -shift, low + shift)
        };
        if mant >> 53 != 0 {
            mant >>= 1;
            weight += 1;
        }
        if weight + 52 > 1023 && mant >> 52 != 0 {
            return if negative {
                f64::NEG_INFINITY
            } else {
                f64::INFINITY
            };
        }
        let v = mant as f64 * pow2(weight);
        if negative {
            -v
        } else {
            v
        }
    }
}

/// `2^e` exactly, for −1074 ≤ e ≤ 1023.
fn pow2(e: i32) -> f64 {
    if e >= -1022 {
        f64::from_bits(((e + 1023) as u64) << 52)
    } else {
        f64::from_bits(1u64 << (e + 1074))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sum(xs: &[f64]) -> f64 {
        let mut a = ExactSum::new();
        a.add_all(xs);
        a.value()
    }

    /// A small deterministic generator (xorshift), so the tests need no crate.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            self.0
        }
        fn unit(&mut self) -> f64 {
            (self.next() >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    #[test]
    fn cancellation_that_plain_addition_loses_is_exact() {
        assert_eq!(sum(&[1e16, 1.0, -1e16]), 1.0);
        assert_eq!(sum(&[1.0, 2f64.powi(-60), -1.0]), 2f64.powi(-60));
        assert_eq!(sum(&[1e308, 1e308, -1e308]), 1e308);
        assert_eq!(sum(&[f64::MAX, f64::MAX]), f64::INFINITY);
        assert_eq!(sum(&[-f64::MAX, -f64::MAX]), f64::NEG_INFINITY);
        assert_eq!(sum(&[5e-324, 5e-324]), 1e-323);
        assert_eq!(sum(&[f64::MIN_POSITIVE, -5e-324]).to_bits(), {
            (f64::MIN_POSITIVE.to_bits()) - 1
        });
        assert_eq!(sum(&[]), 0.0);
        assert_eq!(sum(&[3.5, -3.5]), 0.0);
        assert_eq!(sum(&[-2.25]), -2.25);
    }

    #[test]
    fn non_finite_terms_give_ieee_results() {
        assert!(sum(&[1.0, f64::NAN]).is_nan());
        assert!(sum(&[f64::INFINITY, f64::NEG_INFINITY]).is_nan());
        assert_eq!(sum(&[f64::INFINITY, -1e300]), f64::INFINITY);
        assert_eq!(sum(&[2.0, f64::NEG_INFINITY]), f64::NEG_INFINITY);
    }

    /// Ties round to even: 2^53 + 1 lies halfway between 2^53 and 2^53 + 2.
    #[test]
    fn halfway_cases_round_to_even() {
        let b = 2f64.powi(53);
        assert_eq!(sum(&[b, 1.0]), b);
        assert_eq!(sum(&[b, 3.0]), b + 4.0);
        // Just above halfway: the sticky bit decides.
        assert_eq!(sum(&[b, 1.0, 2f64.powi(-100)]), b + 2.0);
        assert_eq!(sum(&[-b, -1.0, -(2f64.powi(-100))]), -(b + 2.0));
    }

    /// Against exact integer arithmetic: terms that are multiples of 2^−40 below 2^60 sum
    /// exactly in i128 (scaled by 2^40), and `i128 as f64` rounds to nearest, ties to even.
    #[test]
    fn agrees_with_exact_integer_sums() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        for case in 0..2000 {
            let n = 1 + (rng.next() % 60) as usize;
            let mut exact: i128 = 0;
            let mut xs = Vec::with_capacity(n);
            for _ in 0..n {
                let m = (rng.next() >> 11) as i128; // 53 bits
                let r = rng.next() % 53;
                let l = rng.next() % 21;
                let scaled = (m >> r) << l; // at most 53 significant bits: exact in f64
                let v = if rng.next() & 1 == 0 { scaled } else { -scaled };
                exact += v;
                xs.push(v as f64 / 2f64.powi(40));
            }
            let want = exact as f64 / 2f64.powi(40);
            assert_eq!(sum(&xs).to_bits(), want.to_bits(), "case {case}: {xs:?}");
        }
    }

    /// Any order and any split into partial accumulators gives the same bits.
    #[test]
    fn order_and_grouping_do_not_change_the_bits() {
        let mut rng = Rng(12345);
        let xs: Vec<f64> = (0..5000)
            .map(|_| (rng.unit() - 0.5) * 10f64.powi((rng.next() % 40) as i32 - 20))
            .collect();
        let want = sum(&xs);
        let mut rev = xs.clone();
        rev.reverse();
        assert_eq!(sum(&rev).to_bits(), want.to_bits());
        for parts in [2, 3, 7] {
            let mut total = ExactSum::new();
            for chunk in xs.chunks(xs.len() / parts + 1) {
                let mut a = ExactSum::new();
                a.add_all(chunk);
                let words = a.to_words();
                total.merge(&ExactSum::from_words(&words));
            }
            assert_eq!(total.value().to_bits(), want.to_bits(), "{parts} parts");
        }
        // And it is the correctly rounded sum: compensated summation agrees to an ulp.
        let (mut s, mut c) = (0.0f64, 0.0f64);
        for &x in &xs {
            let y = x - c;
            let t = s + y;
            c = (t - s) - y;
            s = t;
        }
        assert!((s - want).abs() <= f64::EPSILON * want.abs().max(1e-300) * 4.0);
    }

    /// The periodic carry keeps a long sum exact: start just below the carry point.
    #[test]
    fn the_periodic_carry_keeps_long_sums_exact() {
        let mut a = ExactSum::new();
        a.pending = CARRY_EVERY - 5;
        let big = f64::MAX / 8.0;
        for _ in 0..10 {
            a.add(big);
            a.add(-1.5);
        }
        for _ in 0..10 {
            a.add(-big);
        }
        assert_eq!(a.value(), -15.0);
        assert_eq!(a.pending, 25, "one carry after the fifth term");
    }
}

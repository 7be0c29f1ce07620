//! LU factorisation with partial pivoting of a real banded matrix (`kl` sub- and `ku`
//! super-diagonals), as LAPACK's `dgbtrf`/`dgbtrs`, solving for pairs of right-hand sides
//! (the real and imaginary parts of a complex one): row interchanges are applied to the
//! remaining columns only, so U gets `kl + ku` super-diagonals and L is kept as `kl`
//! multipliers per column with the interchange sequence.
//!
//! Row `r` is stored as the window of columns `r − kl ..= r + kl + ku`; every row a pivot
//! search at column `c` can pick (`c ..= c + kl`) covers the columns `c ..= c + kl + ku` the
//! elimination touches, so an interchange is a swap inside both windows. Once factorised,
//! row `r` of U has entries in the columns `r ..= r + kl + ku` only: the factorisation keeps
//! those `kl + ku + 1` per row (the first `kl` of each window are eliminated), and the
//! interchanges as 32-bit indices.

#[derive(Debug, Clone)]
pub struct BandedLu {
    n: usize,
    kl: usize,
    ku: usize,
    /// While factorising, `n` windows of `2 kl + ku + 1` entries; then U, `n` rows of
    /// `kl + ku + 1` entries from the diagonal on.
    a: Vec<f64>,
    /// Multipliers, `kl` per column.
    l: Vec<f64>,
    perm: Vec<u32>,
}

/// A pivot that is exactly zero: the matrix is singular.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("banded LU: zero pivot in column {column} of {n}")]
pub struct Singular {
    pub column: usize,
    pub n: usize,
}

impl BandedLu {
    /// Factorises the `n × n` matrix whose row `r` has the entries `row(r)` (pairs of column
    /// and value; columns within `r − kl ..= r + ku`, repeated columns add up).
    pub fn factor(
        n: usize,
        kl: usize,
        ku: usize,
        mut row: impl FnMut(usize) -> Vec<(usize, f64)>,
    ) -> Result<Self, Singular> {
        assert!(
            u32::try_from(n).is_ok(),
            "banded LU: {n} unknowns exceed 32-bit row indices"
        );
        let w = 2 * kl + ku + 1;
        let mut lu = Self {
            n,
            kl,
            ku,
            a: vec![0.0; n * w],
            l: vec![0.0; n * kl],
            perm: vec![0; n],
        };
        for r in 0..n {
            for (c, v) in row(r) {
                assert!(
                    c + kl >= r && c <= r + ku && c < n,
                    "banded LU: entry ({r}, {c}) outside the band"
                );
                *lu.at(r, c) += v;
            }
        }
        let reach = kl + ku;
        for c in 0..n {
            let last = (c + kl).min(n - 1);
            let mut p = c;
            for r in c + 1..=last {
                if lu.get(r, c).abs() > lu.get(p, c).abs() {
                    p = r;
                }
            }
            lu.perm[c] = p as u32;
            let end = (c + reach).min(n - 1);
            if p != c {
                for col in c..=end {
                    let (x, y) = (lu.get(c, col), lu.get(p, col));
                    *lu.at(c, col) = y;
                    *lu.at(p, col) = x;
                }
            }
            let piv = lu.get(c, c);
            if piv.abs() == 0.0 {
                return Err(Singular { column: c, n });
            }
            for r in c + 1..=last {
                let m = lu.get(r, c) / piv;
                lu.l[c * kl + (r - c - 1)] = m;
                *lu.at(r, c) = 0.0;
                if m.abs() != 0.0 {
                    for col in c + 1..=end {
                        let u = lu.get(c, col);
                        *lu.at(r, col) -= m * u;
                    }
                }
            }
        }
        // Keep each row of U from its diagonal on (rows move towards the front: in place).
        let wu = kl + ku + 1;
        for r in 0..n {
            lu.a.copy_within(r * w + kl..(r + 1) * w, r * wu);
        }
        lu.a.truncate(n * wu);
        lu.a.shrink_to_fit();
        Ok(lu)
    }

    pub fn len(&self) -> usize {
        self.n
    }

    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Position of `(r, c)` in the windows of the factorisation (before U is compacted).
    #[inline]
    fn index(&self, r: usize, c: usize) -> usize {
        r * (2 * self.kl + self.ku + 1) + (c + self.kl - r)
    }

    #[inline]
    fn get(&self, r: usize, c: usize) -> f64 {
        self.a[self.index(r, c)]
    }

    #[inline]
    fn at(&mut self, r: usize, c: usize) -> &mut f64 {
        let i = self.index(r, c);
        &mut self.a[i]
    }

    /// Overwrites each column of `b` (pairs of right-hand sides) with the solution of
    /// `A x = b`.
    pub fn solve(&self, b: &mut [[f64; 2]]) {
        let (n, kl) = (self.n, self.kl);
        assert_eq!(b.len(), n, "banded LU: right-hand side length");
        for c in 0..n {
            b.swap(c, self.perm[c] as usize);
            let bc = b[c];
            let end = (c + kl).min(n - 1);
            for (br, m) in b[c + 1..=end].iter_mut().zip(&self.l[c * kl..]) {
                br[0] -= m * bc[0];
                br[1] -= m * bc[1];
            }
        }
        let reach = self.kl + self.ku;
        for c in (0..n).rev() {
            let end = (c + reach).min(n - 1);
            let first = c * (reach + 1);
            let upper = &self.a[first + 1..=first + (end - c)];
            let s = upper
                .iter()
                .zip(&b[c + 1..=end])
                .fold(b[c], |s, (u, x)| [s[0] - u * x[0], s[1] - u * x[1]]);
            let d = self.a[first];
            b[c] = [s[0] / d, s[1] / d];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A banded matrix with a zero diagonal in places (so pivoting is needed), solved against
    /// a known pair of vectors: error at rounding level.
    #[test]
    fn solves_a_matrix_that_needs_pivoting() {
        let (n, kl, ku) = (40, 3, 2);
        let entry = |r: usize, col: usize| -> f64 {
            if r == col && r % 3 == 1 {
                return 0.0;
            }
            let x = (r * 7 + col * 3) as f64;
            (x * 0.37).sin() + if r == col { 0.1 } else { 0.0 }
        };
        let row = |r: usize| -> Vec<(usize, f64)> {
            (r.saturating_sub(kl)..=(r + ku).min(n - 1))
                .map(|col| (col, entry(r, col)))
                .collect()
        };
        let lu = BandedLu::factor(n, kl, ku, row).unwrap();
        // U keeps its diagonal and kl + ku super-diagonals per row, L kl multipliers per column.
        assert_eq!(lu.a.len(), n * (kl + ku + 1));
        assert_eq!(lu.l.len(), n * kl);
        let x: Vec<[f64; 2]> = (0..n).map(|i| [i as f64, 1.0 - i as f64 * 0.5]).collect();
        let mut b: Vec<[f64; 2]> = (0..n)
            .map(|r| {
                row(r).iter().fold([0.0; 2], |s, &(col, v)| {
                    [s[0] + v * x[col][0], s[1] + v * x[col][1]]
                })
            })
            .collect();
        lu.solve(&mut b);
        let err = b
            .iter()
            .zip(&x)
            .map(|(a, e)| (a[0] - e[0]).abs().max((a[1] - e[1]).abs()))
            .fold(0.0, f64::max);
        assert!(err < 1e-10, "error {err}");
    }

    #[test]
    fn singular_matrix_is_reported() {
        let r = BandedLu::factor(3, 1, 1, |r| if r == 1 { vec![] } else { vec![(r, 1.0)] });
        assert_eq!(r.unwrap_err(), Singular { column: 1, n: 3 });
    }
}

//! Direct solve of the MAC Stokes system of [`super::mac`] (grid units): periodic in x, so a
//! discrete Fourier transform along x decouples it into one banded system in y per
//! wavenumber (constant viscosity; the operator does not change with the particles, so the
//! factorisations are made once). The shift `c ≥ 0` (0 for steady Stokes) is the implicit
//! time derivative `ρ h²/(μ Δt)` of the unsteady Stokes system of a Navier–Stokes step.
//!
//! With `u(i, j) = Σ_k û_k(j) e^{iθ i}`, `θ = 2πk/nx`, `λ = 2 − 2 cos θ`, `a = 1 − e^{−iθ}`:
//! ```text
//!   (c + λ + T_u) û + a p̂ = f̂_u        T_u: −∂yy with the no-slip ghost u(−1) = −u(0)
//!   (c + λ + T_v) v̂ + ∂y⁻ p̂ = f̂_v      v̂ = 0 on the wall rows
//!   ā û − ∂y⁺ v̂ = ĝ                     (−D u = g; g = 0 unless a mass source is given)
//! ```
//! With `a = |a| e^{iφ}` the substitution `p̂ = e^{−iφ} p̃`, `v̂ = e^{−iφ} ṽ` (and the v and
//! continuity rows multiplied by `e^{iφ}`) makes every coefficient real (`|a| = √λ`): one real
//! symmetric system per wavenumber, solved for the real and imaginary parts together.
//! Unknowns of row j are grouped as `(û_j, p̃_j, ṽ_{j+1})`, so the system is block
//! tridiagonal with 3 × 3 blocks and is solved by a block LDLᵀ without pivoting
//! (`ModeSystem`). The mean mode (`k = 0`) decouples: `(c + T_u) û = f̂_u` (the line
//! smoother's column solve), `v̂ = 0`, `p̂_j − p̂_{j−1} = f̂_v(j)`; its pressure constant is
//! fixed by a zero mean. With a mass source g (the immersed interface corrections of the
//! continuity rows), the mean mode has `v̂_{j+1} = v̂_j − ĝ_j` from the bottom wall and
//! `p̂_j − p̂_{j−1} = f̂_v(j) − (c + T_v) v̂_j`; the walls admit only a source of zero total, so
//! its mean is removed first (the discrete solvability condition of the periodic channel).
//!
//! The fields and the solution are real, so only `k ≤ nx/2` is transformed, solved and sent
//! (`X_{nx−k} = conj X_k`), and each real row is transformed by a complex FFT of half its
//! length (`RealFft`).
//!
//! Slabs: the fields arrive in column slabs; they are transposed to row slabs for the
//! transforms along x, and the spectra to wavenumber slabs for the solves in y (and back),
//! each by one personalised all-to-all. Each stage reads the buffer the last exchange
//! received and writes the next one's send buffer directly (the transforms a few rows at a
//! time, in cache); on one rank an exchange swaps the two buffers. Every transform and solve
//! sees whole rows or whole wavenumbers in an order that does not depend on the slabs, so
//! the result is bitwise the same on any number of ranks.

use super::line_mg::{ColumnBc, ColumnSolver};
use super::StokesVec;
use crate::solvers::banded::Singular;
use decomposition::{Comm, Field};
use rustfft::num_complex::Complex64 as C;
use rustfft::{Fft, FftPlanner};
use std::fmt;
use std::ops::Range;
use std::sync::Arc;

/// Rows transformed together: a tile of `T` rows of every field is gathered from the
/// column-ordered transpose buffer (reading `T` consecutive values per column) and
/// scattered to the wavenumber-ordered one (`T` consecutive rows per wavenumber), so both
/// buffers are read and written in runs while the tile stays in cache.
const T: usize = 8;

/// Splits `n` items over `p` ranks as evenly as possible (ranges may be empty).
fn split(n: usize, p: usize) -> Vec<Range<usize>> {
    (0..p).map(|r| r * n / p..(r + 1) * n / p).collect()
}

/// The owner of each of `n` items under the ranges `parts`.
fn owners(parts: &[Range<usize>], n: usize) -> Vec<usize> {
    (0..n)
        .map(|j| parts.iter().position(|p| p.contains(&j)).expect("owner"))
        .collect()
}

/// Where each rank's block starts in a transpose buffer of blocks of `per(r)` values.
fn offsets(ranks: usize, mut per: impl FnMut(usize) -> usize) -> Vec<usize> {
    let mut o = vec![0; ranks];
    for r in 1..ranks {
        o[r] = o[r - 1] + per(r - 1);
    }
    o
}

/// Transforms of real rows of length `n` (samples `x_i`, spectra `X_k = Σ_i x_i e^{−2πiki/n}`
/// for `k ≤ n/2`; the rest is `X_{n−k} = conj X_k`).
///
/// Even `n = 2m`: the row is packed as `m` complex samples `z_q = x_{2q} + i x_{2q+1}` (the
/// real row's own memory) and transformed by one complex FFT of length m, `Z`. With
/// `E_k = (Z_k + conj Z_{m−k})/2` and `O_k = (Z_k − conj Z_{m−k})/(2i)` the transforms of the
/// even and odd samples (indices mod m), `X_k = E_k + e^{−2πik/n} O_k` for `k = 0 ..= m`.
/// The inverse runs the other way: `Z_k = E'_k + i O'_k` with `E'_k = X_k + conj X_{m−k}`,
/// `O'_k = (X_k − conj X_{m−k}) e^{2πik/n}` (`k < m`, since `X_{k+m} = conj X_{m−k}`), and
/// the unnormalised inverse of length m gives `z_q = n (x_{2q} + i x_{2q+1})`. Half the
/// arithmetic and memory of a complex transform of each real row.
///
/// Odd `n`: a complex transform of length n of the row with zero imaginary parts (the
/// inverse from the Hermitian spectrum, its real part).
struct RealFft {
    n: usize,
    /// Complex samples per row: `n/2` for even n, n for odd n.
    len: usize,
    forward: Arc<dyn Fft<f64>>,
    inverse: Arc<dyn Fft<f64>>,
    /// Even n, `k = 0 ..= n/2`: `−(i/2) e^{−2πik/n}` (so `X_k = (Z_k + conj Z_{m−k})/2 +
    /// split_k (Z_k − conj Z_{m−k})`) and `i e^{2πik/n}` (`Z_k = E'_k + merge_k (X_k − conj
    /// X_{m−k})`).
    split: Vec<C>,
    merge: Vec<C>,
    scratch: usize,
}

impl RealFft {
    fn new(n: usize) -> Self {
        let len = if n % 2 == 0 { n / 2 } else { n };
        let mut planner = FftPlanner::new();
        let (forward, inverse) = (planner.plan_fft_forward(len), planner.plan_fft_inverse(len));
        let twiddle = |k: usize| {
            let t = std::f64::consts::TAU * k as f64 / n as f64;
            C::new(t.cos(), -t.sin())
        };
        let (split, merge) = if n % 2 == 0 {
            let i = C::new(0.0, 1.0);
            (0..=n / 2)
                .map(|k| (-0.5 * i * twiddle(k), i * twiddle(k).conj()))
                .unzip()
        } else {
            (Vec::new(), Vec::new())
        };
        let scratch = forward
            .get_inplace_scratch_len()
            .max(inverse.get_inplace_scratch_len());
        Self {
            n,
            len,
            forward,
            inverse,
            split,
            merge,
            scratch,
        }
    }

    fn packed(&self) -> bool {
        self.len != self.n
    }

    /// Puts sample `x_i` into a row's complex storage.
    #[inline]
    fn load(&self, row: &mut [C], i: usize, x: f64) {
        if !self.packed() {
            row[i] = C::new(x, 0.0);
        } else if i % 2 == 0 {
            row[i / 2].re = x;
        } else {
            row[i / 2].im = x;
        }
    }

    /// `X_k` (`k ≤ n/2`) of a row after the forward transform.
    #[inline]
    fn spectrum(&self, row: &[C], k: usize) -> C {
        if !self.packed() {
            return row[k];
        }
        let m = self.len;
        let (z, zc) = (row[k % m], row[(m - k) % m].conj());
        0.5 * (z + zc) + self.split[k] * (z - zc)
    }

    /// The input `Z_k` (`k < len`) of the inverse transform, from the spectrum `x(k)`,
    /// `k ≤ n/2`.
    #[inline]
    fn merged(&self, k: usize, x: impl Fn(usize) -> C) -> C {
        if !self.packed() {
            return if 2 * k <= self.n {
                x(k)
            } else {
                x(self.n - k).conj()
            };
        }
        let (xk, xc) = (x(k), x(self.len - k).conj());
        (xk + xc) + self.merge[k] * (xk - xc)
    }

    /// `n x_i` of a row after the inverse transform.
    #[inline]
    fn sample(&self, row: &[C], i: usize) -> f64 {
        if !self.packed() {
            row[i].re
        } else if i % 2 == 0 {
            row[i / 2].re
        } else {
            row[i / 2].im
        }
    }
}

/// The real system of one wavenumber `k ≠ 0`, block-tridiagonal in the blocks of row j,
/// `x_j = (û_j, p̃_j, ṽ_{j+1})`, factorised as a block LDLᵀ: `S_0 = D_0`,
/// `S_j = D_j − B_j S_{j−1}⁻¹ B_jᵀ`, keeping `W_j = S_j⁻¹` (symmetric 3 × 3, 6 numbers).
///
/// With `lam = λ + c`, `a = |a| = √λ`, `d_j` = 3 on the rows next to a wall and 2 elsewhere:
/// ```text
///   D_j = [lam + d_j   a    0      ]      B_j y = (−y_u, y_v, −β_j y_v)
///         [a           0    −β_j   ]      (rows of block j, columns of block j − 1)
///         [0           −β_j lam + 2]
/// ```
/// `β_j = 1`, except in the top row `j = ny − 1` whose `ṽ_ny` is the wall: there `β = 0` and
/// the v row is the identity, so that `ṽ_ny = 0` and the padding changes nothing. Every
/// `S_j` is invertible without pivoting: `det S_j` is the ratio of the determinants of the
/// leading principal submatrices through blocks j and j − 1, each the saddle-point system of
/// the rows below with a symmetric positive definite velocity part and a constraint of full
/// rank (in continuity rows 0 … j the columns of `ṽ_1 … ṽ_{j+1}` are triangular with −1 on
/// the diagonal; in the top block, where `β = 0`, the `|a| I` of the `û` columns, `|a| > 0`
/// for `k ≠ 0`, gives the full rank). Invertible is not yet stable: that no pivoting is
/// needed is measured (the unit test's backward error against the pivoted banded LU).
///
/// The solve: `w_j = W_j (b_j − B_j w_{j−1})` upwards, then `x_j = w_j − W_j B_{j+1}ᵀ x_{j+1}`
/// downwards. 6 numbers per block against the 14 per unknown of a banded LU with pivoting
/// (whose band of 3 + 3 diagonals grows to 6 super-diagonals): the solves of all of a rank's
/// wavenumbers read a seventh of the memory, and the recurrence takes one 3 × 3 product per
/// block instead of one division and a chain of six updates per unknown.
#[derive(Debug, Clone)]
struct ModeSystem {
    /// `W_j` as `[uu, up, uv, pp, pv, vv]`.
    w: Vec<[f64; 6]>,
}

/// The inverse of the symmetric 3 × 3 matrix `[uu, up, uv, pp, pv, vv]` (by its cofactors),
/// `None` when singular.
fn inverse3(s: [f64; 6]) -> Option<[f64; 6]> {
    let [a, b, c, d, e, f] = s;
    let (ca, cb, cc) = (d * f - e * e, c * e - b * f, b * e - c * d);
    let det = a * ca + b * cb + c * cc;
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let r = 1.0 / det;
    Some([
        ca * r,
        cb * r,
        cc * r,
        (a * f - c * c) * r,
        (b * c - a * e) * r,
        (a * d - b * b) * r,
    ])
}

impl ModeSystem {
    /// The factorisation for wavenumber `k ≠ 0` of `nx` (shift `c`).
    fn new(k: usize, nx: usize, ny: usize, shift: f64) -> Result<Self, Singular> {
        let (_, a) = phase(k, nx);
        let lam = a * a + shift;
        let mut w: Vec<[f64; 6]> = Vec::with_capacity(ny);
        for j in 0..ny {
            let top = j + 1 == ny;
            let beta = if top { 0.0 } else { 1.0 };
            let d = if j == 0 || top { 3.0 } else { 2.0 };
            let vv = if top { 1.0 } else { lam + 2.0 };
            let mut s = [lam + d, a, 0.0, 0.0, -beta, vv];
            if let Some(&[wuu, _, wuv, _, _, wvv]) = w.last() {
                // B_j W_{j−1} B_jᵀ, from B_j y = (−y_u, y_v, −β y_v).
                s[0] -= wuu;
                s[1] += wuv;
                s[2] -= beta * wuv;
                s[3] -= wvv;
                s[4] += beta * wvv;
                s[5] -= beta * beta * wvv;
            }
            w.push(inverse3(s).ok_or(Singular {
                column: 3 * j,
                n: 3 * ny - 1,
            })?);
        }
        Ok(Self { w })
    }

    /// Overwrites `b` (`3 ny` values: `(û_j, p̃_j, ṽ_{j+1})` of each row j, `ṽ_ny` zero) with
    /// the solution; the real coefficients act on the real and imaginary parts alike.
    fn solve(&self, b: &mut [C]) {
        let ny = self.w.len();
        assert_eq!(b.len(), 3 * ny, "Fourier Stokes: right-hand side length");
        let mut prev: Option<(C, C)> = None;
        for (j, (x, w)) in b.chunks_exact_mut(3).zip(&self.w).enumerate() {
            let beta = if j + 1 == ny { 0.0 } else { 1.0 };
            let (mut yu, mut yp, mut yv) = (x[0], x[1], x[2]);
            if let Some((wu, wv)) = prev {
                yu += wu;
                yp -= wv;
                yv += beta * wv;
            }
            let [uu, up, uv, pp, pv, vv] = *w;
            x[0] = uu * yu + up * yp + uv * yv;
            x[1] = up * yu + pp * yp + pv * yv;
            x[2] = uv * yu + pv * yp + vv * yv;
            prev = Some((x[0], x[2]));
        }
        for j in (0..ny - 1).rev() {
            let beta = if j + 2 == ny { 0.0 } else { 1.0 };
            let (lo, hi) = b.split_at_mut(3 * j + 3);
            let x = &mut lo[3 * j..];
            // −B_{j+1}ᵀ x_{j+1} = (x_u, 0, β x_v − x_p) of row j + 1.
            let (tu, tv) = (hi[0], beta * hi[2] - hi[1]);
            let [uu, up, uv, _, pv, vv] = self.w[j];
            x[0] += uu * tu + uv * tv;
            x[1] += up * tu + pv * tv;
            x[2] += uv * tu + vv * tv;
        }
    }
}

pub struct FourierStokes {
    nx: usize,
    ny: usize,
    rank: usize,
    cols: Vec<Range<usize>>,
    rows: Vec<Range<usize>>,
    modes: Vec<Range<usize>>,
    /// The rank of each row and of each wavenumber `k ≤ nx/2`.
    row_owner: Vec<usize>,
    mode_owner: Vec<usize>,
    fft: RealFft,
    /// Factorisations of this rank's wavenumbers with their phase `e^{iφ}` (`None` for k = 0).
    systems: Vec<Option<(ModeSystem, C)>>,
    /// `c + T_u` of the mean mode.
    mean_u: ColumnSolver,
    shift: f64,
    scratch: Scratch,
}

/// Buffers reused from solve to solve (a solve allocates nothing once they have grown).
#[derive(Default)]
struct Scratch {
    /// The transpose buffers; each exchange leaves its result in `recv` and `send` free.
    send: Vec<f64>,
    recv: Vec<f64>,
    /// A tile of real rows in the transforms' complex storage, and the transforms' scratch.
    tile: Vec<C>,
    fft: Vec<C>,
    /// One wavenumber's right-hand side / solution, and the mean mode's parts.
    b: Vec<C>,
    mean: [Vec<C>; 6],
    column: Vec<f64>,
}

impl fmt::Debug for FourierStokes {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("FourierStokes")
            .field("nx", &self.nx)
            .field("ny", &self.ny)
            .field("modes", &self.modes[self.rank])
            .finish()
    }
}

/// `e^{iφ}` with `a = 1 − e^{−iθ} = |a| e^{iφ}`, and `|a|`, of wavenumber `k ≠ 0`.
fn phase(k: usize, nx: usize) -> (C, f64) {
    let theta = std::f64::consts::TAU * k as f64 / nx as f64;
    let a = C::new(1.0 - theta.cos(), theta.sin());
    let m = a.norm();
    (a / m, m)
}

/// The mean mode: `û` from `T_u û = f̂_u` (real and imaginary parts in turn, through `tmp`),
/// `v̂` from the mass source `ĝ` (zero without one, its total removed), and `p̂` (zero mean).
#[allow(clippy::too_many_arguments)]
fn mean_mode(
    tu: &ColumnSolver,
    shift: f64,
    tmp: &mut Vec<f64>,
    fu: &[C],
    fv: &[C],
    g: Option<&[C]>,
    u: &mut [C],
    p: &mut [C],
    v: &mut [C],
) {
    let ny = fu.len();
    tmp.clear();
    tmp.extend(fu.iter().map(|z| z.re));
    tu.solve(tmp);
    for (uj, &r) in u.iter_mut().zip(tmp.iter()) {
        *uj = C::new(r, 0.0);
    }
    tmp.clear();
    tmp.extend(fu.iter().map(|z| z.im));
    tu.solve(tmp);
    for (uj, &i) in u.iter_mut().zip(tmp.iter()) {
        uj.im = i;
    }
    v.iter_mut().for_each(|x| *x = C::new(0.0, 0.0));
    if let Some(g) = g {
        let gm = g.iter().sum::<C>() / ny as f64;
        for j in 0..ny - 1 {
            v[j + 1] = v[j] - (g[j] - gm);
        }
    }
    p[0] = C::new(0.0, 0.0);
    for j in 1..ny {
        let above = if j + 1 < ny {
            v[j + 1]
        } else {
            C::new(0.0, 0.0)
        };
        let tv = (shift + 2.0) * v[j] - v[j - 1] - above;
        p[j] = p[j - 1] + fv[j] - tv;
    }
    let mean = p.iter().sum::<C>() / ny as f64;
    p.iter_mut().for_each(|x| *x -= mean);
}

/// Visits `(j, f̂_u, f̂_v, ĝ)` of the wavenumber `kl` of this rank in order of j, from the
/// blocks received from each rank (`from[r]` onwards, `nf` complex fields per (kl, row)).
fn visit(
    rows: &[Range<usize>],
    from: &[usize],
    fin: &[f64],
    nf: usize,
    kl: usize,
    mut f: impl FnMut(usize, C, C, C),
) {
    for (r, rows) in rows.iter().enumerate() {
        let o = from[r] + 2 * nf * kl * rows.len();
        let block = &fin[o..o + 2 * nf * rows.len()];
        for (j, z) in rows.clone().zip(block.chunks_exact(2 * nf)) {
            let g = if nf == 3 {
                C::new(z[4], z[5])
            } else {
                C::new(0.0, 0.0)
            };
            f(j, C::new(z[0], z[1]), C::new(z[2], z[3]), g);
        }
    }
}

impl FourierStokes {
    /// Factorises the systems of this rank's wavenumbers; `cols[r]` are rank r's columns.
    pub fn new(
        nx: usize,
        ny: usize,
        rank: usize,
        cols: Vec<Range<usize>>,
    ) -> Result<Self, Singular> {
        Self::with_shift(nx, ny, rank, cols, 0.0)
    }

    /// The same for `(c − Δ) u + G p = f`, `c = shift ≥ 0` (grid units).
    pub fn with_shift(
        nx: usize,
        ny: usize,
        rank: usize,
        cols: Vec<Range<usize>>,
        shift: f64,
    ) -> Result<Self, Singular> {
        assert!(
            ny >= 2,
            "the Fourier Stokes solve needs at least two cell rows"
        );
        let p = cols.len();
        let modes = split(nx / 2 + 1, p);
        let systems = modes[rank]
            .clone()
            .map(|k| {
                (k > 0)
                    .then(|| ModeSystem::new(k, nx, ny, shift).map(|s| (s, phase(k, nx).0)))
                    .transpose()
            })
            .collect::<Result<_, _>>()?;
        let rows = split(ny, p);
        Ok(Self {
            nx,
            ny,
            rank,
            row_owner: owners(&rows, ny),
            mode_owner: owners(&modes, nx / 2 + 1),
            rows,
            cols,
            modes,
            fft: RealFft::new(nx),
            systems,
            mean_u: ColumnSolver::with_shift(ColumnBc::DirichletHalf, ny, shift),
            shift,
            scratch: Scratch::default(),
        })
    }

    /// The same solver for another shift (refactorises this rank's wavenumbers).
    pub fn reshifted(&self, shift: f64) -> Result<Self, Singular> {
        Self::with_shift(self.nx, self.ny, self.rank, self.cols.clone(), shift)
    }

    /// The shift `c` of the factorised systems.
    pub fn shift(&self) -> f64 {
        self.shift
    }

    /// Solves `(c − Δ)u + Gp = (fu, fv)`, `−D u = 0` into `x` (owned values; halos untouched).
    /// The pressure has zero mean; the wall rows of v are zero (those of `fv` are ignored).
    pub fn solve(&mut self, comm: &Comm, fu: &Field, fv: &Field, x: &mut StokesVec) {
        self.solve_with_source(comm, fu, fv, None, x);
    }

    /// The same with the continuity rows `−D u = g` (`g` on cells; its mean is removed, see
    /// the module notes).
    pub fn solve_with_source(
        &mut self,
        comm: &Comm,
        fu: &Field,
        fv: &Field,
        g: Option<&Field>,
        x: &mut StokesVec,
    ) {
        let (nx, ny, me) = (self.nx, self.ny, self.rank);
        let ranks = self.cols.len();
        let my_cols = self.cols[me].clone();
        let (nr, nm) = (self.rows[me].len(), self.modes[me].len());
        let nk = nx / 2 + 1;
        let zero = C::new(0.0, 0.0);
        let (fft, len) = (&self.fft, self.fft.len);
        let sc_ = &mut self.scratch;
        sc_.fft.resize(fft.scratch, zero);
        let gh = fu.layout().ghost;
        // Fields carried through the transforms: (f_u, f_v[, g]).
        let nf = if g.is_some() { 3 } else { 2 };

        // Column slabs → row slabs: (fu, fv, g) of rows j < ny (row 0 of v is a wall: zero).
        sc_.send.clear();
        for rows in &self.rows {
            for i in my_cols.clone() {
                let (cu, cv) = (fu.column(i as isize), fv.column(i as isize));
                let cg = g.map(|g| (g.column(i as isize), g.layout().ghost));
                for j in rows.clone() {
                    let fvj = if j == 0 { 0.0 } else { cv[gh + j] };
                    sc_.send.extend([cu[gh + j], fvj]);
                    if let Some((cg, gg)) = cg {
                        sc_.send.push(cg[gg + j]);
                    }
                }
            }
        }
        let sc: Vec<usize> = self
            .rows
            .iter()
            .map(|rw| nf * my_cols.len() * rw.len())
            .collect();
        let rc: Vec<usize> = self.cols.iter().map(|c| nf * c.len() * nr).collect();
        comm.all_to_all_f64_swap(&mut sc_.send, &sc, &rc, &mut sc_.recv);

        // Transforms of this rank's rows, T at a time: received in the order of columns i
        // (all ranks' columns in turn), then row, then field; the spectra k ≤ nx/2 go out
        // wavenumber-major, (k, row, field) to the owner of k, so that each wavenumber's
        // column arrives contiguous from every rank. Every value of the buffer is written.
        let to = offsets(ranks, |r| 2 * nf * nr * self.modes[r].len());
        sc_.send.resize(2 * nf * nr * nk, 0.0);
        for jl0 in (0..nr).step_by(T) {
            let q = nf * T.min(nr - jl0);
            sc_.tile.resize(q * len, zero);
            let tile = &mut sc_.tile[..q * len];
            for i in 0..nx {
                let o = nf * (i * nr + jl0);
                for (row, &v) in tile.chunks_exact_mut(len).zip(&sc_.recv[o..o + q]) {
                    fft.load(row, i, v);
                }
            }
            fft.forward.process_with_scratch(tile, &mut sc_.fft);
            for k in 0..nk {
                let r = self.mode_owner[k];
                let o = to[r] + 2 * nf * ((k - self.modes[r].start) * nr + jl0);
                let out = &mut sc_.send[o..o + 2 * q];
                for (z, row) in out.chunks_exact_mut(2).zip(tile.chunks_exact(len)) {
                    let s = fft.spectrum(row, k);
                    z[0] = s.re;
                    z[1] = s.im;
                }
            }
        }
        let sc: Vec<usize> = self.modes.iter().map(|m| 2 * nf * nr * m.len()).collect();
        let rc: Vec<usize> = self.rows.iter().map(|rw| 2 * nf * rw.len() * nm).collect();
        comm.all_to_all_f64_swap(&mut sc_.send, &sc, &rc, &mut sc_.recv);

        // Solve per wavenumber. Received from each rank r in turn, wavenumber-major within:
        // field f of (kl, j) at `from[r] + 2 (nf (kl nr_r + j − row0_r) + f)`. (û, p̂, v̂) go
        // out to the row slabs: to rank r, (kl, j ∈ rows[r], field) pairs of f64 at
        // `to[r] + 6 (kl nr_r + j − row0_r) + 2 f`.
        let from = offsets(ranks, |r| 2 * nf * nm * self.rows[r].len());
        let to = offsets(ranks, |r| 6 * nm * self.rows[r].len());
        sc_.send.resize(6 * nm * ny, 0.0);
        sc_.b.resize(3 * ny, zero);
        let (fin, send) = (&sc_.recv, &mut sc_.send);
        for (kl, sys) in self.systems.iter().enumerate() {
            let mut put = |j: usize, f: usize, z: C| {
                let r = self.row_owner[j];
                let rows = &self.rows[r];
                let o = to[r] + 6 * (kl * rows.len() + j - rows.start) + 2 * f;
                send[o] = z.re;
                send[o + 1] = z.im;
            };
            match sys {
                None => {
                    let [fu_0, fv_0, g_0, u0, p0, v0] = &mut sc_.mean;
                    for v in [&mut *fu_0, &mut *fv_0, &mut *g_0] {
                        v.clear();
                    }
                    visit(&self.rows, &from, fin, nf, kl, |_, u, v, g| {
                        fu_0.push(u);
                        fv_0.push(v);
                        g_0.push(g);
                    });
                    for v in [&mut *u0, &mut *p0, &mut *v0] {
                        v.resize(ny, zero);
                    }
                    let g_0 = (nf == 3).then_some(&g_0[..]);
                    mean_mode(
                        &self.mean_u,
                        self.shift,
                        &mut sc_.column,
                        fu_0,
                        fv_0,
                        g_0,
                        u0,
                        p0,
                        v0,
                    );
                    for j in 0..ny {
                        put(j, 0, u0[j]);
                        put(j, 1, p0[j]);
                        put(j, 2, v0[j]);
                    }
                }
                Some((sys, e)) => {
                    // (û_j, p̃_j, ṽ_{j+1}) at 3j, 3j + 1, 3j + 2; ṽ_ny (the wall) zero.
                    let b = &mut sc_.b;
                    let e = *e;
                    visit(&self.rows, &from, fin, nf, kl, |j, u, v, g| {
                        b[3 * j] = u;
                        b[3 * j + 1] = e * g;
                        if j > 0 {
                            b[3 * j - 1] = e * v;
                        }
                    });
                    b[3 * ny - 1] = zero;
                    sys.solve(b);
                    let back = e.conj();
                    for j in 0..ny {
                        put(j, 0, b[3 * j]);
                        put(j, 1, back * b[3 * j + 1]);
                        put(j, 2, if j > 0 { back * b[3 * j - 1] } else { zero });
                    }
                }
            }
        }
        let sc: Vec<usize> = self.rows.iter().map(|rw| 6 * nm * rw.len()).collect();
        let rc: Vec<usize> = self.modes.iter().map(|m| 6 * m.len() * nr).collect();
        comm.all_to_all_f64_swap(&mut sc_.send, &sc, &rc, &mut sc_.recv);

        // Inverse transforms of this rank's rows, T at a time: (û, p̂, v̂) of (k, row) at
        // `6 (k nr + jl) + 2 f` (every rank's wavenumbers in turn); the rows go out to the
        // column slabs, to rank r (row, column i ∈ cols[r], field).
        let scale = 1.0 / nx as f64;
        let to = offsets(ranks, |r| 3 * nr * self.cols[r].len());
        sc_.send.resize(3 * nr * nx, 0.0);
        for jl0 in (0..nr).step_by(T) {
            let nt = T.min(nr - jl0);
            sc_.tile.resize(3 * nt * len, zero);
            let (tile, spec) = (&mut sc_.tile[..3 * nt * len], &sc_.recv);
            for k in 0..len {
                for (q, row) in tile.chunks_exact_mut(len).enumerate() {
                    // Row q of the tile is field q % 3 of row jl0 + q / 3.
                    let o = 6 * jl0 + 2 * q;
                    row[k] = fft.merged(k, |k| {
                        let o = o + 6 * k * nr;
                        C::new(spec[o], spec[o + 1])
                    });
                }
            }
            fft.inverse.process_with_scratch(tile, &mut sc_.fft);
            for (tl, rows) in tile.chunks_exact(3 * len).enumerate() {
                let (ru, rp, rv) = (&rows[..len], &rows[len..2 * len], &rows[2 * len..]);
                for (r, cols) in self.cols.iter().enumerate() {
                    let o = to[r] + 3 * (jl0 + tl) * cols.len();
                    let out = &mut sc_.send[o..o + 3 * cols.len()];
                    for (z, i) in out.chunks_exact_mut(3).zip(cols.clone()) {
                        z[0] = fft.sample(ru, i) * scale;
                        z[1] = fft.sample(rp, i) * scale;
                        z[2] = fft.sample(rv, i) * scale;
                    }
                }
            }
        }
        let sc: Vec<usize> = self.cols.iter().map(|c| 3 * nr * c.len()).collect();
        let rc: Vec<usize> = self
            .rows
            .iter()
            .map(|rw| 3 * rw.len() * my_cols.len())
            .collect();
        comm.all_to_all_f64_swap(&mut sc_.send, &sc, &rc, &mut sc_.recv);
        // Received in the order of rows j (all ranks' rows in turn), then column.
        let (nc, i0, recv) = (my_cols.len(), my_cols.start, &sc_.recv);
        let (gx, gv) = (x.u.layout().ghost, x.v.layout().ghost);
        // Tiles of 32 × 32, with each column's slices taken once per tile.
        const B: usize = 32;
        for il0 in (0..nc).step_by(B) {
            for j0 in (0..ny).step_by(B) {
                for il in il0..(il0 + B).min(nc) {
                    let i = (i0 + il) as isize;
                    let (cu, cp, cv) = (x.u.column_mut(i), x.p.column_mut(i), x.v.column_mut(i));
                    for j in j0..(j0 + B).min(ny) {
                        let o = 3 * (j * nc + il);
                        cu[gx + j] = recv[o];
                        cp[gx + j] = recv[o + 1];
                        cv[gv + j] = if j == 0 { 0.0 } else { recv[o + 2] };
                    }
                }
            }
        }
        for i in my_cols {
            x.v[(i as isize, ny as isize)] = 0.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solvers::banded::BandedLu;

    /// Index of `û_j`, `p̃_j`, `ṽ_j` among the `3 ny − 1` unknowns of a wavenumber.
    fn iu(j: usize) -> usize {
        3 * j
    }
    fn ip(j: usize) -> usize {
        3 * j + 1
    }
    fn iv(j: usize) -> usize {
        3 * j - 1
    }

    /// The rows of the real system of wavenumber `k ≠ 0`, in the order of the unknowns
    /// (u-momentum of row j, continuity of row j, v-momentum of face row j + 1).
    fn mode_rows(
        k: usize,
        nx: usize,
        ny: usize,
        shift: f64,
    ) -> impl Fn(usize) -> Vec<(usize, f64)> {
        let (_, a) = phase(k, nx);
        let lam = a * a + shift;
        move |r| {
            let (j, kind) = (r / 3, r % 3);
            let mut e = Vec::with_capacity(5);
            match kind {
                0 => {
                    let d = if j == 0 || j + 1 == ny { 3.0 } else { 2.0 };
                    e.push((iu(j), lam + d));
                    if j > 0 {
                        e.push((iu(j - 1), -1.0));
                    }
                    if j + 1 < ny {
                        e.push((iu(j + 1), -1.0));
                    }
                    e.push((ip(j), a));
                }
                1 => {
                    e.push((iu(j), a));
                    if j + 1 < ny {
                        e.push((iv(j + 1), -1.0));
                    }
                    if j > 0 {
                        e.push((iv(j), 1.0));
                    }
                }
                _ => {
                    let jv = j + 1;
                    e.push((iv(jv), lam + 2.0));
                    if jv > 1 {
                        e.push((iv(jv - 1), -1.0));
                    }
                    if jv + 1 < ny {
                        e.push((iv(jv + 1), -1.0));
                    }
                    e.push((ip(jv), 1.0));
                    e.push((ip(jv - 1), -1.0));
                }
            }
            e
        }
    }

    /// The block LDLᵀ against the banded LU with partial pivoting and against the residual
    /// of the assembled rows (backward error), over wavenumbers from the smallest (nearly
    /// singular velocity part) to the largest and shifts from 0 to far above the Laplacian:
    /// both at rounding level, so the factorisation needs no pivoting.
    #[test]
    fn block_solve_matches_pivoted_banded_lu() {
        let mut worst = (0.0f64, 0.0f64);
        for (nx, ny) in [(8, 2), (16, 5), (256, 256), (2048, 512)] {
            for k in [1, 2, nx / 8, nx / 2 - 1, nx / 2] {
                if k == 0 {
                    continue;
                }
                for shift in [0.0, 1e-4, 10.0, 1e4] {
                    let n = 3 * ny - 1;
                    let rows = mode_rows(k, nx, ny, shift);
                    let lu = BandedLu::factor(n, 3, 3, &rows).unwrap();
                    let sys = ModeSystem::new(k, nx, ny, shift).unwrap();
                    let rhs: Vec<[f64; 2]> = (0..n)
                        .map(|r| {
                            let x = r as f64;
                            [(0.37 * x).sin() + 0.1, (0.11 * x * x).cos()]
                        })
                        .collect();
                    let mut want = rhs.clone();
                    lu.solve(&mut want);
                    let mut b: Vec<C> = rhs.iter().map(|z| C::new(z[0], z[1])).collect();
                    b.push(C::new(0.0, 0.0));
                    sys.solve(&mut b);
                    assert_eq!(b[n], C::new(0.0, 0.0), "the padded wall value");
                    let size = want
                        .iter()
                        .fold(0.0f64, |m, z| m.max(z[0].abs()).max(z[1].abs()));
                    let diff = want
                        .iter()
                        .zip(&b)
                        .map(|(w, z)| (w[0] - z.re).abs().max((w[1] - z.im).abs()))
                        .fold(0.0f64, f64::max)
                        / size;
                    // Normwise backward error: ‖A x − b‖ / (‖A‖ ‖x‖ + ‖b‖), ∞-norms.
                    let bnorm = rhs
                        .iter()
                        .fold(0.0f64, |m, z| m.max(z[0].abs()).max(z[1].abs()));
                    let anorm = (0..n)
                        .map(|r| rows(r).iter().map(|(_, v)| v.abs()).sum::<f64>())
                        .fold(0.0f64, f64::max);
                    let xnorm = b.iter().fold(0.0f64, |m, z| m.max(z.norm()));
                    let res = (0..n)
                        .map(|r| {
                            let ax = rows(r)
                                .iter()
                                .fold(C::new(0.0, 0.0), |s, &(c, v)| s + v * b[c]);
                            (ax - C::new(rhs[r][0], rhs[r][1])).norm()
                        })
                        .fold(0.0f64, f64::max)
                        / (anorm * xnorm + bnorm);
                    worst = (worst.0.max(diff), worst.1.max(res));
                    assert!(
                        diff < 1e-11 && res < 1e-15,
                        "{nx}x{ny}, k {k}, shift {shift}: difference {diff:e}, residual {res:e}"
                    );
                }
            }
        }
        println!(
            "block LDLᵀ against banded LU: difference {:.1e}, residual {:.1e}",
            worst.0, worst.1
        );
    }

    /// The real transforms against a complex FFT of the row (zero imaginary parts), even and
    /// odd lengths, forward and back.
    #[test]
    fn real_transforms_match_complex_ones() {
        for n in [1, 2, 3, 4, 7, 8, 30, 256, 255] {
            let fft = RealFft::new(n);
            let x: Vec<f64> = (0..n)
                .map(|i| (1.3 * i as f64).sin() + 0.2 * i as f64)
                .collect();
            let mut full: Vec<C> = x.iter().map(|&v| C::new(v, 0.0)).collect();
            FftPlanner::new().plan_fft_forward(n).process(&mut full);
            let mut row = vec![C::new(0.0, 0.0); fft.len];
            for (i, &v) in x.iter().enumerate() {
                fft.load(&mut row, i, v);
            }
            fft.forward.process(&mut row);
            let size = full.iter().fold(0.0f64, |m, z| m.max(z.norm()));
            for (k, want) in full.iter().enumerate().take(n / 2 + 1) {
                let got = fft.spectrum(&row, k);
                assert!(
                    (got - want).norm() <= 1e-14 * size,
                    "n {n}, k {k}: {got} against {want}"
                );
            }
            let spec: Vec<C> = (0..=n / 2).map(|k| fft.spectrum(&row, k)).collect();
            let mut back: Vec<C> = (0..fft.len).map(|k| fft.merged(k, |k| spec[k])).collect();
            fft.inverse.process(&mut back);
            let xmax = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (i, &v) in x.iter().enumerate() {
                let got = fft.sample(&back, i) / n as f64;
                assert!(
                    (got - v).abs() <= 1e-14 * xmax,
                    "n {n}, sample {i}: {got} against {v}"
                );
            }
        }
    }
}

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
//! Unknowns of row j are ordered `(û_j, p̃_j, ṽ_{j+1})`, so the system has 3 sub- and 3
//! super-diagonals and is solved by [`BandedLu`] with partial pivoting. The mean mode
//! (`k = 0`) decouples: `(c + T_u) û = f̂_u` (the line smoother's column solve), `v̂ = 0`,
//! `p̂_j − p̂_{j−1} = f̂_v(j)`; its pressure constant is fixed by a zero mean. With a mass
//! source g (the immersed interface corrections of the continuity rows), the mean mode has
//! `v̂_{j+1} = v̂_j − ĝ_j` from the bottom wall and `p̂_j − p̂_{j−1} = f̂_v(j) − (c + T_v) v̂_j`;
//! the walls admit only a source of zero total, so its mean is removed first (the discrete
//! solvability condition of the periodic channel).
//!
//! Slabs: the fields arrive in column slabs; they are transposed to row slabs for the
//! transforms along x, and the spectra to wavenumber slabs for the solves in y (and back),
//! each by one personalised all-to-all. Every transform and solve sees whole rows or whole
//! wavenumbers, so the result is bitwise the same on any number of ranks.

use super::line_mg::{ColumnBc, ColumnSolver};
use super::StokesVec;
use crate::solvers::banded::{BandedLu, Singular};
use decomposition::{Comm, Field};
use rustfft::num_complex::Complex64 as C;
use rustfft::{Fft, FftPlanner};
use std::fmt;
use std::ops::Range;
use std::sync::Arc;

/// Visits every `(a, b)` in `0..na × 0..nb` tile by tile, so that a transpose between
/// `a`-major and `b`-major storage stays in cache.
fn tiled(na: usize, nb: usize, mut f: impl FnMut(usize, usize)) {
    const T: usize = 32;
    for a0 in (0..na).step_by(T) {
        for b0 in (0..nb).step_by(T) {
            for a in a0..(a0 + T).min(na) {
                for b in b0..(b0 + T).min(nb) {
                    f(a, b);
                }
            }
        }
    }
}

/// Splits `n` items over `p` ranks as evenly as possible (ranges may be empty).
fn split(n: usize, p: usize) -> Vec<Range<usize>> {
    (0..p).map(|r| r * n / p..(r + 1) * n / p).collect()
}

pub struct FourierStokes {
    nx: usize,
    ny: usize,
    rank: usize,
    cols: Vec<Range<usize>>,
    rows: Vec<Range<usize>>,
    modes: Vec<Range<usize>>,
    forward: Arc<dyn Fft<f64>>,
    inverse: Arc<dyn Fft<f64>>,
    /// Factorisations of this rank's wavenumbers with their phase `e^{iφ}` (`None` for k = 0).
    systems: Vec<Option<(BandedLu, C)>>,
    /// `c + T_u` of the mean mode.
    mean_u: ColumnSolver,
    shift: f64,
    scratch: Scratch,
}

/// Buffers reused from solve to solve (a solve allocates nothing once they have grown).
#[derive(Default)]
struct Scratch {
    /// The all-to-alls' buffers, reserved at the largest of the four transposes (growing
    /// them one transpose at a time would double their capacity for a few more values).
    send: Vec<f64>,
    recv: Vec<f64>,
    /// Rows of (f_u, f_v[, g]) and their spectra, `nr × nx` each; once those are sent to
    /// the wavenumber slabs, the rows of the (u, p, v) spectra, `3 nr × nx`.
    spec: Vec<C>,
    /// One wavenumber's right-hand side / solution pairs, and the mean mode's parts.
    b: Vec<[f64; 2]>,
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

/// Index of `û_j`, `p̂_j`, `v̂_j` in a wavenumber's system of `3 ny − 1` unknowns.
#[inline]
fn iu(j: usize) -> usize {
    3 * j
}
#[inline]
fn ip(j: usize) -> usize {
    3 * j + 1
}
#[inline]
fn iv(j: usize) -> usize {
    3 * j - 1
}

/// `e^{iφ}` with `a = 1 − e^{−iθ} = |a| e^{iφ}`, and `|a|`, of wavenumber `k ≠ 0`.
fn phase(k: usize, nx: usize) -> (C, f64) {
    let theta = std::f64::consts::TAU * k as f64 / nx as f64;
    let a = C::new(1.0 - theta.cos(), theta.sin());
    let m = a.norm();
    (a / m, m)
}

/// The real banded system of wavenumber `k ≠ 0` (rows in the order of the unknowns).
fn mode_system(k: usize, nx: usize, ny: usize, shift: f64) -> Result<BandedLu, Singular> {
    let (_, a) = phase(k, nx);
    let lam = a * a + shift;
    let n = 3 * ny - 1;
    BandedLu::factor(n, 3, 3, |r| {
        let (j, kind) = (r / 3, r % 3);
        let mut e = Vec::with_capacity(5);
        match kind {
            0 => {
                // u-momentum of row j.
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
                // Continuity of cell row j: |a| û_j − ṽ_{j+1} + ṽ_j = 0.
                e.push((iu(j), a));
                if j + 1 < ny {
                    e.push((iv(j + 1), -1.0));
                }
                if j > 0 {
                    e.push((iv(j), 1.0));
                }
            }
            _ => {
                // v-momentum of face row jv = j + 1 (1 ..= ny − 1).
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
    })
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
    let re = std::mem::take(tmp);
    tmp.extend(fu.iter().map(|z| z.im));
    tu.solve(tmp);
    for ((uj, &r), &i) in u.iter_mut().zip(&re).zip(tmp.iter()) {
        *uj = C::new(r, i);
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
                    .then(|| mode_system(k, nx, ny, shift).map(|lu| (lu, phase(k, nx).0)))
                    .transpose()
            })
            .collect::<Result<_, _>>()?;
        let mut planner = FftPlanner::new();
        Ok(Self {
            nx,
            ny,
            rank,
            rows: split(ny, p),
            cols,
            modes,
            forward: planner.plan_fft_forward(nx),
            inverse: planner.plan_fft_inverse(nx),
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
        let zero = C::new(0.0, 0.0);
        let sc_ = &mut self.scratch;
        let gh = fu.layout().ghost;
        // Fields carried through the transforms: (f_u, f_v[, g]).
        let nf = if g.is_some() { 3 } else { 2 };
        let mut sc = vec![0; ranks];
        // The largest message of the four transposes, sent or received: (f_u, f_v[, g]) by
        // column and row, their spectra by row and wavenumber, (û, p̂, v̂) by wavenumber and
        // row, (u, p, v) by row and column.
        let largest = [
            nf * my_cols.len() * ny,
            nf * nr * nx,
            2 * nf * nr * (nx / 2 + 1),
            2 * nf * nm * ny,
            6 * nm * ny,
            6 * nr * (nx / 2 + 1),
            3 * nr * nx,
            3 * ny * my_cols.len(),
        ]
        .into_iter()
        .max()
        .unwrap_or(0);
        for buf in [&mut sc_.send, &mut sc_.recv] {
            buf.reserve_exact(largest.saturating_sub(buf.len()));
        }

        // Column slabs → row slabs: (fu, fv, g) of rows j < ny (row 0 of v is a wall: zero).
        sc_.send.clear();
        for (r, rows) in self.rows.iter().enumerate() {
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
            sc[r] = nf * my_cols.len() * rows.len();
        }
        let rc: Vec<usize> = self.cols.iter().map(|c| nf * c.len() * nr).collect();
        comm.all_to_all_f64_into(&sc_.send, &sc, &rc, &mut sc_.recv);
        // Every value of the rows (and later of the spectra) is written before it is read.
        sc_.spec.resize(nf * nr * nx, zero);
        {
            // Received in the order of columns i (all ranks' columns in turn), then row.
            let (recv, rows) = (&sc_.recv, &mut sc_.spec[..nf * nr * nx]);
            let (su, rest) = rows.split_at_mut(nr * nx);
            let (sv, sg) = rest.split_at_mut(nr * nx);
            tiled(nx, nr, |i, jl| {
                let o = nf * (i * nr + jl);
                su[jl * nx + i] = C::new(recv[o], 0.0);
                sv[jl * nx + i] = C::new(recv[o + 1], 0.0);
                if nf == 3 {
                    sg[jl * nx + i] = C::new(recv[o + 2], 0.0);
                }
            });
        }
        if nr > 0 {
            for part in sc_.spec[..nf * nr * nx].chunks_exact_mut(nr * nx) {
                self.forward.process(part);
            }
        }

        // Row slabs → wavenumber slabs: (f̂u, f̂v[, ĝ]) for k ≤ nx/2, wavenumber-major, so
        // that each wavenumber's column arrives contiguous from every rank.
        sc_.send.clear();
        for (r, modes) in self.modes.iter().enumerate() {
            let start = sc_.send.len();
            let (k0, nk) = (modes.start, modes.len());
            sc_.send.resize(start + 2 * nf * nr * nk, 0.0);
            let rows = &sc_.spec[..nf * nr * nx];
            let (su, rest) = rows.split_at(nr * nx);
            let (sv, sg) = rest.split_at(nr * nx);
            let send = &mut sc_.send[start..];
            tiled(nk, nr, |kl, jl| {
                let o = 2 * nf * (kl * nr + jl);
                let i = jl * nx + k0 + kl;
                let (a, b) = (su[i], sv[i]);
                send[o..o + 4].copy_from_slice(&[a.re, a.im, b.re, b.im]);
                if nf == 3 {
                    send[o + 4] = sg[i].re;
                    send[o + 5] = sg[i].im;
                }
            });
            sc[r] = 2 * nf * nr * nk;
        }
        let rc: Vec<usize> = self.rows.iter().map(|rw| 2 * nf * rw.len() * nm).collect();
        comm.all_to_all_f64_into(&sc_.send, &sc, &rc, &mut sc_.recv);
        // Received from each rank r in turn, wavenumber-major within: field f of (j, kl) at
        // `from[r] + 2 (nf (kl nr_r + j − row0_r) + f)`.
        let fin = std::mem::take(&mut sc_.recv);
        let mut from = vec![0; ranks];
        for r in 1..ranks {
            from[r] = from[r - 1] + 2 * nf * nm * self.rows[r - 1].len();
        }
        let src: Vec<(usize, usize, usize)> = (0..ny)
            .map(|j| {
                let r = self
                    .rows
                    .iter()
                    .position(|rw| rw.contains(&j))
                    .expect("row owner");
                (from[r], self.rows[r].len(), j - self.rows[r].start)
            })
            .collect();
        let at = |j: usize, kl: usize, f: usize| {
            let (b, nrr, jl) = src[j];
            let o = b + 2 * (nf * (kl * nrr + jl) + f);
            C::new(fin[o], fin[o + 1])
        };
        // Solve per wavenumber, writing (û, p̂, v̂) straight into the send buffer for the
        // row slabs: to rank r, (kl, j ∈ rows[r], field) pairs of f64.
        let mut base = vec![0; ranks];
        for r in 1..ranks {
            base[r] = base[r - 1] + 6 * nm * self.rows[r - 1].len();
        }
        sc_.send.clear();
        sc_.send.resize(6 * nm * ny, 0.0);
        let owner: Vec<usize> = (0..ny)
            .map(|j| {
                self.rows
                    .iter()
                    .position(|rw| rw.contains(&j))
                    .expect("row owner")
            })
            .collect();
        sc_.b.resize(3 * ny - 1, [0.0; 2]);
        for (kl, sys) in self.systems.iter().enumerate() {
            let mut put = |j: usize, f: usize, z: C| {
                let r = owner[j];
                let o = base[r] + 6 * (kl * self.rows[r].len() + j - self.rows[r].start) + 2 * f;
                sc_.send[o] = z.re;
                sc_.send[o + 1] = z.im;
            };
            match sys {
                None => {
                    let [fu_0, fv_0, g_0, u0, p0, v0] = &mut sc_.mean;
                    fu_0.clear();
                    fu_0.extend((0..ny).map(|j| at(j, kl, 0)));
                    fv_0.clear();
                    fv_0.extend((0..ny).map(|j| at(j, kl, 1)));
                    g_0.clear();
                    if nf == 3 {
                        g_0.extend((0..ny).map(|j| at(j, kl, 2)));
                    }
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
                Some((lu, e)) => {
                    let b = &mut sc_.b;
                    for j in 0..ny {
                        let fu_j = at(j, kl, 0);
                        b[iu(j)] = [fu_j.re, fu_j.im];
                        b[ip(j)] = if nf == 3 {
                            let g_j = e * at(j, kl, 2);
                            [g_j.re, g_j.im]
                        } else {
                            [0.0; 2]
                        };
                        if j > 0 {
                            let fv_j = e * at(j, kl, 1);
                            b[iv(j)] = [fv_j.re, fv_j.im];
                        }
                    }
                    lu.solve(b);
                    let back = e.conj();
                    for j in 0..ny {
                        put(j, 0, C::new(b[iu(j)][0], b[iu(j)][1]));
                        put(j, 1, back * C::new(b[ip(j)][0], b[ip(j)][1]));
                        let v = if j > 0 {
                            back * C::new(b[iv(j)][0], b[iv(j)][1])
                        } else {
                            zero
                        };
                        put(j, 2, v);
                    }
                }
            }
        }
        sc_.recv = fin;
        for (r, rows) in self.rows.iter().enumerate() {
            sc[r] = 6 * nm * rows.len();
        }
        let rc: Vec<usize> = self.modes.iter().map(|m| 6 * m.len() * nr).collect();
        comm.all_to_all_f64_into(&sc_.send, &sc, &rc, &mut sc_.recv);
        let nk = nx / 2 + 1;
        sc_.spec.resize(3 * nr * nx, zero);
        let (recv, spec) = (&sc_.recv, &mut sc_.spec);
        tiled(nk, nr, |k, jl| {
            let o = 6 * (k * nr + jl);
            for f in 0..3 {
                spec[(f * nr + jl) * nx + k] = C::new(recv[o + 2 * f], recv[o + 2 * f + 1]);
            }
        });
        for row in sc_.spec.chunks_exact_mut(nx) {
            for k in nk..nx {
                row[k] = row[nx - k].conj();
            }
        }
        if nr > 0 {
            self.inverse.process(&mut sc_.spec);
        }

        // Row slabs → column slabs.
        let scale = 1.0 / nx as f64;
        sc_.send.clear();
        for (r, cols) in self.cols.iter().enumerate() {
            for jl in 0..nr {
                for i in cols.clone() {
                    for f in 0..3 {
                        sc_.send.push(sc_.spec[(f * nr + jl) * nx + i].re * scale);
                    }
                }
            }
            sc[r] = 3 * nr * cols.len();
        }
        let rc: Vec<usize> = self
            .rows
            .iter()
            .map(|rw| 3 * rw.len() * my_cols.len())
            .collect();
        comm.all_to_all_f64_into(&sc_.send, &sc, &rc, &mut sc_.recv);
        // Received in the order of rows j (all ranks' rows in turn), then column.
        let (nc, i0, recv) = (my_cols.len(), my_cols.start, &sc_.recv);
        let (gx, gv) = (x.u.layout().ghost, x.v.layout().ghost);
        // Tiles as in `tiled`, with each column's slices taken once per tile.
        const T: usize = 32;
        for il0 in (0..nc).step_by(T) {
            for j0 in (0..ny).step_by(T) {
                for il in il0..(il0 + T).min(nc) {
                    let i = (i0 + il) as isize;
                    let (cu, cp, cv) = (x.u.column_mut(i), x.p.column_mut(i), x.v.column_mut(i));
                    for j in j0..(j0 + T).min(ny) {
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

//! The classical IIM linear system for one circle with exact Dirichlet data on the box, its
//! two solvers, and the reconstruction of the interface jump from the grid values.
//!
//! Rows (cell centres, unknowns x-major `i ny + j`), each divided by the cell's own β:
//! regular cells `(Σ_Q u_Q − 4 u_P)/h²` with the Dirichlet ghost `u_g = 2g − u_P` at the box
//! faces; irregular cells (a 5-point neighbour across the interface) the stencils of
//! [`super::stencil`], scaled by 1/h². Regular rows are then exactly the library's
//! constant-coefficient 5-point operator, so its multigrid V-cycle is a natural preconditioner.
//!
//! Solvers: faer's sparse LU (direct, COLAMD-ordered), and FGMRES (`solvers::krylov`) right-
//! preconditioned by one multigrid V-cycle of the constant-coefficient Laplacian.
//!
//! Interface field: the scheme yields grid values only. `q = [∂φ/∂n]` is recovered by solving
//! the augmented solver's local interface conditions `R(q; φ) = 0` with φ held fixed (the same
//! jump-aware least-squares fit, so the E reconstruction is the same functional for all
//! methods); the mean mode is fixed by the flux of the fitted gradients, `∮ ∂_n φ⁺ ds = 0`,
//! which depends on φ (the library's discrete-charge row constrains q alone and would ignore the
//! grid values). Then `E⁺ = −∇φ⁺` from the fit. A plain one-sided (fluid cells only) quadratic
//! fit is also reported.

use super::stencil::{leveque_li, mpp, Local, Point};
use decomposition::{Comm, Field};
use depsim::geometry::closest_parameter;
use depsim::grid::Grid;
use depsim::physics::electrostatics::geometry::InterfaceGeometry;
use depsim::physics::Particle;
use depsim::solvers::krylov::{fgmres, KrylovParams, KrylovReport, LocalSpace};
use depsim::solvers::multigrid::Multigrid;
use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scheme {
    LeVequeLi,
    Mpp,
}

/// Sparse matrix in compressed rows.
pub struct Csr {
    pub n: usize,
    pub start: Vec<usize>,
    pub col: Vec<usize>,
    pub val: Vec<f64>,
}

impl Csr {
    pub fn apply(&self, x: &[f64], y: &mut [f64]) {
        for (r, yr) in y.iter_mut().enumerate() {
            let s = self.start[r]..self.start[r + 1];
            *yr = self.col[s.clone()]
                .iter()
                .zip(&self.val[s])
                .map(|(c, v)| v * x[*c])
                .sum();
        }
    }
}

pub struct Assembled {
    pub a: Csr,
    pub rhs: Vec<f64>,
    pub irregular: usize,
    /// Irregular rows with a wrong-signed coefficient (positive diagonal or a negative
    /// off-diagonal): the matrix is then not an M-matrix.
    pub wrong_sign_rows: usize,
    /// MPP rows whose QP was infeasible (the LeVeque–Li stencil was used instead).
    pub mpp_infeasible: usize,
    /// Largest `|γ| h²` over irregular rows.
    pub max_coefficient: f64,
}

const OFFSETS: [(isize, isize); 9] = [
    (0, 0),
    (-1, 0),
    (1, 0),
    (0, -1),
    (0, 1),
    (-1, -1),
    (1, -1),
    (-1, 1),
    (1, 1),
];

/// Assembles the system for one particle with `φ = boundary(x)` on the box faces.
pub fn assemble(
    grid: &Grid,
    p: &Particle,
    sigma_f: f64,
    scheme: Scheme,
    boundary: &dyn Fn([f64; 2]) -> f64,
) -> Assembled {
    let (nx, ny, h) = (grid.nx as isize, grid.ny as isize, grid.h);
    let inside = |i: isize, j: isize| p.body.level_set(grid.cell_center(i, j)) < 0.0;
    let beta = |inn: bool| if inn { p.conductivity } else { sigma_f };
    let idx = |i: isize, j: isize| (i * ny + j) as usize;
    let ih2 = 1.0 / (h * h);
    let (mut start, mut col, mut val) = (vec![0], vec![], vec![]);
    let mut rhs = vec![0.0; (nx * ny) as usize];
    let (mut irregular, mut wrong, mut infeasible, mut max_c) = (0, 0, 0, 0.0f64);
    for i in 0..nx {
        for j in 0..ny {
            let own = inside(i, j);
            let cross = OFFSETS[1..5].iter().any(|&(di, dj)| {
                let (a, b) = (i + di, j + dj);
                a >= 0 && a < nx && b >= 0 && b < ny && inside(a, b) != own
            });
            if !cross {
                let mut diag = -4.0;
                for &(di, dj) in &OFFSETS[1..5] {
                    let (a, b) = (i + di, j + dj);
                    if a < 0 || a >= nx || b < 0 || b >= ny {
                        let c = grid.cell_center(i, j);
                        let face = [c[0] + 0.5 * h * di as f64, c[1] + 0.5 * h * dj as f64];
                        diag -= 1.0;
                        rhs[idx(i, j)] -= 2.0 * boundary(face) * ih2;
                    } else {
                        col.push(idx(a, b));
                        val.push(ih2);
                    }
                }
                col.push(idx(i, j));
                val.push(diag * ih2);
                start.push(col.len());
                continue;
            }
            assert!(
                i > 0 && i + 1 < nx && j > 0 && j + 1 < ny,
                "interface too close to the box"
            );
            irregular += 1;
            let xp = grid.cell_center(i, j);
            let t = closest_parameter(p.body.shape.as_ref(), p.body.pose.to_body(xp));
            let xs = p.body.pose.to_world(p.body.shape.point(t));
            let n_out = p.body.pose.rotate(p.body.shape.normal(t));
            let kappa = p.body.shape.curvature(t);
            // ξ points from P's side into the other side.
            let (n, chi2) = if own {
                (n_out, -kappa)
            } else {
                ([-n_out[0], -n_out[1]], kappa)
            };
            let tau = [-n[1], n[0]];
            let loc = Local {
                rho: beta(own) / beta(!own),
                c: chi2 * h,
            };
            let pts = OFFSETS.map(|(di, dj)| {
                let x = grid.cell_center(i + di, j + dj);
                let d = [(x[0] - xs[0]) / h, (x[1] - xs[1]) / h];
                Point {
                    xi: d[0] * n[0] + d[1] * n[1],
                    eta: d[0] * tau[0] + d[1] * tau[1],
                    other: inside(i + di, j + dj) != own,
                }
            });
            let ll = || {
                let (corner, g) = leveque_li(&loc, &pts).expect("singular LeVeque–Li system");
                let mut full = [0.0; 9];
                full[..5].copy_from_slice(&g[..5]);
                full[corner] = g[5];
                full
            };
            let gamma = match scheme {
                Scheme::LeVequeLi => ll(),
                Scheme::Mpp => {
                    // Reference: 5-point stencil with β at the edge midpoints (/β_P).
                    let mut reference = [0.0; 9];
                    for k in 1..5 {
                        let (di, dj) = OFFSETS[k];
                        let m = [xp[0] + 0.5 * h * di as f64, xp[1] + 0.5 * h * dj as f64];
                        reference[k] = beta(p.body.level_set(m) < 0.0) / beta(own);
                        reference[0] -= reference[k];
                    }
                    mpp(&loc, &pts, &reference).unwrap_or_else(|| {
                        infeasible += 1;
                        ll()
                    })
                }
            };
            if gamma[0] >= 0.0 || gamma[1..].iter().any(|g| *g < 0.0) {
                wrong += 1;
            }
            for (k, &(di, dj)) in OFFSETS.iter().enumerate() {
                max_c = max_c.max(gamma[k].abs());
                if gamma[k] != 0.0 {
                    col.push(idx(i + di, j + dj));
                    val.push(gamma[k] * ih2);
                }
            }
            start.push(col.len());
        }
    }
    Assembled {
        a: Csr {
            n: (nx * ny) as usize,
            start,
            col,
            val,
        },
        rhs,
        irregular,
        wrong_sign_rows: wrong,
        mpp_infeasible: infeasible,
        max_coefficient: max_c,
    }
}

/// Direct solve by faer's sparse LU; `None` if the factorisation fails.
pub fn solve_lu(a: &Csr, rhs: &[f64]) -> Option<Vec<f64>> {
    let mut trip = Vec::with_capacity(a.val.len());
    for r in 0..a.n {
        for k in a.start[r]..a.start[r + 1] {
            trip.push(Triplet::new(r, a.col[k], a.val[k]));
        }
    }
    let m = SparseColMat::<usize, f64>::try_new_from_triplets(a.n, a.n, &trip).ok()?;
    let lu = m.sp_lu().ok()?;
    let b = faer::Col::from_fn(a.n, |i| rhs[i]);
    let x = lu.solve(&b);
    let out: Vec<f64> = (0..a.n).map(|i| x[i]).collect();
    out.iter().all(|v| v.is_finite()).then_some(out)
}

/// FGMRES preconditioned by one V-cycle of the constant-coefficient Laplacian; `x` is the
/// initial guess.
pub fn solve_krylov(
    comm: &Comm,
    mg: &Multigrid,
    a: &Csr,
    rhs: &[f64],
    x: &mut Vec<f64>,
    params: &KrylovParams,
) -> KrylovReport {
    let layout = mg.fine().layout.clone();
    let mut r = Field::zeros(layout.clone());
    let mut z = Field::zeros(layout);
    fgmres(
        &LocalSpace,
        |v: &Vec<f64>, w: &mut Vec<f64>| a.apply(v, w),
        |v: &Vec<f64>, w: &mut Vec<f64>| {
            r.set_owned_from_global(v);
            mg.precondition(comm, &r, &mut z);
            *w = z.owned_values();
        },
        &rhs.to_vec(),
        x,
        params,
    )
}

/// Interface residual `R(q; u)`: the augmented solver's local flux conditions, with the
/// weighted mean replaced by the net fluid-side flux of the fits; single rank.
fn interface_residual(
    geo: &InterfaceGeometry,
    particles: &[Particle],
    sigma_f: f64,
    q: &[f64],
    u: &Field,
) -> Vec<f64> {
    let (qs, dq) = geo.per_particle(q);
    let mut r = vec![0.0; geo.len()];
    let mut gn = vec![0.0; geo.len()];
    for f in &geo.fits {
        let (k, m) = (f.particle, f.index);
        let jd = geo.control(k).at_control(m, &qs[k], &dq[k]);
        let g = f.fit.eval(u, jd.q, jd.dq_ds);
        let n = g[1] * jd.normal[0] + g[2] * jd.normal[1];
        let sk = particles[k].conductivity;
        let i = geo.offsets[k] + m;
        r[i] = (sigma_f * n - sk * (n - jd.q)) / (0.5 * (sigma_f + sk));
        gn[i] = n;
    }
    for k in 0..geo.offsets.len() - 1 {
        let c = geo.control(k);
        let range = geo.offsets[k]..geo.offsets[k + 1];
        let (mut wsum, mut rmean, mut flux) = (0.0, 0.0, 0.0);
        for (m, i) in range.clone().enumerate() {
            let w = c.markers.markers[m].weight;
            wsum += w;
            rmean += w * r[i];
            flux += w * gn[i];
        }
        let shift = (flux - rmean) / wsum;
        for i in range {
            r[i] += shift;
        }
    }
    r
}

/// `q` with `R(q; u) = 0` for fixed grid values `u` (halo filled), and the GMRES report.
pub fn reconstruct_jump(
    geo: &InterfaceGeometry,
    particles: &[Particle],
    sigma_f: f64,
    u: &Field,
) -> (Vec<f64>, KrylovReport) {
    let zero = vec![0.0; geo.len()];
    let r0 = interface_residual(geo, particles, sigma_f, &zero, u);
    let b: Vec<f64> = r0.iter().map(|v| -v).collect();
    let mut q = zero;
    let params = KrylovParams {
        rtol: 1e-12,
        atol: 0.0,
        max_iters: 200,
        restart: 200,
    };
    let rep = fgmres(
        &LocalSpace,
        |v: &Vec<f64>, w: &mut Vec<f64>| {
            let rv = interface_residual(geo, particles, sigma_f, v, u);
            for ((wi, a), c) in w.iter_mut().zip(rv).zip(&r0) {
                *wi = a - c;
            }
        },
        |v: &Vec<f64>, w: &mut Vec<f64>| w.clone_from(v),
        &b,
        &mut q,
        &params,
    );
    (q, rep)
}

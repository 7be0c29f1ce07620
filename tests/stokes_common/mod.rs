//! A manufactured rigid-body Stokes flow for the interface coupling's tests, exact in the
//! periodic channel, and the truncated Taylor arithmetic that differentiates it.
//!
//! A circle of radius R at c moves rigidly with (U, Ω): inside, the stream function is the
//! rigid motion `ψ⁻ = U_x Y − U_y X − Ω r²/2` (`X = x − c`, `u = (ψ_y, −ψ_x)`) and p⁻ = 0.
//! Outside, `ψ⁺ = ψ⁻ + D` with D biharmonic and `D = ∂_r D = 0` on r = R (so `[u] = 0`):
//! ```text
//!   D = α₀ (r² − R² − 2R² ln(r/R))                          rotlet, m = 0
//!     + β₁ (X ln(r/R) − X/2 + R² X/(2r²))                    Stokeslet along x, m = 1
//!     + γ₁ (Y ln(r/R) − Y/2 + R² Y/(2r²))                    along y
//!     + β₂ (X² − Y²) (1/R² − 2/r² + R²/r⁴)                   m = 2
//!   p⁺ = μ (2β₁ Y/r² − 2γ₁ X/r² + 16 β₂ X Y/r⁴)              (∇p = μΔu: p = −μ Im G, Re G = Δψ)
//! ```
//! Both sides are exact Stokes flows; the force density on the boundary is `F = −[σ n]`,
//! `σ = −p I + μ(∇u + ∇uᵀ)`, evaluated from the two sides (not from the solver's jump
//! formulas). Everything is multiplied by a smooth cut-off ζ(r) (1 for r ≤ R₁, 0 for
//! r ≥ R₂, C⁴), so the flow vanishes far away and near the walls; the body force
//! `f = −μΔu + ∇p` it needs lives in the annulus R₁ < r < R₂, away from the boundary.
#![allow(dead_code)]

use decomposition::{Comm, Field, Stagger};
use depsim::grid::{Grid, SlabGrid};
use depsim::physics::{FluidParams, Particle};
use depsim::solvers::stokes::{StokesSolver, StokesVec};
use std::ops::{Add, Mul, Neg, Sub};

/// Water, free net flux.
pub fn fluid() -> FluidParams {
    FluidParams::water()
}

/// The manufactured flow of the tests: a 9 µm circle in a 64 µm box, off the grid's
/// symmetry lines, with an m = 2 mode besides the rigid motion's own Stokeslets and rotlet.
pub fn flow() -> RigidManufactured {
    RigidManufactured {
        c: [32.3e-6, 31.7e-6],
        radius: 9e-6,
        velocity: [1e-6, -0.5e-6],
        omega: 0.05,
        // The rigid motion's growth outside cancelled: α₀ = Ω/2, β₁ = −2U_y, γ₁ = 2U_x.
        alpha0: 0.025,
        beta1: 1e-6,
        gamma1: 2e-6,
        beta2: 7e-12,
        r1: 13e-6,
        r2: 30e-6,
        mu: 1e-3,
    }
}

/// Side of the box, m.
pub const BOX: f64 = 64e-6;

/// The box on an n² grid and the manufactured circle as a particle.
pub fn setup(comm: &Comm, n: usize) -> (SlabGrid, Vec<Particle>) {
    let m = flow();
    let slab = SlabGrid::new(Grid::new(BOX, BOX, n, n), comm, 5).unwrap();
    let p = Particle::circle(m.radius, m.c, 1e-5);
    (slab, vec![p])
}

/// Positions of MAC point `(i, j)` of component 0 (u), 1 (v) or 2 (p), m.
pub fn point(c: usize, i: usize, j: usize, h: f64) -> [f64; 2] {
    let (x, y) = (i as f64, j as f64);
    match c {
        0 => [x * h, (y + 0.5) * h],
        1 => [(x + 0.5) * h, y * h],
        _ => [(x + 0.5) * h, (y + 0.5) * h],
    }
}

/// The exact flow sampled on the MAC grid of `stokes` (u, v in m/s, p in grid units `p h/μ`,
/// each point on its own side; v zero on the wall rows).
pub fn sampled(stokes: &StokesSolver, h: f64) -> StokesVec {
    let m = flow();
    let mut s = stokes.zeros();
    let ny = s.u.ny();
    for (c, f) in [&mut s.u, &mut s.v, &mut s.p].into_iter().enumerate() {
        let scale = if c == 2 { h / m.mu } else { 1.0 };
        *f = Field::from_fn(f.layout().clone(), |i, j| {
            if c == 1 && (j == 0 || j == ny) {
                0.0
            } else {
                m.fields(point(c, i, j, h))[c] * scale
            }
        });
    }
    s
}

/// The body force (N/m³) on the u- and v-faces of `slab`.
pub fn body_force(slab: &SlabGrid) -> (Field, Field) {
    let m = flow();
    let (h, ny) = (slab.grid.h, slab.grid.ny);
    let lu = slab.layout(Stagger::FaceX, 2, true).unwrap();
    let lv = slab.layout(Stagger::FaceY, 2, true).unwrap();
    let fu = Field::from_fn(lu, |i, j| m.body_force(point(0, i, j, h))[0]);
    let fv = Field::from_fn(lv, |i, j| {
        if j == 0 || j == ny {
            0.0
        } else {
            m.body_force(point(1, i, j, h))[1]
        }
    });
    (fu, fv)
}

/// Observed orders between successive entries of `e` (errors at doubling resolutions).
pub fn orders(e: &[f64]) -> Vec<f64> {
    e.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

/// A bivariate Taylor polynomial to degree 3 about a point: `c[k]` multiplies
/// `dx^a dy^b` for `(a, b) = POWERS[k]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jet {
    pub c: [f64; 10],
}

const POWERS: [(usize, usize); 10] = [
    (0, 0),
    (1, 0),
    (0, 1),
    (2, 0),
    (1, 1),
    (0, 2),
    (3, 0),
    (2, 1),
    (1, 2),
    (0, 3),
];

fn index(a: usize, b: usize) -> Option<usize> {
    POWERS.iter().position(|&p| p == (a, b))
}

impl Jet {
    pub fn constant(v: f64) -> Self {
        let mut c = [0.0; 10];
        c[0] = v;
        Self { c }
    }
    /// The coordinate functions x and y about `x0`.
    pub fn coords(x0: [f64; 2]) -> (Self, Self) {
        let (mut x, mut y) = (Self::constant(x0[0]), Self::constant(x0[1]));
        x.c[1] = 1.0;
        y.c[2] = 1.0;
        (x, y)
    }
    pub fn value(&self) -> f64 {
        self.c[0]
    }
    /// `∂^a_x ∂^b_y` at the expansion point.
    pub fn d(&self, a: usize, b: usize) -> f64 {
        let f = |n: usize| (1..=n).product::<usize>() as f64;
        self.c[index(a, b).expect("order ≤ 3")] * f(a) * f(b)
    }
    pub fn scale(self, s: f64) -> Self {
        Self {
            c: self.c.map(|v| v * s),
        }
    }
    /// `g(self)` from the Taylor coefficients `g_k = g^{(k)}(a₀)/k!`, k ≤ 3.
    pub fn compose(self, g: [f64; 4]) -> Self {
        let mut e = self;
        e.c[0] = 0.0;
        let e2 = e * e;
        let e3 = e2 * e;
        Self::constant(g[0]) + e.scale(g[1]) + e2.scale(g[2]) + e3.scale(g[3])
    }
    pub fn recip(self) -> Self {
        let a = self.c[0];
        self.compose([1.0 / a, -1.0 / (a * a), 1.0 / a.powi(3), -1.0 / a.powi(4)])
    }
    pub fn ln(self) -> Self {
        let a = self.c[0];
        self.compose([a.ln(), 1.0 / a, -0.5 / (a * a), 1.0 / (3.0 * a.powi(3))])
    }
    pub fn sqrt(self) -> Self {
        let a = self.c[0];
        let s = a.sqrt();
        self.compose([s, 0.5 / s, -0.125 / (a * s), 0.0625 / (a * a * s)])
    }
}

impl Add for Jet {
    type Output = Jet;
    fn add(self, o: Jet) -> Jet {
        let mut c = self.c;
        c.iter_mut().zip(o.c).for_each(|(a, b)| *a += b);
        Jet { c }
    }
}
impl Sub for Jet {
    type Output = Jet;
    fn sub(self, o: Jet) -> Jet {
        self + (-o)
    }
}
impl Neg for Jet {
    type Output = Jet;
    fn neg(self) -> Jet {
        self.scale(-1.0)
    }
}
impl Mul for Jet {
    type Output = Jet;
    fn mul(self, o: Jet) -> Jet {
        let mut c = [0.0; 10];
        for (i, &(a, b)) in POWERS.iter().enumerate() {
            for (j, &(e, f)) in POWERS.iter().enumerate() {
                if let Some(k) = index(a + e, b + f) {
                    c[k] += self.c[i] * o.c[j];
                }
            }
        }
        Jet { c }
    }
}
impl Add<f64> for Jet {
    type Output = Jet;
    fn add(self, o: f64) -> Jet {
        self + Jet::constant(o)
    }
}
impl Mul<f64> for Jet {
    type Output = Jet;
    fn mul(self, o: f64) -> Jet {
        self.scale(o)
    }
}

/// The smoother step `S(t) = 1 − (126t⁵ − 420t⁶ + 540t⁷ − 315t⁸ + 70t⁹)` (C⁴ at 0 and 1) and its
/// Taylor coefficients at t.
fn cutoff_taylor(t: f64) -> [f64; 4] {
    if t <= 0.0 {
        return [1.0, 0.0, 0.0, 0.0];
    }
    if t >= 1.0 {
        return [0.0; 4];
    }
    let c = [0.0, 0.0, 0.0, 0.0, 0.0, 126.0, -420.0, 540.0, -315.0, 70.0];
    let mut g = [0.0; 4];
    for (n, &cn) in c.iter().enumerate() {
        // k-th Taylor coefficient of t^n: C(n, k) t^(n−k).
        for (k, gk) in g.iter_mut().enumerate() {
            if k <= n {
                let binom = (0..k).fold(1.0, |b, i| b * (n - i) as f64 / (i + 1) as f64);
                *gk -= cn * binom * t.powi((n - k) as i32);
            }
        }
    }
    g[0] += 1.0;
    g
}

/// The manufactured flow (SI units).
#[derive(Debug, Clone, Copy)]
pub struct RigidManufactured {
    pub c: [f64; 2],
    pub radius: f64,
    pub velocity: [f64; 2],
    pub omega: f64,
    /// α₀, β₁, γ₁, β₂ (m²/s, m/s, m/s, m²/s... per the terms above).
    pub alpha0: f64,
    pub beta1: f64,
    pub gamma1: f64,
    pub beta2: f64,
    /// Cut-off radii R₁ < R₂.
    pub r1: f64,
    pub r2: f64,
    pub mu: f64,
}

/// Velocity, pressure and their jets at a point.
pub struct State {
    pub u: Jet,
    pub v: Jet,
    pub p: Jet,
}

impl RigidManufactured {
    /// Stream function and pressure jets of side `outside` at `x`, cut-off included.
    fn psi_p(&self, x: [f64; 2], outside: bool) -> (Jet, Jet) {
        let (xx, yy) = Jet::coords(x);
        let (cx, cy) = (xx + (-self.c[0]), yy + (-self.c[1]));
        let r2 = cx * cx + cy * cy;
        let big_r = self.radius;
        let rr = big_r * big_r;
        let mut psi = cy * self.velocity[0] - cx * self.velocity[1] - r2 * (0.5 * self.omega);
        let mut p = Jet::constant(0.0);
        if outside {
            let ln = r2.scale(1.0 / rr).ln().scale(0.5);
            let inv = r2.recip();
            let d0 = (r2 + (-rr) - ln * (2.0 * rr)) * self.alpha0;
            let d1 = (cx * ln - cx * 0.5 + cx * inv * (0.5 * rr)) * self.beta1;
            let e1 = (cy * ln - cy * 0.5 + cy * inv * (0.5 * rr)) * self.gamma1;
            let d2 = (cx * cx - cy * cy)
                * (Jet::constant(1.0 / rr) - inv * 2.0 + inv * inv * rr)
                * self.beta2;
            psi = psi + d0 + d1 + e1 + d2;
            p = (cy * inv * (2.0 * self.beta1) - cx * inv * (2.0 * self.gamma1)
                + cx * cy * inv * inv * (16.0 * self.beta2))
                * self.mu;
        }
        let r = r2.sqrt();
        let t = (r.value() - self.r1) / (self.r2 - self.r1);
        let zeta = (r + (-r.value()))
            .scale(1.0 / (self.r2 - self.r1))
            .compose(cutoff_taylor(t));
        // compose() drops the constant of its argument, so this is ζ(t + δr/(R₂ − R₁)).
        (psi * zeta, p * zeta)
    }

    /// Whether `x` is outside the circle.
    pub fn outside(&self, x: [f64; 2]) -> bool {
        (x[0] - self.c[0]).hypot(x[1] - self.c[1]) >= self.radius
    }

    /// `(u, v, p, ∇u = (u_x, u_y, v_x, v_y))` of side `outside` at `x`.
    pub fn state(&self, x: [f64; 2], outside: bool) -> (f64, f64, f64, [f64; 4]) {
        let (psi, p) = self.psi_p(x, outside);
        let grad = [psi.d(1, 1), psi.d(0, 2), -psi.d(2, 0), -psi.d(1, 1)];
        (psi.d(0, 1), -psi.d(1, 0), p.value(), grad)
    }

    /// `(u, v, p)` at `x` on the side `x` lies on.
    pub fn fields(&self, x: [f64; 2]) -> [f64; 3] {
        let (u, v, p, _) = self.state(x, self.outside(x));
        [u, v, p]
    }

    /// The body force `f = −μΔu + ∇p` at `x` (N/m³).
    pub fn body_force(&self, x: [f64; 2]) -> [f64; 2] {
        let (psi, p) = self.psi_p(x, self.outside(x));
        let lap = [psi.d(2, 1) + psi.d(0, 3), -(psi.d(3, 0) + psi.d(1, 2))];
        [-self.mu * lap[0] + p.d(1, 0), -self.mu * lap[1] + p.d(0, 1)]
    }

    /// The force density the boundary exerts on the fluid at the boundary point of angle θ,
    /// `F = −(σ⁺ − σ⁻) n` (N/m²).
    pub fn traction(&self, theta: f64) -> [f64; 2] {
        let n = [theta.cos(), theta.sin()];
        let x = [
            self.c[0] + self.radius * n[0],
            self.c[1] + self.radius * n[1],
        ];
        let sn = |outside: bool| {
            let (_, _, p, g) = self.state(x, outside);
            let s = [
                [-p + 2.0 * self.mu * g[0], self.mu * (g[1] + g[2])],
                [self.mu * (g[1] + g[2]), -p + 2.0 * self.mu * g[3]],
            ];
            [
                s[0][0] * n[0] + s[0][1] * n[1],
                s[1][0] * n[0] + s[1][1] * n[1],
            ]
        };
        let (a, b) = (sn(true), sn(false));
        [-(a[0] - b[0]), -(a[1] - b[1])]
    }

    /// Net force and torque of the boundary force density (trapezoidal rule, 4096 points).
    pub fn load(&self) -> ([f64; 2], f64) {
        let n = 4096;
        let ds = std::f64::consts::TAU * self.radius / n as f64;
        let (mut f, mut t) = ([0.0; 2], 0.0);
        for k in 0..n {
            let th = std::f64::consts::TAU * k as f64 / n as f64;
            let tr = self.traction(th);
            let r = [self.radius * th.cos(), self.radius * th.sin()];
            f[0] += tr[0] * ds;
            f[1] += tr[1] * ds;
            t += (r[0] * tr[1] - r[1] * tr[0]) * ds;
        }
        (f, t)
    }

    /// Largest `|−μΔu + ∇p|` over points at radii between R and R₁ (zero for exact Stokes
    /// flows), relative to the largest `|∇p|, |μΔu|` there.
    pub fn stokes_residual(&self) -> f64 {
        let (mut res, mut scale) = (0.0f64, 0.0f64);
        for k in 0..64 {
            let th = 0.37 + k as f64 * 0.1;
            for (rad, outside) in [
                (0.5 * self.radius, false),
                (0.99 * self.radius, false),
                (1.01 * self.radius, true),
                (0.5 * (self.radius + self.r1), true),
            ] {
                let x = [self.c[0] + rad * th.cos(), self.c[1] + rad * th.sin()];
                let (psi, p) = self.psi_p(x, outside);
                let lap = [psi.d(2, 1) + psi.d(0, 3), -(psi.d(3, 0) + psi.d(1, 2))];
                for (l, gp) in lap.iter().zip([p.d(1, 0), p.d(0, 1)]) {
                    res = res.max((-self.mu * l + gp).abs());
                    scale = scale.max(gp.abs()).max((self.mu * l).abs());
                }
            }
        }
        res / scale
    }
}

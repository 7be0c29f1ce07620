//! IIM right-hand-side corrections of the 5-point Laplacian at irregular cells.
//!
//! At a cell `P` whose neighbour `Q` lies across an interface crossing `X*` on the grid line
//! `PQ`, the extension of P's side to `Q` is `u_Q − s J(Q − X*)` (`s = +1` when `Q` is fluid,
//! `−1` when it is inside the particle, `J` from [`super::jumps`]). Hence
//! ```text
//!   (Σ_Q u_Q − 4 u_P)/h² = Σ_crossings s J(Q − X*)/h² =: C_P(q)
//! ```
//! with local truncation error O(h) on the irregular cells only, which keeps φ second order
//! (LeVeque & Li 1994; Li & Ito 2006, §6.1).

use super::{ControlPoints, JumpData, Regions};
use crate::geometry::{closest_parameter, Body};
use crate::grid::Grid;
use decomposition::Field;

/// One grid-line crossing seen from an owned cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossing {
    /// The owned cell `P`.
    pub cell: (isize, isize),
    pub particle: usize,
    /// Curve parameter of the crossing.
    pub t: f64,
    /// `Q − X*`.
    pub d: [f64; 2],
    /// `+1` if the neighbour is in the fluid, `−1` if inside the particle.
    pub sign: f64,
    pub normal: [f64; 2],
    pub tangent: [f64; 2],
    pub curvature: f64,
    /// `|X'(t)|`, to turn `dq/dt` into `dq/ds`.
    pub speed: f64,
}

impl Crossing {
    /// The jump data at the crossing: its geometry, and `(q, dq/ds)` interpolated from the
    /// particle's control-point values `q`, `dq/dt`.
    pub fn jump_data(&self, controls: &ControlPoints, q: &[f64], dq_dt: &[f64]) -> JumpData {
        let (qv, qt) = controls.interpolate(self.t, q, dq_dt);
        JumpData {
            x: [0.0; 2],
            normal: self.normal,
            tangent: self.tangent,
            curvature: self.curvature,
            q: qv,
            dq_ds: qt / self.speed,
        }
    }
}

/// All crossings of one rank's owned cells.
#[derive(Debug, Clone, Default)]
pub struct Crossings {
    pub list: Vec<Crossing>,
}

/// Root of `f` on `[0, 1]` given a sign change, by the Illinois variant of regula falsi.
pub(crate) fn root01(f: impl Fn(f64) -> f64) -> f64 {
    let (mut a, mut b) = (0.0, 1.0);
    let (mut fa, mut fb) = (f(a), f(b));
    let mut side = 0;
    for _ in 0..100 {
        let c = (a * fb - b * fa) / (fb - fa);
        let fc = f(c);
        if fc == 0.0 || (b - a).abs() < 1e-15 {
            return c;
        }
        if fc * fb > 0.0 {
            b = c;
            fb = fc;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            a = c;
            fa = fc;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
    }
    (a * fb - b * fa) / (fb - fa)
}

impl Crossings {
    /// Crossings of the owned columns `owned` (labels from `regions`).
    pub fn new(
        grid: &Grid,
        bodies: &[impl AsRef<Body>],
        regions: &Regions,
        owned: std::ops::Range<usize>,
    ) -> Self {
        let mut list = Vec::new();
        for i in owned {
            let i = i as isize;
            for j in 0..grid.ny as isize {
                let lp = regions.get(i, j).unwrap();
                for (di, dj) in [(-1isize, 0isize), (1, 0), (0, -1), (0, 1)] {
                    let Some(lq) = regions.get(i + di, j + dj) else {
                        continue;
                    };
                    if lq == lp {
                        continue;
                    }
                    let k = (lp.max(lq) - 1) as usize;
                    let p = bodies[k].as_ref();
                    let frame = p.frame();
                    let xp = grid.cell_center(i, j);
                    let xq = grid.cell_center(i + di, j + dj);
                    let at = |s: f64| [xp[0] + s * (xq[0] - xp[0]), xp[1] + s * (xq[1] - xp[1])];
                    let s = root01(|s| p.level_set(at(s)));
                    let xs = at(s);
                    let t = closest_parameter(p.shape.as_ref(), frame.to_body(xs));
                    let on = frame.to_world(p.shape.point(t));
                    let normal = frame.rotate(p.shape.normal(t));
                    list.push(Crossing {
                        cell: (i, j),
                        particle: k,
                        t,
                        d: [xq[0] - on[0], xq[1] - on[1]],
                        sign: if lq == 0 { 1.0 } else { -1.0 },
                        normal,
                        tangent: [-normal[1], normal[0]],
                        curvature: p.shape.curvature(t),
                        speed: p.shape.speed(t),
                    });
                }
            }
        }
        Self { list }
    }

    /// Adds `C(q)` to `rhs` (owned cells); `q[k]` and `dq_dt[k]` are particle k's values,
    /// `controls[k]` its curve (needed for every particle crossing an owned cell).
    pub fn add_correction(
        &self,
        h: f64,
        controls: &[Option<ControlPoints>],
        q: &[Vec<f64>],
        dq_dt: &[Vec<f64>],
        rhs: &mut Field,
    ) {
        let ih2 = 1.0 / (h * h);
        for c in &self.list {
            let curve = controls[c.particle]
                .as_ref()
                .expect("the curve of a particle crossing an owned cell");
            let jd = c.jump_data(curve, &q[c.particle], &dq_dt[c.particle]);
            rhs[c.cell] += c.sign * jd.jump(c.d) * ih2;
        }
    }
}

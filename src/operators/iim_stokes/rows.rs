//! IIM corrections of the MAC Stokes rows whose stencils cross a boundary.
//!
//! ```text
//!      +--v(i,j+1)--+        u-momentum at (i, j+½):   (c − Δ) u + p(i,j) − p(i−1,j)
//!      |            |        v-momentum at (i+½, j):   (c − Δ) v + p(i,j) − p(i,j−1)
//!   u(i,j)  p(i,j)  u(i+1,j) continuity at (i+½, j+½): −(u(i+1,j) − u(i,j) + v(i,j+1) − v(i,j))
//!      |            |
//!      +--v(i,j)----+        (grid units, 5-point −Δ)
//! ```
//!
//! A row at `x_r` holds on the side of `x_r`: `Σ_j a_rj w_j^{(side r)} = f_r`. A term at
//! `x_j` on the other side, across the crossing `X*` of the segment `x_r x_j`, is the other
//! side's value, so `w_j^{(side r)} = w_j − s_j J_w(x_j − X*)` (`s_j = +1` when `x_j` is in
//! the fluid, `−1` inside the body; `J_w` from [`super::jumps`]). Hence the rows act on the
//! grid values with the right-hand side `f_r + C_r`, `C_r = Σ_{j across} a_rj s_j J_w(x_j − X*)`,
//! with local truncation error O(h) at these rows only (LeVeque & Li, SIAM J. Sci. Comput. 18,
//! 1997, for the velocity and pressure rows; the continuity rows are corrected alike, so that
//! the discrete velocity is divergence-free on each side).
//!
//! Each term is stored with its coefficient `a_rj s_j α_q(x_j − X*)` and the angle θ* of `X*`
//! on its body's ring (its cosine and sine), so `C = Σ_q α_q Q_q(θ*)`, `Q_q(θ)` the
//! trigonometric interpolant of the control-point values, summed from its Fourier series
//! ([`TrigSeries`], formed once per body and product): two numbers per term instead of the N
//! interpolation weights (O(perimeter²) per body). Terms at the wall rows of v and the
//! no-slip ghosts of u are fixed values and are never crossed (the boundaries stay away from
//! the walls).

use super::controls::ArcControls;
use super::jumps::{LocalFrame, NQ};
use super::spectral::TrigSeries;
use crate::geometry::{closest_parameter, Body, Vec2};
use crate::grid::Grid;
use crate::operators::iim::correction::root01;
use crate::operators::iim::regions::{level_set_at, nearest_image};
use crate::operators::iim::Regions;

/// A MAC unknown: x-velocity faces, y-velocity faces, cell pressures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Component {
    U,
    V,
    P,
}

impl Component {
    /// Position of point `(i, j)` in grid units.
    #[inline]
    pub fn point(self, i: isize, j: isize) -> Vec2 {
        let (i, j) = (i as f64, j as f64);
        match self {
            Component::U => [i, j + 0.5],
            Component::V => [i + 0.5, j],
            Component::P => [i + 0.5, j + 0.5],
        }
    }
}

/// Region labels of the three staggerings.
#[derive(Debug, Clone)]
pub struct MacRegions {
    pub u: Regions,
    pub v: Regions,
    pub p: Regions,
}

impl MacRegions {
    /// Labels of columns `columns` (periodic x).
    pub fn new(grid: &Grid, bodies: &[impl AsRef<Body>], columns: std::ops::Range<isize>) -> Self {
        let (ny, c) = (grid.ny, columns);
        Self {
            u: Regions::staggered(grid, bodies, c.clone(), [0.0, 0.5], ny, true),
            v: Regions::staggered(grid, bodies, c.clone(), [0.5, 0.0], ny + 1, true),
            p: Regions::staggered(grid, bodies, c, [0.5, 0.5], ny, true),
        }
    }

    pub fn of(&self, c: Component) -> &Regions {
        match c {
            Component::U => &self.u,
            Component::V => &self.v,
            Component::P => &self.p,
        }
    }
}

/// One crossed term of one row.
#[derive(Debug, Clone, PartialEq)]
pub struct RowTerm {
    /// The row: its equation (momentum of U or V, continuity for P) and point.
    pub row: Component,
    pub cell: (isize, isize),
    pub body: usize,
    /// The crossing's angle θ on the body's ring as `(cos θ, sin θ)` ([`ArcControls::angle`]):
    /// one more word than θ, and no `sin_cos` per term and product.
    pub angle: [f64; 2],
    /// `a_rj s_j α_q(x_j − X*)`.
    pub alpha: [f64; NQ],
}

/// Why a row could not be corrected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RowError {
    #[error("bodies {0} and {1} are closer than one grid cell: a stencil crosses both")]
    TooClose(usize, usize),
}

/// The terms of a row at `(i, j)`: `(component, i, j, a_rj)`, wall-row and ghost terms left
/// out (they hold fixed values; the caller keeps boundaries away from them).
fn stencil(row: Component, i: isize, j: isize, ny: isize) -> Vec<(Component, isize, isize, f64)> {
    use Component::*;
    let mut t = Vec::with_capacity(6);
    match row {
        U => {
            t.extend([(U, i - 1, j, -1.0), (U, i + 1, j, -1.0)]);
            if j > 0 {
                t.push((U, i, j - 1, -1.0));
            }
            if j + 1 < ny {
                t.push((U, i, j + 1, -1.0));
            }
            t.extend([(P, i, j, 1.0), (P, i - 1, j, -1.0)]);
        }
        V => {
            t.extend([(V, i - 1, j, -1.0), (V, i + 1, j, -1.0)]);
            if j > 1 {
                t.push((V, i, j - 1, -1.0));
            }
            if j + 1 < ny {
                t.push((V, i, j + 1, -1.0));
            }
            t.extend([(P, i, j, 1.0), (P, i, j - 1, -1.0)]);
        }
        P => {
            t.extend([(U, i + 1, j, -1.0), (U, i, j, 1.0)]);
            if j + 1 < ny {
                t.push((V, i, j + 1, -1.0));
            }
            if j > 0 {
                t.push((V, i, j, 1.0));
            }
        }
    }
    t
}

/// The columns (unwrapped, inclusive) whose rows a body's boundary can cross: its bounding
/// box and two cells.
pub fn near_columns(grid: &Grid, body: &Body) -> (isize, isize) {
    let (c, r) = (
        body.pose.center,
        body.shape.bounding_radius() / grid.h + 2.0,
    );
    (
        (c[0] / grid.h - r).floor() as isize,
        (c[0] / grid.h + r).ceil() as isize,
    )
}

/// The crossed terms of every row in the owned columns `owned` (`controls[k]`: body k's
/// control points, needed for every body within two cells of an owned row).
pub fn row_terms(
    grid: &Grid,
    bodies: &[impl AsRef<Body>],
    controls: &[Option<ArcControls>],
    regions: &MacRegions,
    owned: std::ops::Range<usize>,
) -> Result<Vec<RowTerm>, RowError> {
    let ny = grid.ny as isize;
    let h = grid.h;
    let mut out = Vec::new();
    // Only rows within two cells of a body's bounding box can be crossed.
    let mut near = vec![None::<(isize, isize)>; owned.len()];
    for p in bodies.iter().map(AsRef::as_ref) {
        let (c, r) = (p.pose.center, p.shape.bounding_radius() / h + 2.0);
        let (j0, j1) = (
            ((c[1] / h - r).floor() as isize).max(0),
            ((c[1] / h + r).ceil() as isize).min(ny),
        );
        let (i0, i1) = near_columns(grid, p);
        for i in i0..=i1 {
            let col = i.rem_euclid(grid.nx as isize) as usize;
            if owned.contains(&col) {
                let e = &mut near[col - owned.start];
                *e = Some(e.map_or((j0, j1), |(a, b)| (a.min(j0), b.max(j1))));
            }
        }
    }
    for (il, range) in near.iter().enumerate() {
        let Some((jlo, jhi)) = *range else {
            continue;
        };
        let i = (owned.start + il) as isize;
        for (row, j0, j1) in [
            (Component::U, 0, ny),
            (Component::V, 1, ny),
            (Component::P, 0, ny),
        ] {
            let lab = regions.of(row);
            for j in j0.max(jlo)..j1.min(jhi + 1) {
                let lr = lab.get(i, j).expect("row labels cover the owned columns");
                for (comp, a, b, coef) in stencil(row, i, j, ny) {
                    let lt = regions
                        .of(comp)
                        .get(a, b)
                        .expect("labels cover one ghost column");
                    if lt == lr {
                        continue;
                    }
                    if lr != 0 && lt != 0 {
                        return Err(RowError::TooClose(lr as usize - 1, lt as usize - 1));
                    }
                    let k = (lr.max(lt) - 1) as usize;
                    let sign = if lt == 0 { 1.0 } else { -1.0 };
                    let xr = row.point(i, j);
                    let xt = comp.point(a, b);
                    let (frame, t, d) = crossing(grid, bodies[k].as_ref(), xr, xt);
                    let jump = match comp {
                        Component::U => frame.velocity_jump(d)[0],
                        Component::V => frame.velocity_jump(d)[1],
                        Component::P => frame.pressure_jump(d),
                    };
                    out.push(RowTerm {
                        row,
                        cell: (i, j),
                        body: k,
                        angle: controls[k]
                            .as_ref()
                            .expect("the control points of a body next to an owned row")
                            .angle(t),
                        alpha: jump.map(|x| coef * sign * x),
                    });
                }
            }
        }
    }
    Ok(out)
}

/// The boundary crossing of the segment from `xr` to `xt` (grid units, one end on each
/// side): the local frame there (grid units), its curve parameter, and `xt − X*`.
pub fn crossing(grid: &Grid, p: &Body, xr: Vec2, xt: Vec2) -> (LocalFrame, f64, Vec2) {
    let h = grid.h;
    let w = Some(grid.width);
    let at = |s: f64| {
        [
            (xr[0] + s * (xt[0] - xr[0])) * h,
            (xr[1] + s * (xt[1] - xr[1])) * h,
        ]
    };
    let s = root01(|s| level_set_at(p, at(s), w));
    let xs = at(s);
    let pose = nearest_image(p, xs[0], w);
    let t = closest_parameter(p.shape.as_ref(), pose.to_body(xs));
    let on = pose.to_world(p.shape.point(t));
    let frame = LocalFrame::of(p.shape.as_ref(), &pose, t, h);
    (frame, t, [xt[0] - on[0] / h, xt[1] - on[1] / h])
}

/// Adds `C` to the right-hand sides `(fu, fv, g)` (owned points), given the interface
/// quantities `q[k][q]` at the control points of each body a term refers to; returns the
/// corrections of the u-, v-momentum and continuity rows summed per slot, `slot[t]` being the
/// slot of term t (3 per slot, flat; the caller's slots are per body and column, so that the
/// sums can be added over the ranks in column order).
pub fn add_corrections(
    terms: &[RowTerm],
    slot: &[usize],
    slots: usize,
    q: &[[Vec<f64>; NQ]],
    fu: &mut decomposition::Field,
    fv: &mut decomposition::Field,
    g: &mut decomposition::Field,
) -> Vec<f64> {
    assert_eq!(slot.len(), terms.len(), "one slot per term");
    let mut totals = vec![0.0; 3 * slots];
    let mut series: Vec<Option<TrigSeries<NQ>>> = vec![None; q.len()];
    for (t, &s) in terms.iter().zip(slot) {
        let qt = series[t.body]
            .get_or_insert_with(|| TrigSeries::new(&q[t.body]))
            .eval(t.angle);
        let c: f64 = t.alpha.iter().zip(&qt).map(|(a, v)| a * v).sum();
        let (f, kind) = match t.row {
            Component::U => (&mut *fu, 0),
            Component::V => (&mut *fv, 1),
            Component::P => (&mut *g, 2),
        };
        totals[3 * s + kind] += c;
        f[t.cell] += c;
    }
    totals
}

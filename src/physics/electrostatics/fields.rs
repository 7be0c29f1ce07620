//! E = −grad φ on cell centres by central differences, made consistent across interfaces:
//! a neighbour on the other side of a crossing enters as the extension of the cell's own
//! side, `u_Q − s J(Q − X*)` (as in [`crate::operators::iim::correction`]), so E is second
//! order on both sides. Boundary faces use the ghost value of their condition.

use super::geometry::InterfaceGeometry;
use super::ElectricSolver;
use crate::physics::ElectricParams;
use decomposition::{Comm, Field};
use std::collections::HashMap;

/// `(E_x, E_y, |E|)` of the potential `u` with jumps `(qs, dq)` (as in
/// [`super::PotentialSolution`]), halo filled. `electric` gives the electrode values on the
/// Dirichlet faces; `None` marks the imaginary part of an AC amplitude, whose face values are
/// zero (or `exact_boundary_im`'s).
pub fn electric_field(
    comm: &Comm,
    solver: &ElectricSolver,
    electric: Option<&ElectricParams>,
    geo: &InterfaceGeometry,
    u: &Field,
    qs: &[Vec<f64>],
    dq: &[Vec<f64>],
) -> (Field, Field, Field) {
    let g = &solver.slab.grid;
    let h = g.h;
    let face = |x: [f64; 2]| match (electric, &solver.opts.exact_boundary_im) {
        (Some(e), _) => solver.boundary_value(e, x),
        (None, Some(f)) => f(x),
        (None, None) => 0.0,
    };
    let mut fix: HashMap<(isize, isize, isize, isize), f64> = HashMap::new();
    // Which owned cells have a fix in which direction: the few cells next to an interface
    // consult the map, the rest of the grid never hashes.
    let owned = u.owned_x();
    let (nx, ny) = (g.nx as isize, g.ny as isize);
    let near_index = |i: isize, j: isize| ((i - owned.start as isize) * ny + j) as usize;
    let mut near = vec![0u8; owned.len() * g.ny];
    for c in &geo.crossings.list {
        let jd = c.jump_data(geo.control(c.particle), &qs[c.particle], &dq[c.particle]);
        let dir = if c.d[0].abs() > c.d[1].abs() {
            (c.d[0].signum() as isize, 0)
        } else {
            (0, c.d[1].signum() as isize)
        };
        fix.insert((c.cell.0, c.cell.1, dir.0, dir.1), c.sign * jd.jump(c.d));
        if owned.contains(&(c.cell.0 as usize)) && (0..ny).contains(&c.cell.1) {
            near[near_index(c.cell.0, c.cell.1)] |= direction_bit(dir.0, dir.1);
        }
    }
    let exact_y = solver.opts.exact_boundary.is_some();
    let mut ex = Field::zeros(solver.layout.clone());
    let mut ey = Field::zeros(solver.layout.clone());
    let mut em = Field::zeros(solver.layout.clone());
    for i in u.owned_x() {
        let i = i as isize;
        for j in 0..ny {
            let p = g.cell_center(i, j);
            let near = near[near_index(i, j)];
            let nb = |di: isize, dj: isize| -> f64 {
                let (a, b) = (i + di, j + dj);
                if a < 0 || a >= nx {
                    let xf = if a < 0 { 0.0 } else { g.width };
                    return 2.0 * face([xf, p[1]]) - u[(i, j)];
                }
                if b < 0 || b >= ny {
                    if exact_y {
                        let yf = if b < 0 { 0.0 } else { g.height };
                        return 2.0 * face([p[0], yf]) - u[(i, j)];
                    }
                    return u[(i, j)];
                }
                if near & direction_bit(di, dj) == 0 {
                    return u[(a, b)];
                }
                u[(a, b)] - fix.get(&(i, j, di, dj)).copied().unwrap_or(0.0)
            };
            let gx = (nb(1, 0) - nb(-1, 0)) / (2.0 * h);
            let gy = (nb(0, 1) - nb(0, -1)) / (2.0 * h);
            ex[(i, j)] = -gx;
            ey[(i, j)] = -gy;
            em[(i, j)] = gx.hypot(gy);
        }
    }
    for f in [&mut ex, &mut ey, &mut em] {
        f.fill_halo(comm);
    }
    (ex, ey, em)
}

/// One bit per neighbour direction (east, west, north, south).
fn direction_bit(di: isize, dj: isize) -> u8 {
    match (di, dj) {
        (1, 0) => 1,
        (-1, 0) => 2,
        (0, 1) => 4,
        _ => 8,
    }
}

//! The advection term `(u·∇)u` of the Navier–Stokes equations on the MAC grid, by centred
//! differences (second order):
//!
//! ```text
//!   at u-points (i, j+½):  N_u = u (u_{i+1} − u_{i−1})/2h + v̄ (u_{j+1} − u_{j−1})/2h,
//!                          v̄ = the four v around the face
//!   at v-points (i+½, j):  N_v = ū (v_{i+1} − v_{i−1})/2h + v (v_{j+1} − v_{j−1})/2h
//! ```
//!
//! Wall images (`v = 0` on the walls, `u` odd about them) close the stencils at the no-slip
//! rows. The inertial flow of `physics::hydrodynamics` extrapolates it explicitly in time.

use crate::operators::ib::fill_wall_images;
use decomposition::{Comm, Field};

/// `(u·∇)u` at the u- and v-points of the MAC velocity `(u, v)` (m/s, spacing `h`), m/s²:
/// centred differences, v averaged to u-points and u to v-points, wall images for the no-slip
/// rows (fills the halos and wall images of `u` and `v`).
pub fn advection(comm: &Comm, u: &mut Field, v: &mut Field, h: f64) -> (Field, Field) {
    fill_wall_images(u, false);
    fill_wall_images(v, true);
    u.fill_halo(comm);
    v.fill_halo(comm);
    let (u, v) = (&*u, &*v);
    let mut nu = Field::zeros(u.layout().clone());
    let mut nv = Field::zeros(v.layout().clone());
    let ny = u.ny() as isize;
    for i in u.owned_x() {
        let i = i as isize;
        for j in 0..ny {
            let uu = u[(i, j)];
            let vv = 0.25 * (v[(i - 1, j)] + v[(i, j)] + v[(i - 1, j + 1)] + v[(i, j + 1)]);
            nu[(i, j)] = (uu * (u[(i + 1, j)] - u[(i - 1, j)])
                + vv * (u[(i, j + 1)] - u[(i, j - 1)]))
                / (2.0 * h);
        }
        for j in 1..ny {
            let uu = 0.25 * (u[(i, j - 1)] + u[(i + 1, j - 1)] + u[(i, j)] + u[(i + 1, j)]);
            let vv = v[(i, j)];
            nv[(i, j)] = (uu * (v[(i + 1, j)] - v[(i - 1, j)])
                + vv * (v[(i, j + 1)] - v[(i, j - 1)]))
                / (2.0 * h);
        }
    }
    (nu, nv)
}

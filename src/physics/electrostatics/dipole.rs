//! The induced dipole of a particle from the jumps of an interface solve.
//!
//! With `q = [∂_n φ]` on the boundary Γ_k of particle k, the particle's field outside is that
//! of the single layer `q` (Green's identity for the harmonic φ on both sides, `[φ] = 0`), so
//! its dipole moment about the centre `c` is `p = −∮ q (x − c) ds` in units where a line
//! dipole `p` has the potential `p·(x − c)/(2π |x − c|²)`. A circle of radius a in the
//! uniform field `E₀ x̂` has `q = −2 K E₀ cos θ` and `p = 2π a² K E₀ x̂`; an ellipse of
//! semi-axes a, b has `p = 2π a b K_L E₀` along each principal axis ([`crate::physics::ac`]).

use super::PotentialSolution;
use crate::geometry::Vec2;
use decomposition::Comm;

/// `∮ q (x − c) ds` of particle `k` for the real part of the solution and, in AC, for its
/// imaginary part: `[[Re_x, Re_y], [Im_x, Im_y]]` (zeros for Im in DC). The sums are exact
/// over the ranks ([`Comm::exact_dot`]), so the result does not depend on the decomposition.
/// Collective.
pub fn jump_moment(comm: &Comm, sol: &PotentialSolution, k: usize, c: Vec2) -> [[f64; 2]; 2] {
    let geo = &sol.geometry;
    let (mut wx, mut wy) = (vec![], vec![]);
    for f in &geo.fits {
        let (w, x) = if f.particle == k {
            let mk = &geo.control(k).markers.markers[f.index];
            (mk.weight, mk.x)
        } else {
            (0.0, c)
        };
        wx.push(w * (x[0] - c[0]));
        wy.push(w * (x[1] - c[1]));
    }
    let part = |q: &[f64]| [comm.exact_dot(q, &wx), comm.exact_dot(q, &wy)];
    let re = part(&sol.q);
    let im = sol.imaginary.as_ref().map_or([0.0; 2], |im| part(&im.q));
    [re, im]
}

//! The forward operator of the sharp-interface coupling, `λ ↦ u_Γ(λ)`: the corrections of
//! the control forces, one exact Fourier Stokes solve, the fitted boundary velocities.
//! Control forces and boundary velocities are this rank's (2 per control point, in the
//! layout's order); the `*_global` forms take and return every control point's values, for
//! verification and probing.

use super::geometry::{Rings, SharpGeometry};
use crate::operators::iim_stokes::{add_corrections, NQ};
use crate::solvers::stokes::{StokesSolver, StokesVec};
use decomposition::{Comm, Field};

/// Work fields of the Stokes solves of one sharp-interface solve.
pub struct SharpFlow<'a> {
    pub geometry: &'a SharpGeometry,
    stokes: &'a mut StokesSolver,
    /// The last flow and the control forces (this rank's) it belongs to.
    pub state: StokesVec,
    pub last: Option<Vec<f64>>,
    /// The rings of the last corrections.
    rings: Option<Rings>,
    /// Mean body force of the last solve (`NetFlux::Zero`).
    pub beta: f64,
    fu: Field,
    fv: Field,
    g: Field,
    wu: Field,
    wv: Field,
}

impl<'a> SharpFlow<'a> {
    pub fn new(geometry: &'a SharpGeometry, stokes: &'a mut StokesSolver) -> Self {
        let state = stokes.zeros();
        let (fu, fv, g) = (state.u.clone(), state.v.clone(), state.p.clone());
        Self {
            wu: Field::zeros(geometry.wide.0.clone()),
            wv: Field::zeros(geometry.wide.1.clone()),
            geometry,
            stokes,
            state,
            last: None,
            rings: None,
            beta: 0.0,
            fu,
            fv,
            g,
        }
    }

    /// The flow of control forces `lam` (this rank's, grid units) and the optional body force
    /// `(fu, fv)` (grid units) into `self.state`: the boundary velocity at this rank's control
    /// points (2 each) and the mean body force of a zero net flux. Collective.
    pub fn response(
        &mut self,
        comm: &Comm,
        lam: &[f64],
        body: Option<(&Field, &Field)>,
    ) -> (Vec<f64>, f64) {
        self.response_with_source(comm, lam, body, None)
    }

    /// The same with a mass source `g` in the continuity rows (grid units).
    pub fn response_with_source(
        &mut self,
        comm: &Comm,
        lam: &[f64],
        body: Option<(&Field, &Field)>,
        mass: Option<&Field>,
    ) -> (Vec<f64>, f64) {
        self.assemble(comm, lam, body, mass);
        let rep =
            self.stokes
                .solve_with_source(comm, &self.fu, &self.fv, Some(&self.g), &mut self.state);
        self.last = Some(lam.to_vec());
        self.beta = rep.mean_body_force;
        (self.boundary_velocities(comm), rep.mean_body_force)
    }

    /// The constraint's velocity at this rank's control points: [`SharpFlow::response`] plus
    /// the uniform normal mode ([`SharpGeometry::add_normal_mode`]). Collective.
    pub fn constraint_response(&mut self, comm: &Comm, lam: &[f64]) -> Vec<f64> {
        let mut v = self.response(comm, lam, None).0;
        self.add_normal_mode(&mut v);
        v
    }

    /// Adds the normal mode of the last corrections' forces to `vel` (this rank's points).
    pub fn add_normal_mode(&self, vel: &mut [f64]) {
        let rings = self.rings.as_ref().expect("corrections formed");
        self.geometry.add_normal_mode(rings, vel);
    }

    /// The right-hand side of the flow of `lam`: `(fu, fv, g)` = body force and mass source
    /// plus the corrections `C(λ)` (grid units).
    fn assemble(
        &mut self,
        comm: &Comm,
        lam: &[f64],
        body: Option<(&Field, &Field)>,
        mass: Option<&Field>,
    ) {
        let geo = self.geometry;
        let rings = geo.rings(comm, lam);
        match body {
            Some((bu, bv)) => {
                self.fu.raw_mut().copy_from_slice(bu.raw());
                self.fv.raw_mut().copy_from_slice(bv.raw());
            }
            None => {
                self.fu.fill(0.0);
                self.fv.fill(0.0);
            }
        }
        match mass {
            Some(g) => self.g.raw_mut().copy_from_slice(g.raw()),
            None => self.g.fill(0.0),
        }
        let mut totals = add_corrections(
            &geo.rows,
            &geo.slot,
            geo.slot_count(),
            &rings.q,
            &mut self.fu,
            &mut self.fv,
            &mut self.g,
        );
        // Discrete balances of each body: its momentum corrections must add up to the force
        // it exerts on the fluid, Σ λ (else the channel gains a different momentum than the
        // body gives), and its continuity corrections to zero (its interior keeps its
        // volume; else the remainder is spread over the whole channel). Both hold in the
        // continuum and to O(h²) here: the defect is removed evenly from the body's
        // corrected rows of each kind.
        totals.push(0.0);
        let ghost = geo.sums_plan.fill(comm, &totals);
        for b in &geo.balance {
            let sums = b.sums(&totals, &ghost);
            let ring = &rings.lambda[rings
                .lambda
                .binary_search_by_key(&b.body, |r| r.0)
                .expect("a body with corrected rows is read")]
            .1;
            let force = [
                ring.iter().step_by(2).sum::<f64>(),
                ring.iter().skip(1).step_by(2).sum::<f64>(),
                0.0,
            ];
            for (kind, f) in [&mut self.fu, &mut self.fv, &mut self.g]
                .into_iter()
                .enumerate()
            {
                let shift = (sums[kind] - force[kind]) / b.counts[kind];
                for &c in &b.cells[kind] {
                    f[c] -= shift;
                }
            }
        }
        self.rings = Some(rings);
    }

    /// The corrections `C(λ)` alone (grid units): u- and v-momentum, continuity; `lam` every
    /// control point's forces. Collective.
    pub fn corrections(&mut self, comm: &Comm, lam: &[f64]) -> (&Field, &Field, &Field) {
        let local = self.geometry.local_of(lam);
        self.assemble(comm, &local, None, None);
        (&self.fu, &self.fv, &self.g)
    }

    /// [`SharpFlow::response`] with every control point's forces and velocities.
    pub fn response_global(
        &mut self,
        comm: &Comm,
        lam: &[f64],
        body: Option<(&Field, &Field)>,
        mass: Option<&Field>,
    ) -> (Vec<f64>, f64) {
        let local = self.geometry.local_of(lam);
        let (v, beta) = self.response_with_source(comm, &local, body, mass);
        (self.geometry.global_of(comm, &v), beta)
    }

    /// [`SharpFlow::constraint_response`] with every control point's forces and velocities.
    pub fn constraint_response_global(&mut self, comm: &Comm, lam: &[f64]) -> Vec<f64> {
        let local = self.geometry.local_of(lam);
        let v = self.constraint_response(comm, &local);
        self.geometry.global_of(comm, &v)
    }

    /// The fitted boundary velocities (every control point's) of given velocity fields (owned
    /// values read) with the jumps of `lam` (every control point's, grid units). Collective.
    pub fn fitted_velocities(
        &mut self,
        comm: &Comm,
        u: &Field,
        v: &Field,
        lam: &[f64],
    ) -> Vec<f64> {
        self.state.u.raw_mut().copy_from_slice(u.raw());
        self.state.v.raw_mut().copy_from_slice(v.raw());
        let local = self.geometry.local_of(lam);
        self.rings = Some(self.geometry.rings(comm, &local));
        self.last = None;
        let vel = self.boundary_velocities(comm);
        self.geometry.global_of(comm, &vel)
    }

    /// Fitted velocities of the current state at this rank's control points, with the
    /// interface quantities of the last corrections. Collective (halo exchange only).
    pub fn boundary_velocities(&mut self, comm: &Comm) -> Vec<f64> {
        let geo = self.geometry;
        for (w, f) in [(&mut self.wu, &self.state.u), (&mut self.wv, &self.state.v)] {
            let (gw, gf, ny) = (w.layout().ghost, f.layout().ghost, f.ny());
            for i in f.owned_x() {
                let i = i as isize;
                w.column_mut(i)[gw..gw + ny].copy_from_slice(&f.column(i)[gf..gf + ny]);
            }
            w.fill_halo(comm);
        }
        let q = &self.rings.as_ref().expect("corrections formed").q;
        let mut out = Vec::with_capacity(2 * geo.fits.len());
        for f in &geo.fits {
            let qk: [f64; NQ] = std::array::from_fn(|c| q[f.body][c][f.index]);
            out.extend([f.u.eval(&self.wu, &qk), f.v.eval(&self.wv, &qk)]);
        }
        out
    }
}

//! The jump `q = [∂φ/∂n]` distributed by control point.
//!
//! Control point `(k, m)` belongs to the rank whose slab holds it, the rank that also forms
//! its fit ([`super::geometry::InterfaceGeometry::fits`]); a GMRES vector holds only those
//! values, in the order of the fits. Reading `q` somewhere needs its neighbours along the
//! curve ([`crate::operators::iim::ControlPoints`]):
//!
//! ```text
//!   fit at m:            q_m and dq/dt at m            ← q at m−2 … m+2
//!   crossing at t:       Lagrange nodes k0−1 … k0+2,    ← q at k0−3 … k0+4
//!                        each with its dq/dt
//! ```
//!
//! Those held by another rank are ghosts, filled from their owners before each use
//! ([`GhostPlan`]). A crossing lies within a cell of the slab and control points are about a
//! cell apart, so ghosts exist only within a few cells of a slab edge: what travels per
//! GMRES step is proportional to the control points near slab edges, not to all of them.

use crate::operators::iim::{ControlPoints, Crossings};
use decomposition::{Comm, GhostPlan};

/// Which control points this rank owns and reads, and how its ghosts are filled.
pub struct JumpLayout {
    /// `(k, m)` of each owned value, in global order (`offsets[k] + m` ascending).
    owned: Vec<(usize, usize)>,
    /// `(k, m)` of each ghost value, in the order the plan returns them.
    ghosts: Vec<(usize, usize)>,
    plan: GhostPlan,
    /// Whether this rank reads any `q` of particle k.
    touched: Vec<bool>,
}

impl JumpLayout {
    /// `controls`: the curves of the particles this rank reads (those of its control points
    /// and crossings); `owned`: this rank's control points in global order; `owner(k, m)`:
    /// the rank owning a control point of a particle this rank reads. Collective.
    pub fn new(
        comm: &Comm,
        controls: &[Option<ControlPoints>],
        offsets: &[usize],
        crossings: &Crossings,
        owned: Vec<(usize, usize)>,
        owner: impl Fn(usize, usize) -> usize,
    ) -> Self {
        let me = comm.rank();
        let mut read: Vec<Vec<bool>> = controls.iter().map(|_| Vec::new()).collect();
        let curve = |k: usize| controls[k].as_ref().expect("a particle this rank reads");
        let mut mark = |k: usize, centre: usize, reach: std::ops::RangeInclusive<isize>| {
            let n = curve(k).len();
            if read[k].is_empty() {
                read[k] = vec![false; n];
            }
            for o in reach {
                read[k][(centre as isize + o).rem_euclid(n as isize) as usize] = true;
            }
        };
        for &(k, m) in &owned {
            mark(k, m, -2..=2);
        }
        for c in &crossings.list {
            let (nodes, _) = curve(c.particle).lagrange_stencil(c.t);
            for m in nodes {
                mark(c.particle, m, -2..=2);
            }
        }
        let mut ghosts = Vec::new();
        let mut needed = Vec::new();
        for (k, r) in read.iter().enumerate() {
            for (m, _) in r.iter().enumerate().filter(|(_, &x)| x) {
                let o = owner(k, m);
                if o != me {
                    ghosts.push((k, m));
                    needed.push(((offsets[k] + m) as u64, o));
                }
            }
        }
        let ids: Vec<u64> = owned
            .iter()
            .map(|&(k, m)| (offsets[k] + m) as u64)
            .collect();
        let plan = GhostPlan::new(comm, &needed, |id| ids.binary_search(&id).ok())
            .expect("control-point owners agree on every rank");
        Self {
            owned,
            ghosts,
            plan,
            touched: read.iter().map(|r| !r.is_empty()).collect(),
        }
    }

    /// Number of control points this rank owns.
    pub fn len(&self) -> usize {
        self.owned.len()
    }

    pub fn is_empty(&self) -> bool {
        self.owned.is_empty()
    }

    /// `(k, m)` of the owned values.
    pub fn owned(&self) -> &[(usize, usize)] {
        &self.owned
    }

    /// `(q_k, dq_k/dt)` per particle from this rank's owned values and the ghosts: full
    /// length for the particles this rank reads (valid at the points it reads), empty for
    /// the others. `controls` as in [`JumpLayout::new`]. Collective.
    pub fn expand(
        &self,
        comm: &Comm,
        controls: &[Option<ControlPoints>],
        q: &[f64],
    ) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
        assert_eq!(
            q.len(),
            self.owned.len(),
            "one jump per owned control point"
        );
        let ghost = self.plan.fill(comm, q);
        let mut qs: Vec<Vec<f64>> = controls
            .iter()
            .zip(&self.touched)
            .map(|(c, &t)| match (c, t) {
                (Some(c), true) => vec![0.0; c.len()],
                (None, true) => panic!("jumps read on a particle this rank does not read"),
                (_, false) => Vec::new(),
            })
            .collect();
        for (&(k, m), &v) in self
            .owned
            .iter()
            .zip(q)
            .chain(self.ghosts.iter().zip(&ghost))
        {
            qs[k][m] = v;
        }
        let dq = qs
            .iter()
            .zip(controls)
            .map(|(qk, c)| c.as_ref().map_or_else(Vec::new, |c| c.dq_dt(qk)))
            .collect();
        (qs, dq)
    }
}

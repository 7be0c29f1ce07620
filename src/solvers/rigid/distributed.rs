//! The mobility problem of [`super`] with its unknowns distributed over the ranks.
//!
//! Each marker belongs to the rank whose slab holds it, each body to the rank whose slab
//! holds its centre (its owner). A rank's part of a Krylov vector is
//!
//! ```text
//!   [ λ_m (2 per marker it owns, by global marker id) | Y_k (3 per body it owns, by body) ]
//! ```
//!
//! and inner products are exact sums ([`ExactSpace`]), so the iteration is bitwise the same
//! for any rank count. What needs all of a body's markers at once (the constraint `Kᵀλ`, the
//! rigid velocity `K Y` at the markers, the body's preconditioner block) is done by its owner
//! alone: the few ranks holding markers of a body send the owner their values
//! ([`MarkerLayout::gather`]) and get the owner's back ([`MarkerLayout::scatter`]). Only
//! markers of bodies that cross a slab edge travel, and only between their holders and the
//! owner; the owner sums over a body's markers in marker order, as the replicated solve did.

use super::{k_row, relaxed, BlobModel, BodyMarkers, PreconditionerError, RigidPreconditioner};
use crate::geometry::Vec2;
use crate::solvers::krylov::{ExactSpace, KrylovParams, KrylovReport};
use decomposition::Comm;

/// One body's marker ring as a rank that holds some of it (or owns the body) sees it.
#[derive(Debug, Clone)]
pub struct BodyRing {
    /// The body's index in the scene.
    pub index: usize,
    /// The rank owning the body.
    pub owner: usize,
    /// Global id of its first marker (ids are consecutive along the ring).
    pub offset: usize,
    /// Every marker relative to the body centre, grid units.
    pub rel: Vec<Vec2>,
    /// The rank owning each marker.
    pub ranks: Vec<usize>,
}

/// Which markers and bodies this rank holds, and the owner exchange plan.
#[derive(Debug, Clone)]
pub struct MarkerLayout {
    rings: Vec<BodyRing>,
    /// This rank's markers as (ring, marker of the ring), by global id.
    owned: Vec<(usize, usize)>,
    /// Rings of the bodies this rank owns, by body index.
    owned_bodies: Vec<usize>,
    /// Where each owned body's markers start in the owner's vectors.
    slot_start: Vec<usize>,
    owner_markers: usize,
    /// Gather direction: markers sent to each rank, as indices into `owned`.
    send_counts: Vec<usize>,
    send_order: Vec<usize>,
    /// Markers received from each rank and their slots in the owner's vectors.
    recv_counts: Vec<usize>,
    recv_slots: Vec<usize>,
    /// Markers this rank owns of bodies it owns: (index into `owned`, slot).
    self_pairs: Vec<(usize, usize)>,
}

impl MarkerLayout {
    /// `rings`: every body this rank owns or holds a marker of, by body index.
    pub fn new(rank: usize, ranks: usize, rings: Vec<BodyRing>) -> Self {
        let mut owned = Vec::new();
        for (r, ring) in rings.iter().enumerate() {
            owned.extend(
                (0..ring.rel.len())
                    .filter(|&a| ring.ranks[a] == rank)
                    .map(|a| (r, a)),
            );
        }
        let owned_bodies: Vec<usize> = (0..rings.len())
            .filter(|&r| rings[r].owner == rank)
            .collect();
        let mut slot_start = Vec::with_capacity(owned_bodies.len());
        let mut owner_markers = 0;
        for &r in &owned_bodies {
            slot_start.push(owner_markers);
            owner_markers += rings[r].rel.len();
        }
        let mut send_counts = vec![0; ranks];
        let mut send_order = Vec::new();
        let mut self_pairs = Vec::new();
        for (dest, count) in send_counts.iter_mut().enumerate() {
            for (i, &(r, a)) in owned.iter().enumerate() {
                if rings[r].owner != dest {
                    continue;
                }
                if dest == rank {
                    let j = owned_bodies.binary_search(&r).expect("owned body");
                    self_pairs.push((i, slot_start[j] + a));
                } else {
                    *count += 1;
                    send_order.push(i);
                }
            }
        }
        let mut recv_counts = vec![0; ranks];
        let mut recv_slots = Vec::new();
        for (src, count) in recv_counts.iter_mut().enumerate() {
            if src == rank {
                continue;
            }
            for (j, &r) in owned_bodies.iter().enumerate() {
                for (a, &holder) in rings[r].ranks.iter().enumerate() {
                    if holder == src {
                        *count += 1;
                        recv_slots.push(slot_start[j] + a);
                    }
                }
            }
        }
        Self {
            rings,
            owned,
            owned_bodies,
            slot_start,
            owner_markers,
            send_counts,
            send_order,
            recv_counts,
            recv_slots,
            self_pairs,
        }
    }

    /// The rings this rank holds, by body index.
    pub fn rings(&self) -> &[BodyRing] {
        &self.rings
    }

    /// Markers this rank owns.
    pub fn markers(&self) -> usize {
        self.owned.len()
    }

    /// Global ids of this rank's markers, ascending.
    pub fn marker_ids(&self) -> impl Iterator<Item = usize> + '_ {
        self.owned.iter().map(|&(r, a)| self.rings[r].offset + a)
    }

    /// The bodies this rank owns: (body index, global id of the first marker, markers).
    pub fn owned_bodies(&self) -> impl Iterator<Item = (usize, usize, usize)> + '_ {
        self.owned_bodies.iter().map(|&r| {
            let g = &self.rings[r];
            (g.index, g.offset, g.rel.len())
        })
    }

    /// Markers of the bodies this rank owns (the length of an owner vector per component).
    pub fn owner_markers(&self) -> usize {
        self.owner_markers
    }

    /// Markers this rank sends to other bodies' owners in one gather (the same come back in
    /// a scatter).
    pub fn remote_markers(&self) -> usize {
        self.send_order.len()
    }

    /// Values (`stride` per marker) of this rank's markers → the owners' vectors: on return,
    /// every marker of every body this rank owns, body by body in marker order.
    pub fn gather(&self, comm: &Comm, local: &[f64], stride: usize) -> Vec<f64> {
        assert_eq!(local.len(), stride * self.owned.len());
        let send: Vec<f64> = self
            .send_order
            .iter()
            .flat_map(|&i| local[stride * i..stride * (i + 1)].iter().copied())
            .collect();
        let recv = self.exchange(comm, &send, &self.send_counts, &self.recv_counts, stride);
        let mut out = vec![0.0; stride * self.owner_markers];
        for &(i, slot) in &self.self_pairs {
            out[stride * slot..stride * (slot + 1)]
                .copy_from_slice(&local[stride * i..stride * (i + 1)]);
        }
        for (k, &slot) in self.recv_slots.iter().enumerate() {
            out[stride * slot..stride * (slot + 1)]
                .copy_from_slice(&recv[stride * k..stride * (k + 1)]);
        }
        out
    }

    /// The transpose of [`MarkerLayout::gather`]: owners' marker values back to the ranks
    /// holding the markers.
    pub fn scatter(&self, comm: &Comm, owner: &[f64], stride: usize) -> Vec<f64> {
        assert_eq!(owner.len(), stride * self.owner_markers);
        let send: Vec<f64> = self
            .recv_slots
            .iter()
            .flat_map(|&s| owner[stride * s..stride * (s + 1)].iter().copied())
            .collect();
        let recv = self.exchange(comm, &send, &self.recv_counts, &self.send_counts, stride);
        let mut out = vec![0.0; stride * self.owned.len()];
        for &(i, slot) in &self.self_pairs {
            out[stride * i..stride * (i + 1)]
                .copy_from_slice(&owner[stride * slot..stride * (slot + 1)]);
        }
        for (k, &i) in self.send_order.iter().enumerate() {
            out[stride * i..stride * (i + 1)].copy_from_slice(&recv[stride * k..stride * (k + 1)]);
        }
        out
    }

    /// Personalised exchange between holders and owners. Every rank knows both sides'
    /// counts from the replicated body state, so no count is exchanged.
    fn exchange(
        &self,
        comm: &Comm,
        send: &[f64],
        send_counts: &[usize],
        recv_counts: &[usize],
        stride: usize,
    ) -> Vec<f64> {
        let sc: Vec<usize> = send_counts.iter().map(|c| c * stride).collect();
        let rc: Vec<usize> = recv_counts.iter().map(|c| c * stride).collect();
        comm.all_to_all_f64(send, &sc, &rc)
    }

    /// The block preconditioner of the bodies this rank owns (their markers in owner order).
    /// Collective: a body whose block fails is reported by every rank.
    pub fn preconditioner(
        &self,
        comm: &Comm,
        model: BlobModel,
    ) -> Result<RigidPreconditioner, PreconditionerError> {
        let bodies = self
            .owned_bodies
            .iter()
            .zip(&self.slot_start)
            .map(|(&r, &s)| BodyMarkers {
                range: s..s + self.rings[r].rel.len(),
                rel: self.rings[r].rel.clone(),
            })
            .collect();
        let local = RigidPreconditioner::new(bodies, model)
            .map_err(|e| self.rings[self.owned_bodies[e.body]].index);
        let failed = comm.min(local.as_ref().err().map_or(f64::INFINITY, |&k| k as f64));
        match local {
            Ok(pre) if failed.is_infinite() => Ok(pre),
            _ => Err(PreconditionerError {
                body: failed as usize,
            }),
        }
    }

    /// `y = A x` on this rank's part; `mobility(λ)` is `M λ` at this rank's markers.
    fn apply_saddle(
        &self,
        comm: &Comm,
        mobility: &mut impl FnMut(&[f64]) -> Vec<f64>,
        x: &[f64],
        y: &mut [f64],
    ) {
        let nl = 2 * self.owned.len();
        let ml = mobility(&x[..nl]);
        let lam = self.gather(comm, &x[..nl], 2);
        let mut ky = vec![0.0; 2 * self.owner_markers];
        for (j, (&r, &s)) in self.owned_bodies.iter().zip(&self.slot_start).enumerate() {
            let yk = [x[nl + 3 * j], x[nl + 3 * j + 1], x[nl + 3 * j + 2]];
            let mut load = [0.0; 3];
            for (a, rr) in self.rings[r].rel.iter().enumerate() {
                let m = s + a;
                let kr = k_row(*rr);
                for c in 0..2 {
                    ky[2 * m + c] = (0..3).map(|i| kr[c][i] * yk[i]).sum::<f64>();
                    for (l, k) in load.iter_mut().zip(kr[c]) {
                        *l += k * lam[2 * m + c];
                    }
                }
            }
            for i in 0..3 {
                y[nl + 3 * j + i] = -load[i];
            }
        }
        let ky = self.scatter(comm, &ky, 2);
        for ((yv, m), k) in y[..nl].iter_mut().zip(&ml).zip(&ky) {
            *yv = m - k;
        }
    }

    /// `z ≈ A⁻¹ r` by the owners' blocks.
    fn precondition(&self, comm: &Comm, pre: &RigidPreconditioner, r: &[f64], z: &mut [f64]) {
        let nl = 2 * self.owned.len();
        let mut ro = self.gather(comm, &r[..nl], 2);
        ro.extend_from_slice(&r[nl..]);
        let mut zo = vec![0.0; ro.len()];
        pre.apply(&ro, &mut zo);
        let no = 2 * self.owner_markers;
        z[nl..].copy_from_slice(&zo[no..]);
        z[..nl].copy_from_slice(&self.scatter(comm, &zo[..no], 2));
    }

    /// Length of this rank's part of a vector `[λ, Y]`.
    pub fn unknowns(&self) -> usize {
        2 * self.owned.len() + 3 * self.owned_bodies.len()
    }

    /// Solves the mobility problem ([`super::solve`]) on this rank's part: `background`
    /// (2 per marker of this rank, or empty), `loads` of every body (replicated), `x` this
    /// rank's part of the warm start and of the solution. Collective.
    #[allow(clippy::too_many_arguments)]
    pub fn solve(
        &self,
        comm: &Comm,
        pre: &RigidPreconditioner,
        mut mobility: impl FnMut(&[f64], f64) -> Vec<f64>,
        background: &[f64],
        loads: &[[f64; 3]],
        x: &mut Vec<f64>,
        params: &KrylovParams,
        etas: (f64, f64),
    ) -> KrylovReport {
        let nl = 2 * self.owned.len();
        let n = self.unknowns();
        if x.len() != n {
            *x = vec![0.0; n];
        }
        let mut b = vec![0.0; n];
        for (bm, w) in b[..nl].iter_mut().zip(background) {
            *bm = -w;
        }
        for (j, &r) in self.owned_bodies.iter().enumerate() {
            for i in 0..3 {
                b[nl + 3 * j + i] = -loads[self.rings[r].index][i];
            }
        }
        relaxed::relaxed_fgmres_in(
            &ExactSpace { comm },
            |v: &[f64]| !comm.any(v.iter().any(|x| *x != 0.0)),
            |v, w, eta| self.apply_saddle(comm, &mut |l: &[f64]| mobility(l, eta), v, w),
            |r, z| self.precondition(comm, pre, r, z),
            &b,
            x,
            params,
            etas,
        )
    }

    /// The rigid-body values `Y` of every body (3 each, by body index) on every rank, from
    /// this rank's part `y` (3 per owned body). Communication ∝ bodies.
    pub fn replicate_bodies(&self, comm: &Comm, y: &[f64], bodies: usize) -> Vec<f64> {
        let local: Vec<f64> = self
            .owned_bodies
            .iter()
            .enumerate()
            .flat_map(|(j, &r)| {
                [
                    self.rings[r].index as f64,
                    y[3 * j],
                    y[3 * j + 1],
                    y[3 * j + 2],
                ]
            })
            .collect();
        let mut out = vec![0.0; 3 * bodies];
        for t in comm.all_gather_f64(&local).chunks_exact(4) {
            let k = t[0] as usize;
            out[3 * k..3 * k + 3].copy_from_slice(&t[1..]);
        }
        out
    }

    /// This rank's part of the vector `[λ, Y]` from the owners' λ (2 per marker of each owned
    /// body) and every body's `Y` (replicated, 3 per body).
    pub fn local_part(&self, comm: &Comm, owner_lambda: &[f64], y: &[f64]) -> Vec<f64> {
        let mut x = self.scatter(comm, owner_lambda, 2);
        for &r in &self.owned_bodies {
            let k = self.rings[r].index;
            x.extend_from_slice(&y[3 * k..3 * k + 3]);
        }
        x
    }

    /// Rigid velocity `K Y` at this rank's markers (`y`: 3 per body, every body).
    pub fn rigid_velocities(&self, y: &[f64]) -> Vec<Vec2> {
        self.owned
            .iter()
            .map(|&(r, a)| {
                let ring = &self.rings[r];
                let kr = k_row(ring.rel[a]);
                let yk = &y[3 * ring.index..3 * ring.index + 3];
                [
                    (0..3).map(|j| kr[0][j] * yk[j]).sum(),
                    (0..3).map(|j| kr[1][j] * yk[j]).sum(),
                ]
            })
            .collect()
    }
}

//! Lagrangian points (IB markers, say) owned by the rank whose slab holds them.
//!
//! Each point has a unique global id, a position and `stride` payload values. After points
//! move, [`PointSet::migrate`] sends each to the owner of its column. As in AMReX's
//! redistribution with a displacement bound, a point may only move into a neighbouring slab
//! per migration; farther is an error (the time step was too large). Points are kept sorted
//! by id, so their order, and anything summed over them in that order, does not depend on
//! the rank count.

use crate::comm::CommKind;
use crate::{Comm, DecompositionError, Layout, Side};
use mpi::datatype::{Partition as MpiPartition, PartitionMut};
use mpi::traits::*;
use mpi::Count;

#[derive(Debug, Clone, Default, PartialEq)]
pub struct PointSet {
    pub stride: usize,
    pub ids: Vec<u64>,
    /// Positions, `[x0, y0, x1, y1, ...]`.
    pub pos: Vec<f64>,
    /// Payload, `stride` values per point.
    pub data: Vec<f64>,
}

impl PointSet {
    pub fn new(stride: usize) -> Self {
        Self {
            stride,
            ..Default::default()
        }
    }

    pub fn len(&self) -> usize {
        self.ids.len()
    }

    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// Orders the points by id (what [`PointSet::migrate`] leaves them in).
    pub fn sort_by_id(&mut self) {
        let mut order: Vec<usize> = (0..self.len()).collect();
        order.sort_by_key(|&k| self.ids[k]);
        let st = self.stride;
        self.ids = order.iter().map(|&k| self.ids[k]).collect();
        self.pos = order
            .iter()
            .flat_map(|&k| [self.pos[2 * k], self.pos[2 * k + 1]])
            .collect();
        self.data = order
            .iter()
            .flat_map(|&k| self.data[k * st..(k + 1) * st].iter().copied())
            .collect();
    }

    pub fn push(&mut self, id: u64, x: f64, y: f64, payload: &[f64]) {
        assert_eq!(payload.len(), self.stride);
        self.ids.push(id);
        self.pos.extend_from_slice(&[x, y]);
        self.data.extend_from_slice(payload);
    }

    /// Sends every point to the rank owning the cell column of its x (cell width `h`,
    /// periodic wrap when `layout.periodic_x`, which also brings the positions back into
    /// `[0, nx h)`). `layout` is any field layout on the grid.
    pub fn migrate(
        &mut self,
        comm: &Comm,
        layout: &Layout,
        h: f64,
    ) -> Result<(), DecompositionError> {
        let me = comm.rank();
        let p = comm.size();
        let ncols = if layout.periodic_x || layout.stagger != crate::Stagger::FaceX {
            layout.nx
        } else {
            layout.nx - 1
        };
        let owners = (0..self.len())
            .map(|k| {
                let x = self.pos[2 * k];
                if !x.is_finite() {
                    return Err(DecompositionError::PointNotFinite { id: self.ids[k] });
                }
                let col = (x / h).floor() as i64;
                // Non-periodic: a point just outside an end belongs to the end slab.
                let col = if layout.periodic_x {
                    col.rem_euclid(ncols as i64)
                } else {
                    col.clamp(0, ncols as i64 - 1)
                };
                let owner = (0..layout.ranks())
                    .find(|&r| layout.owned_x_of(r).contains(&(col as usize)))
                    .unwrap();
                let near =
                    owner == me || [layout.left, layout.right].contains(&Side::Neighbour(owner));
                if near {
                    Ok(owner)
                } else {
                    Err(DecompositionError::PointTooFar {
                        id: self.ids[k],
                        x,
                        owner,
                        rank: me,
                    })
                }
            })
            .collect::<Result<Vec<_>, _>>();
        // Every rank must learn of a failure anywhere, or the others would hang below.
        let failed = comm.any(owners.is_err());
        let owners = match owners {
            Ok(o) if !failed => o,
            Ok(_) => return Err(DecompositionError::PeerFailed),
            Err(e) => return Err(e),
        };
        // Periodic images are brought back into [0, nx h), where the owner stores them.
        if layout.periodic_x {
            let period = ncols as f64 * h;
            for k in 0..self.len() {
                self.pos[2 * k] = self.pos[2 * k].rem_euclid(period);
            }
        }
        if p == 1 {
            self.sort_by_id();
            return Ok(());
        }
        let rec = 2 + self.stride;
        let mut by_dest: Vec<Vec<usize>> = vec![Vec::new(); p];
        for (k, &o) in owners.iter().enumerate() {
            by_dest[o].push(k);
        }
        let mut send_ids = Vec::with_capacity(self.len());
        let mut send_vals = Vec::with_capacity(self.len() * rec);
        for list in &by_dest {
            for &k in list {
                send_ids.push(self.ids[k]);
                send_vals.extend_from_slice(&self.pos[2 * k..2 * k + 2]);
                send_vals.extend_from_slice(&self.data[k * self.stride..(k + 1) * self.stride]);
            }
        }
        let counts: Vec<Count> = by_dest.iter().map(|l| l.len() as Count).collect();
        let recv_ids = all_to_all(comm, &send_ids, &counts, 1);
        let recv_vals = all_to_all(comm, &send_vals, &counts, rec);
        let mut order: Vec<usize> = (0..recv_ids.len()).collect();
        order.sort_by_key(|&k| recv_ids[k]);
        self.ids = order.iter().map(|&k| recv_ids[k]).collect();
        self.pos = order
            .iter()
            .flat_map(|&k| [recv_vals[k * rec], recv_vals[k * rec + 1]])
            .collect();
        self.data = order
            .iter()
            .flat_map(|&k| recv_vals[k * rec + 2..(k + 1) * rec].iter().copied())
            .collect();
        Ok(())
    }
}

/// All-to-all of `counts[r]` records of `width` values to each rank `r`.
fn all_to_all<T: Equivalence + Copy + Default>(
    comm: &Comm,
    send: &[T],
    counts: &[Count],
    width: usize,
) -> Vec<T> {
    let me = comm.rank();
    let sent: usize = counts
        .iter()
        .enumerate()
        .filter(|&(r, _)| r != me)
        .map(|(_, &c)| c as usize * width * std::mem::size_of::<T>())
        .sum();
    comm.timed(CommKind::AllToAll, sent, || {
        exchange(comm, send, counts, width)
    })
}

fn exchange<T: Equivalence + Copy + Default>(
    comm: &Comm,
    send: &[T],
    counts: &[Count],
    width: usize,
) -> Vec<T> {
    let world = comm.raw();
    let w = width as Count;
    let send_counts: Vec<Count> = counts.iter().map(|c| c * w).collect();
    let mut recv_counts = vec![0 as Count; counts.len()];
    world.all_to_all_into(&send_counts[..], &mut recv_counts[..]);
    let displs = |c: &[Count]| -> Vec<Count> {
        c.iter()
            .scan(0, |a, &x| {
                let d = *a;
                *a += x;
                Some(d)
            })
            .collect()
    };
    let sd = displs(&send_counts);
    let rd = displs(&recv_counts);
    let mut recv = vec![T::default(); recv_counts.iter().sum::<Count>() as usize];
    {
        let sp = MpiPartition::new(send, &send_counts[..], &sd[..]);
        let mut rp = PartitionMut::new(&mut recv[..], &recv_counts[..], &rd[..]);
        world.all_to_all_varcount_into(&sp, &mut rp);
    }
    recv
}

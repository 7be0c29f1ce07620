//! Halo exchange along the decomposed x axis.
//!
//! `fill_halo` copies the `g` owned columns next to each slab side into the neighbour's
//! ghosts (periodic wrap included); `accumulate_halo` is its adjoint: ghost columns are sent
//! back and *added* to the owner's columns, then zeroed (IB spreading). Whole columns move,
//! y-ghosts included, so filling y-ghosts first makes the corners right too. Ghosts on a
//! [`Side::Physical`](crate::Side) are left alone: they belong to the physics' boundary
//! conditions.

use crate::comm::CommKind;
use crate::{Comm, Field};
use mpi::traits::*;

const LEFTWARD: i32 = 11;
const RIGHTWARD: i32 = 12;

/// Ghost width, column length, owned columns and the ranks behind each side.
struct HaloShape {
    g: usize,
    len: usize,
    n: usize,
    left: Option<usize>,
    right: Option<usize>,
}

impl Field {
    /// `None` without ghosts (nothing to exchange).
    fn halo_shape(&self, comm: &Comm) -> Option<HaloShape> {
        let l = self.layout();
        let me = comm.rank();
        (l.ghost > 0).then(|| HaloShape {
            g: l.ghost,
            len: l.column_len(),
            n: l.local_nx(),
            left: l.left.source(me),
            right: l.right.source(me),
        })
    }

    /// Fills x-ghosts from the neighbouring slabs (or the periodic image).
    pub fn fill_halo(&mut self, comm: &Comm) {
        let Some(HaloShape {
            g,
            len,
            n,
            left,
            right,
        }) = self.halo_shape(comm)
        else {
            return;
        };
        let data = self.raw_mut();
        let first: Vec<f64> = data[g * len..2 * g * len].to_vec();
        let last: Vec<f64> = data[n * len..(n + g) * len].to_vec();
        let (lo, rest) = data.split_at_mut(g * len);
        let hi = &mut rest[n * len..];
        exchange_pair(comm, left, right, &first, &last, lo, hi);
    }

    /// Adds x-ghost contributions to their owners and zeroes those ghosts.
    pub fn accumulate_halo(&mut self, comm: &Comm) {
        let Some(HaloShape {
            g,
            len,
            n,
            left,
            right,
        }) = self.halo_shape(comm)
        else {
            return;
        };
        let data = self.raw_mut();
        let lo_ghost: Vec<f64> = data[..g * len].to_vec();
        let hi_ghost: Vec<f64> = data[(n + g) * len..].to_vec();
        let mut from_left = vec![0.0; g * len];
        let mut from_right = vec![0.0; g * len];
        // Our left ghosts go to the left neighbour's last columns; we receive its right ghosts.
        exchange_pair(
            comm,
            left,
            right,
            &lo_ghost,
            &hi_ghost,
            &mut from_left,
            &mut from_right,
        );
        if left.is_some() {
            data[..g * len].fill(0.0);
            for (d, s) in data[g * len..2 * g * len].iter_mut().zip(&from_left) {
                *d += s;
            }
        }
        if right.is_some() {
            data[(n + g) * len..].fill(0.0);
            for (d, s) in data[n * len..(n + g) * len].iter_mut().zip(&from_right) {
                *d += s;
            }
        }
    }
}

/// Sends `to_left` leftward and `to_right` rightward; receives the left neighbour's
/// rightward message into `from_left` and the right neighbour's leftward one into
/// `from_right`. A `None` side sends and receives nothing.
fn exchange_pair(
    comm: &Comm,
    left: Option<usize>,
    right: Option<usize>,
    to_left: &[f64],
    to_right: &[f64],
    from_left: &mut [f64],
    from_right: &mut [f64],
) {
    let me = comm.rank();
    if left == Some(me) && right == Some(me) {
        from_right.copy_from_slice(to_left);
        from_left.copy_from_slice(to_right);
        return;
    }
    let world = comm.raw();
    let sent = 8 * (left.map_or(0, |_| to_left.len()) + right.map_or(0, |_| to_right.len()));
    comm.timed(CommKind::Halo, sent, || {
        mpi::request::scope(|scope| {
            let r_left = left.map(|r| {
                world
                    .process_at_rank(r as i32)
                    .immediate_receive_into_with_tag(scope, from_left, RIGHTWARD)
            });
            let r_right = right.map(|r| {
                world
                    .process_at_rank(r as i32)
                    .immediate_receive_into_with_tag(scope, from_right, LEFTWARD)
            });
            let s_left = left.map(|r| {
                world
                    .process_at_rank(r as i32)
                    .immediate_send_with_tag(scope, to_left, LEFTWARD)
            });
            let s_right = right.map(|r| {
                world
                    .process_at_rank(r as i32)
                    .immediate_send_with_tag(scope, to_right, RIGHTWARD)
            });
            for r in [r_left, r_right].into_iter().flatten() {
                r.wait();
            }
            for s in [s_left, s_right].into_iter().flatten() {
                s.wait();
            }
        })
    });
}

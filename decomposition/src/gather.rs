//! Gathers onto one rank: for data that one rank alone needs whole (a picture's pixels, the
//! marker records of an HDF5 file), so that no other rank holds it.
//!
//! ```text
//!   gather_to(root):   rank r's part ──▶ root: parts in rank order; elsewhere: nothing
//! ```
//!
//! Byte counts ([`crate::CommTimes::bytes_sent`]): a part counts once, on the rank that sends
//! it (the root's own part stays where it is); the element counts exchanged first are not
//! payload and are not counted, as in the all-gathers of [`Comm`].

use crate::comm::{displacements, CommKind};
use crate::Comm;
use mpi::datatype::PartitionMut;
use mpi::traits::*;
use mpi::Count;

impl Comm {
    /// Every rank's `local` concatenated in rank order, on `root`; empty on the other ranks.
    pub fn gather_f64_to(&self, root: usize, local: &[f64]) -> Vec<f64> {
        self.gather_to(root, local)
    }

    /// [`Comm::gather_f64_to`] of integers (ids).
    pub fn gather_u64_to(&self, root: usize, local: &[u64]) -> Vec<u64> {
        self.gather_to(root, local)
    }

    /// [`Comm::gather_f64_to`] of bytes.
    pub fn gather_bytes_to(&self, root: usize, local: &[u8]) -> Vec<u8> {
        self.gather_to(root, local)
    }

    fn gather_to<T: Equivalence + Copy + Default>(&self, root: usize, local: &[T]) -> Vec<T> {
        if self.size() == 1 {
            return local.to_vec();
        }
        let proc = self.raw().process_at_rank(root as i32);
        let n = local.len() as Count;
        let sent = if self.rank() == root {
            0
        } else {
            std::mem::size_of_val(local)
        };
        self.timed(CommKind::Collective, sent, || {
            if self.rank() == root {
                let mut counts = vec![0 as Count; self.size()];
                proc.gather_into_root(&n, &mut counts[..]);
                let d = displacements(&counts);
                let total = counts.iter().sum::<Count>() as usize;
                let mut buf = vec![T::default(); total];
                {
                    let mut part = PartitionMut::new(&mut buf[..], &counts[..], &d[..]);
                    proc.gather_varcount_into_root(local, &mut part);
                }
                buf
            } else {
                proc.gather_into(&n);
                proc.gather_varcount_into(local);
                Vec::new()
            }
        })
    }
}

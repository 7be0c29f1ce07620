//! Gathers onto one rank and scatters from it: for data that one rank alone needs whole (a
//! picture's pixels, the marker records of an HDF5 file, a problem agglomerated onto one
//! rank), so that no other rank holds it.
//!
//! ```text
//!   gather_to(root):     rank r's part ──▶ root: parts in rank order; elsewhere: nothing
//!   scatter_from(root):  root's block r ──▶ rank r (blocks consecutive, any lengths)
//! ```
//!
//! Byte counts ([`crate::CommTimes::bytes_sent`]): a part counts once, on the rank that sends
//! it (the root's own part stays where it is); the element counts exchanged first are not
//! payload and are not counted, as in the all-gathers of [`Comm`].

use crate::comm::{displacements, CommKind};
use crate::Comm;
use mpi::datatype::{Partition, PartitionMut};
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

    /// Rank `root`'s `blocks` handed out: rank r receives the `counts[r]` values that follow
    /// the first `counts[0] + … + counts[r - 1]` (blocks may overlap in what they hold, not in
    /// storage). `blocks` and `counts` (one per rank, summing to `blocks.len()`) are read on
    /// `root` only; the other ranks pass empty slices. The adjoint of
    /// [`Comm::gather_f64_to`].
    pub fn scatter_f64_from(&self, root: usize, blocks: &[f64], counts: &[usize]) -> Vec<f64> {
        if self.rank() == root {
            assert_eq!(counts.len(), self.size(), "scatter: one count per rank");
            assert_eq!(
                blocks.len(),
                counts.iter().sum::<usize>(),
                "scatter: blocks length"
            );
        }
        if self.size() == 1 {
            return blocks.to_vec();
        }
        let proc = self.raw().process_at_rank(root as i32);
        let sent = if self.rank() == root {
            let others: usize = counts
                .iter()
                .enumerate()
                .filter(|&(r, _)| r != root)
                .map(|(_, &n)| n)
                .sum();
            8 * others
        } else {
            0
        };
        self.timed(CommKind::Collective, sent, || {
            let mut n: Count = 0;
            if self.rank() == root {
                let c: Vec<Count> = counts.iter().map(|&k| k as Count).collect();
                proc.scatter_into_root(&c[..], &mut n);
                let d = displacements(&c);
                let mut buf = vec![0.0; n as usize];
                let part = Partition::new(blocks, &c[..], &d[..]);
                proc.scatter_varcount_into_root(&part, &mut buf[..]);
                buf
            } else {
                proc.scatter_into(&mut n);
                let mut buf = vec![0.0; n as usize];
                proc.scatter_varcount_into(&mut buf[..]);
                buf
            }
        })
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

//! Exchanges that talk to owners, not to everyone: per-bin sums formed on the bin's owner and
//! sparse ghost exchanges of item values.
//!
//! Items (boundary markers, control points, ...) live on the rank whose slab holds them; a
//! bin (a particle, say) has one owner rank that every rank can name. [`Comm::owner_sums`]
//! sends each item's values to its bin's owner, which adds them in key order:
//!
//! ```text
//!   rank a: items of bins {3, 7}  ──▶ owner(3) = b, owner(7) = a
//!   rank b: items of bins {3}     ──▶ b adds bin 3's items sorted by key, a adds bin 7's
//!   then every rank receives the owners' sums (k values per bin)
//! ```
//!
//! The sum of a bin is formed by one rank in a fixed order (the keys are global, e.g. marker
//! ids), so it is bitwise the same for any rank count, and the same as adding all items in
//! key order on one rank. What moves is the items whose owner is another rank (those of
//! bodies cut by a slab edge) plus `k` values per bin, never every item to every rank.
//!
//! The personalised exchanges first swap one count per rank pair (`8 (P − 1)` bytes).

use crate::Comm;

impl Comm {
    /// How many values each rank will send to this one, given how many this one sends to
    /// each (`send_counts[r]` for rank r). Collective: `8 (P − 1)` bytes.
    pub fn exchange_counts(&self, send_counts: &[usize]) -> Vec<usize> {
        assert_eq!(send_counts.len(), self.size(), "one send count per rank");
        let send: Vec<u64> = send_counts.iter().map(|&n| n as u64).collect();
        let ones = vec![1; self.size()];
        self.all_to_all(&send, &ones, &ones)
            .into_iter()
            .map(|n| n as usize)
            .collect()
    }

    /// Sends each item (an id and `k` values) to the rank `dest[i]`; returns the items this
    /// rank received, in rank order (ids, values). Collective; only the items that change
    /// rank travel (`8 + 8k` bytes each).
    pub fn send_to(
        &self,
        ids: &[u64],
        values: &[f64],
        k: usize,
        dest: &[usize],
    ) -> (Vec<u64>, Vec<f64>) {
        assert_eq!(ids.len(), dest.len(), "one destination per item");
        assert_eq!(values.len(), ids.len() * k, "k values per item");
        let mut order: Vec<usize> = (0..ids.len()).collect();
        order.sort_by_key(|&i| dest[i]);
        let mut counts = vec![0usize; self.size()];
        for &d in dest {
            counts[d] += 1;
        }
        let sorted_ids: Vec<u64> = order.iter().map(|&i| ids[i]).collect();
        let vals: Vec<f64> = order
            .iter()
            .flat_map(|&i| values[i * k..(i + 1) * k].iter().copied())
            .collect();
        let recv_counts = self.exchange_counts(&counts);
        let scaled = |c: &[usize]| c.iter().map(|n| n * k).collect::<Vec<_>>();
        let ids = self.all_to_all(&sorted_ids, &counts, &recv_counts);
        let vals = self.all_to_all(&vals, &scaled(&counts), &scaled(&recv_counts));
        (ids, vals)
    }

    /// Per-bin sums of per-item values, replicated on every rank, each bin summed on its
    /// owner `owners[bin]` in `key` order (keys unique within a bin): bitwise independent of
    /// the rank count and of where the items live, and equal to adding each bin's items in
    /// key order on one rank. Items carry `k` values each.
    ///
    /// Communication: the items of bins owned elsewhere go to their owners (`8 + 8(k + 1)`
    /// bytes each), then each owner's sums to every rank (`8k` bytes per owned bin and rank).
    pub fn owner_sums(
        &self,
        keys: &[u64],
        bins: &[usize],
        values: &[f64],
        k: usize,
        owners: &[usize],
    ) -> Vec<f64> {
        assert_eq!(keys.len(), bins.len(), "one bin per key");
        assert_eq!(values.len(), keys.len() * k, "k values per key");
        // The bin travels as the first value (bins are far below 2^53).
        let with_bin: Vec<f64> = (0..keys.len())
            .flat_map(|i| {
                std::iter::once(bins[i] as f64).chain(values[i * k..(i + 1) * k].iter().copied())
            })
            .collect();
        let dest: Vec<usize> = bins.iter().map(|&b| owners[b]).collect();
        let (ids, vals) = self.send_to(keys, &with_bin, k + 1, &dest);
        // Sum the owned bins in key order.
        let mut order: Vec<usize> = (0..ids.len()).collect();
        order.sort_by_key(|&i| (vals[i * (k + 1)].to_bits(), ids[i]));
        let mut sums = vec![0.0; owners.len() * k];
        for i in order {
            let item = &vals[i * (k + 1)..(i + 1) * (k + 1)];
            let b = item[0] as usize;
            for c in 0..k {
                sums[b * k + c] += item[c + 1];
            }
        }
        // Every owner's sums to every rank, in rank then bin order.
        let mine: Vec<f64> = (0..owners.len())
            .filter(|&b| owners[b] == self.rank())
            .flat_map(|b| sums[b * k..(b + 1) * k].to_vec())
            .collect();
        let all = self.all_gather_f64(&mine);
        let mut at = 0;
        let mut out = vec![0.0; owners.len() * k];
        for r in 0..self.size() {
            for b in (0..owners.len()).filter(|&b| owners[b] == r) {
                out[b * k..(b + 1) * k].copy_from_slice(&all[at..at + k]);
                at += k;
            }
        }
        out
    }
}

/// How to fill this rank's ghost copies of items owned by other ranks (PETSc's scatter,
/// for items with global ids): built once from the ids this rank needs and their owners,
/// then [`GhostPlan::fill`] moves only those values, owner to reader.
#[derive(Debug, Clone, Default)]
pub struct GhostPlan {
    /// Values this rank sends to each rank, and receives from each.
    send_counts: Vec<usize>,
    recv_counts: Vec<usize>,
    /// Indices into this rank's owned values, in the order the readers asked for them.
    send_items: Vec<usize>,
    /// Position in the caller's `needed` list of each received value.
    recv_slots: Vec<usize>,
}

impl GhostPlan {
    /// `needed`: `(id, owner)` of each ghost item this rank reads (owner ≠ this rank);
    /// `owned_index(id)`: where an id this rank owns sits in its owned values (`None` if it
    /// does not own it). Collective. Fails, on every rank, if a rank was asked for an id it
    /// does not own.
    pub fn new(
        comm: &Comm,
        needed: &[(u64, usize)],
        owned_index: impl Fn(u64) -> Option<usize>,
    ) -> Result<Self, u64> {
        let p = comm.size();
        let mut order: Vec<usize> = (0..needed.len()).collect();
        order.sort_by_key(|&i| needed[i].1);
        let mut recv_counts = vec![0usize; p];
        for &(_, owner) in needed {
            recv_counts[owner] += 1;
        }
        let ids: Vec<u64> = order.iter().map(|&i| needed[i].0).collect();
        let send_counts = comm.exchange_counts(&recv_counts);
        let asked = comm.all_to_all(&ids, &recv_counts, &send_counts);
        let send_items: Result<Vec<usize>, u64> =
            asked.iter().map(|&id| owned_index(id).ok_or(id)).collect();
        let missing = send_items.as_ref().err().copied().unwrap_or(u64::MAX);
        let first = comm.min_u64(missing);
        if first != u64::MAX {
            return Err(first);
        }
        Ok(Self {
            send_counts,
            recv_counts,
            send_items: send_items.unwrap_or_default(),
            recv_slots: order,
        })
    }

    /// The ghost values, in the order of the `needed` list the plan was built from, given
    /// this rank's owned values. Collective; sends only what other ranks read.
    pub fn fill(&self, comm: &Comm, owned: &[f64]) -> Vec<f64> {
        let send: Vec<f64> = self.send_items.iter().map(|&i| owned[i]).collect();
        let recv = comm.all_to_all(&send, &self.send_counts, &self.recv_counts);
        let mut out = vec![0.0; recv.len()];
        for (&slot, v) in self.recv_slots.iter().zip(recv) {
            out[slot] = v;
        }
        out
    }

    /// Number of ghost values this rank receives.
    pub fn len(&self) -> usize {
        self.recv_slots.len()
    }

    pub fn is_empty(&self) -> bool {
        self.recv_slots.is_empty()
    }
}

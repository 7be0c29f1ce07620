//! The multiblob coupling's warm start, `(λ, Y)` times the force scale, kept where the next
//! solve needs it: each body's marker forces on the body's owner, the rigid values of every
//! body on every rank (a few numbers per body).
//!
//! Markers are regenerated at every solve, so what has to move when bodies move is only this
//! state. A body whose centre crossed into another slab since the last solve changes owner; its
//! old owner sends the new one its λ. Both know it from the replicated old and new owners, so
//! the handover works for any displacement (no neighbour limit) and needs no count exchange.

use crate::solvers::rigid::distributed::MarkerLayout;
use decomposition::Comm;

/// See the module documentation.
#[derive(Debug, Clone, Default)]
pub(super) enum BlobWarm {
    #[default]
    Cold,
    /// Restored from a checkpoint: every marker's λ (2 each, by global id) and every body's
    /// Y, on every rank.
    Global { lambda: Vec<f64>, bodies: Vec<f64> },
    /// After a solve: λ of the bodies this rank owned (body index, its markers' λ), the
    /// marker count and owner of every body, every body's Y.
    Owned {
        lambda: Vec<(usize, Vec<f64>)>,
        counts: Vec<usize>,
        owners: Vec<usize>,
        bodies: Vec<f64>,
    },
}

/// A warm start as a checkpoint saves it.
#[derive(Debug, Clone, PartialEq)]
pub struct SavedWarmStart {
    /// Number of markers; λ has 2 values per marker.
    pub markers: usize,
    /// `(first marker id, λ of consecutive markers)` held by this rank, ascending, disjoint
    /// across ranks and covering every marker once.
    pub runs: Vec<(usize, Vec<f64>)>,
    /// `(U, Ω)` of every body, 3 each (the same on every rank).
    pub bodies: Vec<f64>,
}

impl SavedWarmStart {
    /// Every marker's λ, from runs that cover them all (one rank's saved state, or all
    /// ranks' runs put together).
    pub fn lambda(&self) -> Vec<f64> {
        let mut out = vec![0.0; 2 * self.markers];
        for (first, v) in &self.runs {
            out[2 * first..2 * first + v.len()].copy_from_slice(v);
        }
        out
    }
}

impl SavedWarmStart {
    /// From a warm start every rank holds whole (`lambda`: 2 per marker, by global id): each
    /// rank saves its block `[r n / p, (r + 1) n / p)` of the `n` markers, so the runs cover
    /// every marker once.
    pub(super) fn replicated(comm: &Comm, lambda: &[f64], bodies: &[f64]) -> Self {
        let markers = lambda.len() / 2;
        let (r, p) = (comm.rank(), comm.size());
        let (lo, hi) = (r * markers / p, (r + 1) * markers / p);
        let runs = if hi > lo {
            vec![(lo, lambda[2 * lo..2 * hi].to_vec())]
        } else {
            Vec::new()
        };
        Self {
            markers,
            runs,
            bodies: bodies.to_vec(),
        }
    }
}

impl BlobWarm {
    /// λ (times the force scale) of the bodies this rank owns in `now`, in owner order, and
    /// every body's Y; `None` for a cold start. Collective.
    /// `layout`, `counts` (markers of every body) and `owners` (every body's owner): the
    /// solve about to start.
    pub fn take(
        &mut self,
        comm: &Comm,
        layout: &MarkerLayout,
        counts: &[usize],
        owners: &[usize],
    ) -> Option<(Vec<f64>, Vec<f64>)> {
        let nb = counts.len();
        let owned: Vec<(usize, usize, usize)> = layout.owned_bodies().collect();
        match std::mem::take(self) {
            BlobWarm::Cold => None,
            BlobWarm::Global { lambda, bodies } => {
                let total: usize = counts.iter().sum();
                if lambda.len() != 2 * total || bodies.len() != 3 * nb {
                    return None;
                }
                let mut out = Vec::with_capacity(2 * layout.owner_markers());
                for (_, first, n) in owned {
                    out.extend_from_slice(&lambda[2 * first..2 * (first + n)]);
                }
                Some((out, bodies))
            }
            BlobWarm::Owned {
                lambda,
                counts: old_counts,
                owners: old_owners,
                bodies,
            } => {
                if old_counts != counts {
                    return None;
                }
                Some((handover(comm, lambda, counts, &old_owners, owners), bodies))
            }
        }
    }

    /// The state after a solve: `lambda` this rank's part (2 per marker it holds, scaled),
    /// `y` every body's values (scaled), `fs` the force scale. Collective (the holders send
    /// each body's λ to its owner).
    pub fn owned(
        comm: &Comm,
        layout: &MarkerLayout,
        lambda: &[f64],
        y: &[f64],
        fs: f64,
        counts: Vec<usize>,
        owners: Vec<usize>,
    ) -> Self {
        let owner_lambda = layout.gather(comm, lambda, 2);
        let mut at = 0;
        let lambda = layout
            .owned_bodies()
            .map(|(k, _, n)| {
                let v = owner_lambda[at..at + 2 * n]
                    .iter()
                    .map(|v| v * fs)
                    .collect();
                at += 2 * n;
                (k, v)
            })
            .collect();
        BlobWarm::Owned {
            lambda,
            counts,
            owners,
            bodies: y.iter().map(|v| v * fs).collect(),
        }
    }

    /// The state as a checkpoint saves it (`None` before the first solve).
    pub fn saved(&self, comm: &Comm) -> Option<SavedWarmStart> {
        match self {
            BlobWarm::Cold => None,
            BlobWarm::Global { lambda, bodies } => {
                Some(SavedWarmStart::replicated(comm, lambda, bodies))
            }
            BlobWarm::Owned {
                lambda,
                counts,
                bodies,
                ..
            } => {
                let mut offsets = Vec::with_capacity(counts.len());
                let mut at = 0;
                for n in counts {
                    offsets.push(at);
                    at += n;
                }
                Some(SavedWarmStart {
                    markers: at,
                    runs: lambda
                        .iter()
                        .map(|(k, v)| (offsets[*k], v.clone()))
                        .collect(),
                    bodies: bodies.clone(),
                })
            }
        }
    }
}

/// Moves each body's λ from its old owner to its new one; returns this rank's new bodies' λ
/// in body order (2 per marker, `counts` markers per body).
fn handover(
    comm: &Comm,
    held: Vec<(usize, Vec<f64>)>,
    counts: &[usize],
    old: &[usize],
    new: &[usize],
) -> Vec<f64> {
    let me = comm.rank();
    let p = comm.size();
    let mut kept: Vec<Option<Vec<f64>>> = vec![None; counts.len()];
    for (k, v) in held {
        kept[k] = Some(v);
    }
    let mut send = Vec::new();
    let mut send_counts = vec![0; p];
    for (dest, count) in send_counts.iter_mut().enumerate() {
        if dest == me {
            continue;
        }
        for k in (0..counts.len()).filter(|&k| old[k] == me && new[k] == dest) {
            let v = kept[k].as_ref().expect("the old owner holds the body's λ");
            send.extend_from_slice(v);
            *count += v.len();
        }
    }
    let mut recv_counts = vec![0; p];
    for k in (0..counts.len()).filter(|&k| new[k] == me && old[k] != me) {
        recv_counts[old[k]] += 2 * counts[k];
    }
    let recv = comm.all_to_all_f64(&send, &send_counts, &recv_counts);
    // Received blocks come by source rank, then body; place them by body.
    let mut at = 0;
    for src in 0..p {
        for k in (0..counts.len()).filter(|&k| new[k] == me && old[k] == src && src != me) {
            let n = 2 * counts[k];
            kept[k] = Some(recv[at..at + n].to_vec());
            at += n;
        }
    }
    (0..counts.len())
        .filter(|&k| new[k] == me)
        .flat_map(|k| kept[k].take().expect("the new owner has the body's λ"))
        .collect()
}

//! The communicator and the reductions physics is allowed to use.
//!
//! Deterministic sums: a floating-point sum depends on the order of its terms, so a sum over
//! ranks of per-rank partial sums changes with the rank count. [`Comm::ordered_sum`] instead
//! gathers *parts* that the caller forms independently of the decomposition (one per grid
//! column, one per marker, ...) and adds them on every rank in global order. Slabs are
//! contiguous and rank-ordered, so concatenating in rank order is the global order, and the
//! result is bitwise identical for any number of ranks (and identical on all ranks).

use crate::exact::{ExactSum, WORDS};
use crate::DecompositionError;
use mpi::collective::SystemOperation;
use mpi::datatype::PartitionMut;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use mpi::Count;
use std::cell::Cell;
use std::time::Instant;

/// Wall-clock seconds spent inside this rank's communication calls, by kind, since the start
/// (or the last [`Comm::reset_times`]). Each call's time includes waiting for the other ranks
/// to arrive (load imbalance shows up here), so on one rank it measures only the calls' own
/// copies. The timer reads the clock twice per call and never changes what is communicated.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CommTimes {
    /// Halo exchanges ([`crate::Field::fill_halo`], [`crate::Field::accumulate_halo`]).
    pub halo: f64,
    /// Personalised exchanges (transposes, point migration).
    pub all_to_all: f64,
    /// Reductions, gathers and broadcasts (max, min, sums, ordered and keyed sums).
    pub collective: f64,
    /// Number of timed calls.
    pub calls: u64,
    /// Payload bytes this rank handed to MPI for other ranks: a message's length once per
    /// destination (an all-gather's local part counts once per other rank, a reduction's
    /// vector once). Transport overheads are not counted; on one rank it stays zero.
    pub bytes_sent: u64,
}

impl CommTimes {
    pub fn total(&self) -> f64 {
        self.halo + self.all_to_all + self.collective
    }

    /// `self − earlier`, the times of an interval.
    pub fn since(&self, earlier: &CommTimes) -> CommTimes {
        CommTimes {
            halo: self.halo - earlier.halo,
            all_to_all: self.all_to_all - earlier.all_to_all,
            collective: self.collective - earlier.collective,
            calls: self.calls - earlier.calls,
            bytes_sent: self.bytes_sent - earlier.bytes_sent,
        }
    }
}

/// Which accumulator a timed call adds to.
#[derive(Debug, Clone, Copy)]
pub(crate) enum CommKind {
    Halo,
    AllToAll,
    Collective,
}

/// Open MPI's parameter that selects the MPI-IO module.
const OMPI_IO_VARIABLE: &str = "OMPI_MCA_io";

/// Variables that a launcher sets in each process it starts: Open MPI's `mpirun`, PMIx,
/// PMI-1/2 (MPICH's Hydra, Intel MPI) and SLURM (`srun`, and a batch script itself). A process
/// with none of them is an MPI singleton.
const LAUNCHER_VARIABLES: [&str; 6] = [
    "OMPI_COMM_WORLD_SIZE",
    "PMIX_RANK",
    "PMI_RANK",
    "PMI_SIZE",
    "SLURM_PROCID",
    "SLURM_STEP_ID",
];

/// Open MPI parameters for a singleton, which talks to no other process: no `orted` daemon
/// (it serves only dynamic process creation, which depsim never uses), and the `ob1`
/// point-to-point layer instead of probing UCX's network transports.
const SINGLETON_SETTINGS: [(&str, &str); 2] = [
    ("OMPI_MCA_ess_singleton_isolated", "1"),
    ("OMPI_MCA_pml", "ob1"),
];

/// Whether no launcher started this process (`var` reads the environment).
fn is_singleton(var: impl Fn(&str) -> Option<std::ffi::OsString>) -> bool {
    LAUNCHER_VARIABLES.iter().all(|v| var(v).is_none())
}

/// Owns MPI for the lifetime of the program; drop it last (it finalises MPI).
pub struct Environment {
    _universe: mpi::environment::Universe,
    comm: Comm,
}

impl Environment {
    /// Initialises MPI (also when started without `mpirun`: a singleton run on one rank).
    ///
    /// Open MPI's default MPI-IO module (OMPIO) guards every file it opens with a POSIX named
    /// semaphore `/dev/shm/sem.OMPIO_<file name>` (its `sharedfp/sm` component). A process
    /// killed while holding it leaves it taken for good, and every later open of a file of that
    /// name on the node, by any job, blocks forever: a run killed while creating a snapshot
    /// could not be restarted. ROMIO opens files without such state, so OMPIO is left out here
    /// unless the user chose an I/O module (`OMPI_MCA_io`, `mpirun --mca io ...`). Other MPI
    /// libraries ignore the variable.
    ///
    /// A singleton (no launcher variable set) also skips what only a launched job needs: the
    /// `orted` daemon Open MPI starts for a singleton, and the UCX transport probe. That cuts
    /// MPI start-up from 0.34 s to 0.05 s here (docs/performance.md, "Start-up"); a user's own
    /// setting of either parameter is kept, and a launched job is left as it is.
    pub fn init() -> Result<Self, DecompositionError> {
        let mut settings = vec![(OMPI_IO_VARIABLE, "^ompio")];
        if is_singleton(|v| std::env::var_os(v)) {
            settings.extend(SINGLETON_SETTINGS);
        }
        for (variable, value) in settings {
            if std::env::var_os(variable).is_none() {
                // Before MPI_Init, where Open MPI reads its parameters, and before any thread.
                std::env::set_var(variable, value);
            }
        }
        let universe = mpi::initialize().ok_or(DecompositionError::MpiInit)?;
        let comm = Comm::new(universe.world());
        Ok(Self {
            _universe: universe,
            comm,
        })
    }

    pub fn comm(&self) -> &Comm {
        &self.comm
    }
}

/// A communicator with the reductions and gathers of the decomposition layer.
pub struct Comm {
    world: SimpleCommunicator,
    rank: usize,
    size: usize,
    times: Cell<CommTimes>,
}

impl Comm {
    fn new(world: SimpleCommunicator) -> Self {
        let rank = world.rank() as usize;
        let size = world.size() as usize;
        Self {
            world,
            rank,
            size,
            times: Cell::new(CommTimes::default()),
        }
    }

    /// Runs `f`, adding its wall time to the `kind` accumulator and `bytes` (what this rank
    /// sends to other ranks in the call) to the byte count.
    pub(crate) fn timed<T>(&self, kind: CommKind, bytes: usize, f: impl FnOnce() -> T) -> T {
        let t0 = Instant::now();
        let out = f();
        let dt = t0.elapsed().as_secs_f64();
        let mut t = self.times.get();
        match kind {
            CommKind::Halo => t.halo += dt,
            CommKind::AllToAll => t.all_to_all += dt,
            CommKind::Collective => t.collective += dt,
        }
        t.calls += 1;
        if self.size > 1 {
            t.bytes_sent += bytes as u64;
        }
        self.times.set(t);
        out
    }

    /// This rank's accumulated communication times.
    pub fn times(&self) -> CommTimes {
        self.times.get()
    }

    /// Zeroes the accumulated communication times.
    pub fn reset_times(&self) {
        self.times.set(CommTimes::default());
    }

    pub fn rank(&self) -> usize {
        self.rank
    }

    pub fn size(&self) -> usize {
        self.size
    }

    /// How many ranks of this communicator share this rank's node (its shared-memory
    /// domain, `MPI_Comm_split_type(MPI_COMM_TYPE_SHARED)`), whatever launched them.
    /// Collective.
    pub fn ranks_on_node(&self) -> usize {
        self.world.split_shared(self.rank as i32).size() as usize
    }

    /// Rank 0, the one that speaks in logs.
    pub fn is_root(&self) -> bool {
        self.rank == 0
    }

    pub fn barrier(&self) {
        self.world.barrier();
    }

    /// The MPI communicator, for the halo and point exchanges of this crate.
    pub(crate) fn raw(&self) -> &SimpleCommunicator {
        &self.world
    }

    /// The C handle of the communicator, for a library that does collective parallel I/O
    /// itself (parallel HDF5's MPI-IO driver, `H5Pset_fapl_mpio`). Its type is the MPI
    /// binding's; callers pass it on without naming it.
    pub fn io_handle(&self) -> mpi::ffi::MPI_Comm {
        self.world.as_raw()
    }

    /// Global maximum (exact: max does not depend on order).
    pub fn max(&self, x: f64) -> f64 {
        let mut out = 0.0;
        self.timed(CommKind::Collective, 8, || {
            self.world
                .all_reduce_into(&x, &mut out, SystemOperation::max())
        });
        out
    }

    /// Global minimum (exact).
    pub fn min(&self, x: f64) -> f64 {
        let mut out = 0.0;
        self.timed(CommKind::Collective, 8, || {
            self.world
                .all_reduce_into(&x, &mut out, SystemOperation::min())
        });
        out
    }

    /// Global integer minimum (exact).
    pub fn min_u64(&self, x: u64) -> u64 {
        let mut out = 0u64;
        self.timed(CommKind::Collective, 8, || {
            self.world
                .all_reduce_into(&x, &mut out, SystemOperation::min())
        });
        out
    }

    /// Global integer sum (exact).
    pub fn sum_u64(&self, x: u64) -> u64 {
        let mut out = 0u64;
        self.timed(CommKind::Collective, 8, || {
            self.world
                .all_reduce_into(&x, &mut out, SystemOperation::sum())
        });
        out
    }

    /// True on every rank if `flag` is true on any rank.
    pub fn any(&self, flag: bool) -> bool {
        self.sum_u64(u64::from(flag)) > 0
    }

    /// One outcome of a step that may fail on some ranks only (a file rank 0 writes, a check
    /// of local data): `local` where it failed or where no rank failed, `Err(elsewhere())` on
    /// the ranks that succeeded while another failed. Collective: after it, either every
    /// rank goes on or none does, so no rank waits in a collective call another has left.
    pub fn agree<T, E>(&self, local: Result<T, E>, elsewhere: impl FnOnce() -> E) -> Result<T, E> {
        let failed = self.any(local.is_err());
        match local {
            Ok(_) if failed => Err(elsewhere()),
            other => other,
        }
    }

    /// [`Comm::agree`] with the reason: where no rank failed, `local`; otherwise `Err` on
    /// every rank, with this rank's own message where it failed and `"rank r: …"`, the
    /// message of the lowest failing rank r, where it did not. So rank 0 can report a fault
    /// that only another rank saw (a corrupt slab of a file, say).
    pub fn agree_reason<T>(&self, local: Result<T, String>) -> Result<T, String> {
        let mine = if local.is_err() {
            self.rank as u64
        } else {
            u64::MAX
        };
        let mut first = 0u64;
        self.timed(CommKind::Collective, 8, || {
            self.world
                .all_reduce_into(&mine, &mut first, SystemOperation::min())
        });
        if first == u64::MAX {
            return local;
        }
        let text = match &local {
            Err(e) if first == self.rank as u64 => e.as_bytes().to_vec(),
            _ => Vec::new(),
        };
        let text = self.broadcast_bytes(first as usize, &text);
        match local {
            Err(e) => Err(e),
            Ok(_) => Err(format!("rank {first}: {}", String::from_utf8_lossy(&text))),
        }
    }

    /// Element-wise sums modulo 2⁶⁴ of every rank's `local` (all of the same length), on
    /// every rank: exact and independent of the order, so of the rank count (unsigned
    /// integer addition wraps in MPI's C arithmetic). For checksums that compose over index
    /// ranges.
    pub fn wrapping_sums(&self, local: &[u64]) -> Vec<u64> {
        let mut out = vec![0u64; local.len()];
        if self.size == 1 || local.is_empty() {
            out.copy_from_slice(local);
            return out;
        }
        self.timed(CommKind::Collective, 8 * local.len(), || {
            self.world
                .all_reduce_into(local, &mut out[..], SystemOperation::sum())
        });
        out
    }

    /// Concatenation of every rank's `local` in rank order, on every rank.
    pub fn all_gather_f64(&self, local: &[f64]) -> Vec<f64> {
        self.all_gather(local)
    }

    /// Personalised exchange: `send` holds consecutive blocks for ranks 0, 1, …
    /// (`send_counts[r]` values for rank r); returns the blocks received from ranks 0, 1, …
    /// (`recv_counts[r]` values from rank r) concatenated in rank order. The counts must
    /// match pairwise across ranks (what rank a sends to b is what b expects from a); the
    /// redistributions of a transpose know them from the partitions on both sides.
    pub fn all_to_all_f64(
        &self,
        send: &[f64],
        send_counts: &[usize],
        recv_counts: &[usize],
    ) -> Vec<f64> {
        self.all_to_all(send, send_counts, recv_counts)
    }

    /// [`Comm::all_to_all_f64`] into a reused buffer (resized to the received length).
    pub fn all_to_all_f64_into(
        &self,
        send: &[f64],
        send_counts: &[usize],
        recv_counts: &[usize],
        recv: &mut Vec<f64>,
    ) {
        self.all_to_all_into(send, send_counts, recv_counts, recv)
    }

    /// [`Comm::all_to_all_f64_into`] that may take the send buffer: afterwards `recv` holds
    /// the received blocks and `send` a buffer of unspecified length and contents. On one
    /// rank what is received is what is sent, so the two buffers are swapped instead of
    /// copied; for callers that refill `send` before its next use (the transposes of a
    /// solve), the code path is the same on any number of ranks.
    pub fn all_to_all_f64_swap(
        &self,
        send: &mut Vec<f64>,
        send_counts: &[usize],
        recv_counts: &[usize],
        recv: &mut Vec<f64>,
    ) {
        if self.size == 1 {
            assert!(
                send_counts.len() == 1 && recv_counts.len() == 1,
                "all_to_all: one count per rank"
            );
            assert!(
                send.len() == send_counts[0] && recv_counts[0] == send_counts[0],
                "all_to_all: send length"
            );
            std::mem::swap(send, recv);
            return;
        }
        self.all_to_all_into(send, send_counts, recv_counts, recv)
    }

    /// [`Comm::all_to_all_f64`] for any MPI element type (ids, counts, ...).
    pub fn all_to_all<T: Equivalence + Copy + Default>(
        &self,
        send: &[T],
        send_counts: &[usize],
        recv_counts: &[usize],
    ) -> Vec<T> {
        let mut recv = Vec::new();
        self.all_to_all_into(send, send_counts, recv_counts, &mut recv);
        recv
    }

    fn all_to_all_into<T: Equivalence + Copy + Default>(
        &self,
        send: &[T],
        send_counts: &[usize],
        recv_counts: &[usize],
        recv: &mut Vec<T>,
    ) {
        assert_eq!(
            send_counts.len(),
            self.size,
            "all_to_all: one send count per rank"
        );
        assert_eq!(
            recv_counts.len(),
            self.size,
            "all_to_all: one receive count per rank"
        );
        assert_eq!(
            send.len(),
            send_counts.iter().sum::<usize>(),
            "all_to_all: send length"
        );
        let total: usize = recv_counts.iter().sum();
        recv.resize(total, T::default());
        if self.size == 1 {
            recv.copy_from_slice(send);
            return;
        }
        let sc: Vec<Count> = send_counts.iter().map(|&n| n as Count).collect();
        let rc: Vec<Count> = recv_counts.iter().map(|&n| n as Count).collect();
        let (sd, rd) = (displacements(&sc), displacements(&rc));
        let sp = mpi::datatype::Partition::new(send, &sc[..], &sd[..]);
        let mut rp = PartitionMut::new(&mut recv[..], &rc[..], &rd[..]);
        let sent: usize = send_counts
            .iter()
            .enumerate()
            .filter(|&(r, _)| r != self.rank)
            .map(|(_, &n)| std::mem::size_of::<T>() * n)
            .sum();
        self.timed(CommKind::AllToAll, sent, || {
            self.world.all_to_all_varcount_into(&sp, &mut rp)
        });
    }

    /// Concatenation of every rank's `local` in rank order, on every rank.
    pub fn all_gather_u64(&self, local: &[u64]) -> Vec<u64> {
        self.all_gather(local)
    }

    fn all_gather<T: Equivalence + Copy + Default>(&self, local: &[T]) -> Vec<T> {
        if self.size == 1 {
            return local.to_vec();
        }
        let sent = std::mem::size_of_val(local) * (self.size - 1);
        self.timed(CommKind::Collective, sent, || self.gather_varcount(local))
    }

    fn gather_varcount<T: Equivalence + Copy + Default>(&self, local: &[T]) -> Vec<T> {
        let n = local.len() as Count;
        let mut counts = vec![0 as Count; self.size];
        self.world.all_gather_into(&n, &mut counts[..]);
        let displs = displacements(&counts);
        let total = counts.iter().sum::<Count>() as usize;
        let mut buf = vec![T::default(); total];
        {
            let mut part = PartitionMut::new(&mut buf[..], &counts[..], &displs[..]);
            self.world.all_gather_varcount_into(local, &mut part);
        }
        buf
    }

    /// Sum of all ranks' `parts`, added in global (rank, then local) order on every rank.
    ///
    /// Bitwise independent of the rank count provided the caller forms the parts
    /// independently of the decomposition (e.g. one partial sum per grid column).
    pub fn ordered_sum(&self, parts: &[f64]) -> f64 {
        self.ordered_sums(parts, 1)[0]
    }

    /// Component-wise [`Comm::ordered_sum`] of `k`-tuples stored flat in `parts`.
    pub fn ordered_sums(&self, parts: &[f64], k: usize) -> Vec<f64> {
        assert!(
            k > 0 && parts.len() % k == 0,
            "parts must hold whole {k}-tuples"
        );
        let all = self.all_gather_f64(parts);
        let mut sums = vec![0.0; k];
        for tuple in all.chunks_exact(k) {
            for (s, v) in sums.iter_mut().zip(tuple) {
                *s += v;
            }
        }
        sums
    }

    /// Exact sum of every rank's `values`, rounded once to the nearest double: bitwise the
    /// same for any rank count and any distribution of the terms over the ranks
    /// ([`ExactSum`]). Communication: one integer reduction of 71 words.
    pub fn exact_sum(&self, values: &[f64]) -> f64 {
        self.exact_sums(values, 1)[0]
    }

    /// Component-wise [`Comm::exact_sum`] of `k`-tuples stored flat in `values`.
    pub fn exact_sums(&self, values: &[f64], k: usize) -> Vec<f64> {
        assert!(
            k > 0 && values.len() % k == 0,
            "values must hold whole {k}-tuples"
        );
        let mut acc = vec![ExactSum::new(); k];
        for tuple in values.chunks_exact(k) {
            for (a, &v) in acc.iter_mut().zip(tuple) {
                a.add(v);
            }
        }
        self.reduce_exact(&mut acc);
        acc.iter().map(ExactSum::value).collect()
    }

    /// `Σ a_i b_i` over every rank's entries, exactly rounded: bitwise the same for any rank
    /// count and any distribution of the entries (a dot product of vectors distributed over
    /// the ranks). Communication: one integer reduction of 71 words.
    pub fn exact_dot(&self, a: &[f64], b: &[f64]) -> f64 {
        assert_eq!(a.len(), b.len(), "exact_dot: lengths differ");
        let mut acc = [ExactSum::new()];
        for (x, y) in a.iter().zip(b) {
            acc[0].add(x * y);
        }
        self.reduce_exact(&mut acc);
        acc[0].value()
    }

    /// Replaces each accumulator by the sum of that accumulator over all ranks (exact, one
    /// integer reduction of `71 · acc.len()` words).
    pub fn reduce_exact(&self, acc: &mut [ExactSum]) {
        if self.size == 1 || acc.is_empty() {
            return;
        }
        let words: Vec<i64> = acc.iter().flat_map(|a| a.to_words()).collect();
        let mut out = vec![0i64; words.len()];
        self.timed(CommKind::Collective, 8 * words.len(), || {
            self.world
                .all_reduce_into(&words[..], &mut out[..], SystemOperation::sum())
        });
        for (a, w) in acc.iter_mut().zip(out.chunks_exact(WORDS)) {
            *a = ExactSum::from_words(w);
        }
    }

    /// Rank `root`'s bytes on every rank.
    pub fn broadcast_bytes(&self, root: usize, bytes: &[u8]) -> Vec<u8> {
        if self.size == 1 {
            return bytes.to_vec();
        }
        let sent = if self.rank == root {
            bytes.len() * (self.size - 1)
        } else {
            0
        };
        self.timed(CommKind::Collective, sent, || {
            self.broadcast_varcount(root, bytes)
        })
    }

    fn broadcast_varcount(&self, root: usize, bytes: &[u8]) -> Vec<u8> {
        let proc = self.world.process_at_rank(root as i32);
        let mut n = bytes.len() as u64;
        proc.broadcast_into(&mut n);
        let mut buf = if self.rank == root {
            bytes.to_vec()
        } else {
            vec![0u8; n as usize]
        };
        // A zero-length broadcast is an MPI_ERR_ARG on some MPI builds (OpenMPI 4.1).
        if n > 0 {
            proc.broadcast_into(&mut buf[..]);
        }
        buf
    }
}

/// Offsets of consecutive blocks of `counts` elements (MPI's displacements).
pub(crate) fn displacements(counts: &[Count]) -> Vec<Count> {
    counts
        .iter()
        .scan(0, |acc, &n| {
            let d = *acc;
            *acc += n;
            Some(d)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::is_singleton;
    use std::ffi::OsString;

    #[test]
    fn a_process_is_a_singleton_only_without_any_launcher_variable() {
        let none = |_: &str| None;
        assert!(is_singleton(none));
        for launched in [
            "OMPI_COMM_WORLD_SIZE",
            "PMIX_RANK",
            "PMI_RANK",
            "SLURM_PROCID",
        ] {
            let var = |v: &str| (v == launched).then(|| OsString::from("0"));
            assert!(!is_singleton(var), "{launched}");
        }
        let unrelated = |v: &str| (v == "OMPI_MCA_pml").then(|| OsString::from("ucx"));
        assert!(is_singleton(unrelated));
    }
}

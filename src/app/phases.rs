//! Where a run's wall time goes, per output interval and in total: the electric solves
//! (IIM + Maxwell stress), the rigid-body velocity solves (Stokes + constraint), the outputs
//! (HDF5, PNG), and the rest (stepping, repulsion, checkpoints); and, overlapping those, the
//! time inside communication calls ([`decomposition::CommTimes`], waiting included).
//!
//! The numbers are rank 0's own clocks: on N ranks the other ranks' shares differ by their
//! load imbalance. Nothing here talks to other ranks, so timing never changes the results.

use crate::dynamics::electric_forces::SolveCost;
use decomposition::{Comm, CommTimes};
use std::fmt;
use std::time::Instant;

/// Cumulative counters at one moment.
#[derive(Debug, Clone, Copy)]
struct Mark {
    wall: Instant,
    electric: SolveCost,
    hydro: SolveCost,
    output: f64,
    comm: CommTimes,
}

/// The costs of one interval.
#[derive(Debug, Clone, Copy)]
pub struct PhaseCosts {
    pub wall: f64,
    pub electric: SolveCost,
    pub hydro: SolveCost,
    pub output: f64,
    pub comm: CommTimes,
}

impl PhaseCosts {
    /// Wall time not in the electric, hydro or output phases.
    pub fn rest(&self) -> f64 {
        self.wall - self.electric.seconds - self.hydro.seconds - self.output
    }
}

impl fmt::Display for PhaseCosts {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let pct = |x: f64| 100.0 * x / self.wall.max(1e-300);
        let (e, h) = (&self.electric, &self.hydro);
        write!(
            f,
            "{:.1} s wall: electric {:.1} s ({:.0}%, {} solves, {:.1} interface iterations each), \
             hydro {:.1} s ({:.0}%, {} solves, {:.1} constraint and {:.1} Stokes iterations each), \
             output {:.1} s ({:.0}%), rest {:.1} s ({:.0}%); communication {:.1} s ({:.0}%: halo {:.1}, \
             all-to-all {:.1}, collectives {:.1})",
            self.wall,
            e.seconds,
            pct(e.seconds),
            e.solves,
            e.mean_iterations(),
            h.seconds,
            pct(h.seconds),
            h.solves,
            h.mean_iterations(),
            h.inner_iterations as f64 / h.solves.max(1) as f64,
            self.output,
            pct(self.output),
            self.rest(),
            pct(self.rest()),
            self.comm.total(),
            pct(self.comm.total()),
            self.comm.halo,
            self.comm.all_to_all,
            self.comm.collective,
        )
    }
}

impl PhaseCosts {
    /// One short line: wall time and the shares of the three phases.
    pub fn brief(&self) -> String {
        let pct = |x: f64| 100.0 * x / self.wall.max(1e-300);
        format!(
            "{:.1} s wall: electric {:.0}%, hydro {:.0}%, output {:.0}%, communication {:.0}%",
            self.wall,
            pct(self.electric.seconds),
            pct(self.hydro.seconds),
            pct(self.output),
            pct(self.comm.total())
        )
    }
}

/// Phase clock of a run: [`PhaseClock::lap`] gives the costs since the previous lap,
/// [`PhaseClock::total`] since the start.
#[derive(Debug)]
pub struct PhaseClock {
    start: Mark,
    last: Mark,
    /// Seconds spent writing outputs so far (added by the caller).
    pub output: f64,
}

impl PhaseClock {
    pub fn new(comm: &Comm, electric: SolveCost, hydro: SolveCost) -> Self {
        let m = Mark {
            wall: Instant::now(),
            electric,
            hydro,
            output: 0.0,
            comm: comm.times(),
        };
        Self {
            start: m,
            last: m,
            output: 0.0,
        }
    }

    fn mark(&self, comm: &Comm, electric: SolveCost, hydro: SolveCost) -> Mark {
        Mark {
            wall: Instant::now(),
            electric,
            hydro,
            output: self.output,
            comm: comm.times(),
        }
    }

    fn between(a: &Mark, b: &Mark) -> PhaseCosts {
        PhaseCosts {
            wall: (b.wall - a.wall).as_secs_f64(),
            electric: b.electric.since(&a.electric),
            hydro: b.hydro.since(&a.hydro),
            output: b.output - a.output,
            comm: b.comm.since(&a.comm),
        }
    }

    /// Costs since the previous lap (or the start).
    pub fn lap(&mut self, comm: &Comm, electric: SolveCost, hydro: SolveCost) -> PhaseCosts {
        let now = self.mark(comm, electric, hydro);
        let c = Self::between(&self.last, &now);
        self.last = now;
        c
    }

    /// Costs since the start.
    pub fn total(&self, comm: &Comm, electric: SolveCost, hydro: SolveCost) -> PhaseCosts {
        Self::between(&self.start, &self.mark(comm, electric, hydro))
    }
}

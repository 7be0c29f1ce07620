//! A bounded wait for a run whose ranks stop making progress (`depsim run --watchdog SECONDS`).
//!
//! MPI has no timeout on a blocking collective: a rank that hangs without dying (stopped, or
//! stuck on a file system) leaves every other rank waiting in its next collective, and the
//! launcher, which only watches for ranks that exit, never ends the job. Each rank therefore
//! may run a watchdog thread that the run loop beats after every step and output; when no
//! beat has come for the limit, the thread says so on stderr and ends its own process at once
//! (`_exit`, exit code [`STALLED`]: no MPI call, no destructors, nothing that could wait on
//! the stuck rank). The launcher then sees a rank exit non-zero and ends the job
//! (tests/cli_rank_death.rs); the newest checkpoint is intact (written atomically) and the run
//! continues from it with `--restart`.
//!
//! The limit must exceed the longest step (two coupled evaluations) plus an output write.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Exit code of a rank ended by its watchdog.
pub const STALLED: i32 = 5;

pub struct Watchdog {
    last: Arc<Mutex<Instant>>,
    done: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl Watchdog {
    /// Starts watching: rank `rank` ends itself after `limit` without a [`Watchdog::beat`].
    pub fn start(limit: Duration, rank: usize) -> Self {
        let last = Arc::new(Mutex::new(Instant::now()));
        let done = Arc::new(AtomicBool::new(false));
        let (l, d) = (last.clone(), done.clone());
        let poll = (limit / 20).clamp(Duration::from_millis(10), Duration::from_secs(1));
        let thread = std::thread::spawn(move || {
            while !d.load(Ordering::Relaxed) {
                std::thread::park_timeout(poll);
                let idle = l.lock().map(|t| t.elapsed()).unwrap_or_default();
                if idle > limit && !d.load(Ordering::Relaxed) {
                    eprintln!(
                        "error: rank {rank}: no step finished for {:.1} s (--watchdog {}): \
                         another rank has died or hangs, or a step takes longer than the limit; \
                         ending this rank so that the launcher ends the job (continue from the \
                         newest checkpoint with --restart)",
                        idle.as_secs_f64(),
                        limit.as_secs_f64()
                    );
                    signal_hook::low_level::exit(STALLED);
                }
            }
        });
        Self {
            last,
            done,
            thread: Some(thread),
        }
    }

    /// Progress: the limit starts again from now.
    pub fn beat(&self) {
        if let Ok(mut t) = self.last.lock() {
            *t = Instant::now();
        }
    }
}

impl Drop for Watchdog {
    fn drop(&mut self) {
        self.done.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            t.thread().unpark();
            let _ = t.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Beaten more often than its limit, the watchdog never fires (if it did, it would end
    /// the test process with exit code 5); dropped, its thread ends.
    #[test]
    fn a_beaten_watchdog_stays_quiet_and_stops_when_dropped() {
        let w = Watchdog::start(Duration::from_millis(300), 0);
        for _ in 0..20 {
            std::thread::sleep(Duration::from_millis(50));
            w.beat();
        }
        let t0 = Instant::now();
        drop(w);
        assert!(t0.elapsed() < Duration::from_secs(1));
    }
}

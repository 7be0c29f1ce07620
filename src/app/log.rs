//! What a run tells its user: log lines on stderr from rank 0 only, and a progress bar over
//! simulated time that draws only on an interactive terminal (never in batch logs).
//!
//! Log lines carry the wall time since start, `[   12.3 s] message`. While a bar is shown,
//! lines are printed through it so that they do not tear it.

use decomposition::Comm;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::fmt::Display;
use std::io::IsTerminal;
use std::time::Instant;

/// Rank-0 logger.
#[derive(Debug, Clone)]
pub struct Log {
    speaks: bool,
    start: Instant,
}

impl Log {
    /// Speaks on rank 0 of `comm`, silent elsewhere.
    pub fn new(comm: &Comm) -> Self {
        Self::speaking(comm.is_root())
    }

    /// A logger that speaks or not, whatever the rank.
    pub fn speaking(speaks: bool) -> Self {
        Self {
            speaks,
            start: Instant::now(),
        }
    }

    pub fn speaks(&self) -> bool {
        self.speaks
    }

    fn line(&self, msg: impl Display) -> String {
        format!("[{:9.1} s] {msg}", self.start.elapsed().as_secs_f64())
    }

    /// An informational line.
    pub fn info(&self, msg: impl Display) {
        if self.speaks {
            eprintln!("{}", self.line(msg));
        }
    }

    /// A line saying something may be wrong but the run goes on.
    pub fn warn(&self, msg: impl Display) {
        self.info(format_args!("warning: {msg}"));
    }

    /// A progress bar from simulated time 0 to `end` seconds.
    pub fn progress(&self, end: f64) -> Progress {
        let draw = self.speaks && std::io::stderr().is_terminal();
        Progress::new(end, draw, self.clone())
    }
}

/// Progress over simulated time; hidden unless drawn by rank 0 on a terminal.
pub struct Progress {
    bar: ProgressBar,
    end: f64,
    log: Log,
}

/// Bar positions per unit of progress (indicatif counts in integers).
const TICKS: u64 = 1_000_000;

impl Progress {
    fn new(end: f64, draw: bool, log: Log) -> Self {
        let bar = if draw {
            let bar = ProgressBar::with_draw_target(Some(TICKS), ProgressDrawTarget::stderr());
            if let Ok(style) = ProgressStyle::with_template(
                "{bar:40.cyan/blue} {percent:>3}% {msg} [{elapsed_precise}, eta {eta}]",
            ) {
                bar.set_style(style);
            }
            bar
        } else {
            ProgressBar::hidden()
        };
        Self { bar, end, log }
    }

    /// Whether the bar is drawn.
    pub fn is_drawn(&self) -> bool {
        !self.bar.is_hidden()
    }

    /// Simulated time reached and the last step, s.
    pub fn set_time(&self, t: f64, dt: f64) {
        let frac = if self.end > 0.0 {
            (t / self.end).clamp(0.0, 1.0)
        } else {
            1.0
        };
        self.bar.set_position((frac * TICKS as f64) as u64);
        self.bar
            .set_message(format!("t = {t:.4} s / {} s, dt = {dt:.3e} s", self.end));
    }

    /// A log line that leaves the bar intact.
    pub fn info(&self, msg: impl Display) {
        if self.log.speaks {
            let line = self.log.line(msg);
            self.bar.suspend(|| eprintln!("{line}"));
        }
    }

    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bar_is_hidden_off_terminal_and_off_root() {
        // Test harness stderr is captured, not a terminal.
        assert!(!Log::speaking(true).progress(1.0).is_drawn() || std::io::stderr().is_terminal());
        assert!(!Log::speaking(false).progress(1.0).is_drawn());
    }
}

//! What a run tells its user: log lines on stderr from rank 0 only, the same lines (and the
//! detailed ones) in the run's log file, and progress over simulated time: a bar with its
//! ETA on an interactive terminal, a short line every [`PLAIN_EVERY`] of wall time
//! otherwise.
//!
//! Log lines carry the wall time since start, `[   12.3 s] message`. [`Log::info`] lines go
//! to stderr and the file; [`Log::detail`] lines (the per-phase costs at each output) go to
//! the file, and to stderr only with `--verbose`. While a bar is shown, lines are printed
//! through it so that they do not tear it.

use decomposition::Comm;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::fmt::Display;
use std::fs::File;
use std::io::{IsTerminal, Write};
use std::path::Path;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Wall time between the plain progress lines printed when stderr is not a terminal.
pub const PLAIN_EVERY: Duration = Duration::from_secs(30);

/// Rank-0 logger.
#[derive(Debug, Clone)]
pub struct Log {
    speaks: bool,
    verbose: bool,
    start: Instant,
    file: Option<Arc<Mutex<File>>>,
    /// Lines said before a file was attached, written to it first.
    said: Arc<Mutex<Vec<String>>>,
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
            verbose: false,
            start: Instant::now(),
            file: None,
            said: Arc::default(),
        }
    }

    /// The same logger, printing [`Log::detail`] lines on stderr too when `verbose`.
    pub fn verbose(&self, verbose: bool) -> Self {
        Self {
            verbose,
            ..self.clone()
        }
    }

    /// The same logger, also writing every line to `path` (appended: a restarted run
    /// continues its log). Only the speaking rank opens it.
    pub fn with_file(&self, path: &Path) -> std::io::Result<Self> {
        let file = if self.speaks {
            let mut f = std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(path)?;
            if let Ok(said) = self.said.lock() {
                for line in said.iter() {
                    writeln!(f, "{line}")?;
                }
            }
            Some(Arc::new(Mutex::new(f)))
        } else {
            None
        };
        Ok(Self {
            file,
            ..self.clone()
        })
    }

    pub fn speaks(&self) -> bool {
        self.speaks
    }

    fn line(&self, msg: impl Display) -> String {
        format!("[{:9.1} s] {msg}", self.start.elapsed().as_secs_f64())
    }

    /// Appends a line to the log file (a full disk is not worth stopping the run for).
    fn to_file(&self, line: &str) {
        match &self.file {
            Some(f) => {
                if let Ok(mut f) = f.lock() {
                    let _ = writeln!(f, "{line}");
                }
            }
            None => {
                if let Ok(mut said) = self.said.lock() {
                    said.push(line.to_string());
                }
            }
        }
    }

    /// An informational line: stderr and the log file.
    pub fn info(&self, msg: impl Display) {
        if self.speaks {
            let line = self.line(msg);
            eprintln!("{line}");
            self.to_file(&line);
        }
    }

    /// A detailed line: the log file, and stderr with `--verbose`.
    pub fn detail(&self, msg: impl Display) {
        if self.speaks {
            let line = self.line(msg);
            if self.verbose {
                eprintln!("{line}");
            }
            self.to_file(&line);
        }
    }

    /// A line saying something may be wrong but the run goes on.
    pub fn warn(&self, msg: impl Display) {
        self.info(format_args!("warning: {msg}"));
    }

    /// Text that is not a log line (the end-of-run summary): stderr and the log file.
    pub fn text(&self, text: &str) {
        if self.speaks {
            eprint!("{text}");
            for line in text.lines() {
                self.to_file(line);
            }
        }
    }

    /// Progress from simulated time `start` to `end` seconds.
    pub fn progress(&self, start: f64, end: f64) -> Progress {
        let bar = self.speaks && std::io::stderr().is_terminal();
        Progress::new(start, end, bar, self.clone())
    }
}

/// Progress over simulated time: a bar on rank 0's terminal, plain lines elsewhere on
/// rank 0, nothing on other ranks.
pub struct Progress {
    bar: ProgressBar,
    start: f64,
    end: f64,
    log: Log,
    began: Instant,
    last_line: Mutex<Instant>,
    evaluations: std::sync::atomic::AtomicUsize,
}

/// Bar positions per unit of progress (indicatif counts in integers).
const TICKS: u64 = 1_000_000;

impl Progress {
    fn new(start: f64, end: f64, draw: bool, log: Log) -> Self {
        let bar = if draw {
            let bar = ProgressBar::with_draw_target(Some(TICKS), ProgressDrawTarget::stderr());
            if let Ok(style) = ProgressStyle::with_template(
                "{bar:40.cyan/blue} {percent:>3}% {msg} [{elapsed_precise}, eta {eta}]",
            ) {
                bar.set_style(style);
            }
            bar.set_position(Self::ticks(start, start, end));
            bar.reset_eta();
            bar
        } else {
            ProgressBar::hidden()
        };
        let now = Instant::now();
        Self {
            bar,
            start,
            end,
            log,
            began: now,
            last_line: Mutex::new(now),
            evaluations: std::sync::atomic::AtomicUsize::new(0),
        }
    }

    fn ticks(t: f64, start: f64, end: f64) -> u64 {
        let frac = if end > start {
            ((t - start) / (end - start)).clamp(0.0, 1.0)
        } else {
            1.0
        };
        (frac * TICKS as f64) as u64
    }

    /// Whether the bar is drawn.
    pub fn is_drawn(&self) -> bool {
        !self.bar.is_hidden()
    }

    /// The coupled evaluations so far, shown with the next time.
    pub fn set_evaluations(&self, n: usize) {
        self.evaluations
            .store(n, std::sync::atomic::Ordering::Relaxed);
    }

    /// Simulated time reached: moves the bar, or prints a plain line when [`PLAIN_EVERY`]
    /// has passed since the last.
    pub fn set_time(&self, t: f64) {
        let evaluations = self.evaluations.load(std::sync::atomic::Ordering::Relaxed);
        if self.is_drawn() {
            self.bar.set_position(Self::ticks(t, self.start, self.end));
            self.bar.set_message(format!(
                "t = {} / {} s, {evaluations} evaluations",
                short(t),
                short(self.end)
            ));
            return;
        }
        if !self.log.speaks {
            return;
        }
        let Ok(mut last) = self.last_line.lock() else {
            return;
        };
        if last.elapsed() < PLAIN_EVERY {
            return;
        }
        *last = Instant::now();
        let done = (t - self.start) / (self.end - self.start).max(f64::MIN_POSITIVE);
        let spent = self.began.elapsed().as_secs_f64();
        let eta = if done > 0.0 {
            format!(", about {} left", Minutes(spent * (1.0 - done) / done))
        } else {
            String::new()
        };
        self.log.info(format_args!(
            "t = {} of {} s ({:.0}%), {evaluations} evaluations{eta}",
            short(t),
            short(self.end),
            100.0 * done.clamp(0.0, 1.0)
        ));
    }

    /// A log line that leaves the bar intact.
    pub fn info(&self, msg: impl Display) {
        self.bar.suspend(|| self.log.info(msg));
    }

    /// A detailed line (see [`Log::detail`]) that leaves the bar intact.
    pub fn detail(&self, msg: impl Display) {
        self.bar.suspend(|| self.log.detail(msg));
    }

    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// A simulated time for messages that name a step: 12 significant digits, in the shortest
/// form (`0.35`, not the sum's `0.35000000000000003`).
pub fn seconds(t: f64) -> String {
    let rounded: f64 = format!("{t:.11e}").parse().unwrap_or(t);
    format!("{rounded}")
}

/// A simulated time for progress messages: 4 significant digits.
fn short(t: f64) -> String {
    let s = format!("{t:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s.is_empty() || s == "-" {
        "0".into()
    } else {
        s.to_string()
    }
}

/// Seconds of wall time as `42 s`, `3.5 min` or `2.1 h`.
pub struct Minutes(pub f64);

impl Display for Minutes {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let s = self.0;
        if s < 120.0 {
            write!(f, "{s:.0} s")
        } else if s < 7200.0 {
            write!(f, "{:.1} min", s / 60.0)
        } else {
            write!(f, "{:.1} h", s / 3600.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_times_print_without_the_sum_s_rounding_digits() {
        assert_eq!(format!("{}", 7.0 * 0.05), "0.35000000000000003");
        assert_eq!(seconds(7.0 * 0.05), "0.35");
        assert_eq!(seconds(0.1 + 0.2), "0.3");
        assert_eq!(seconds(12.5), "12.5");
        assert_eq!(seconds(0.0), "0");
        // 12 significant digits are kept: a step of 1 ns at 10 s still shows.
        assert_eq!(seconds(10.000000001), "10.000000001");
    }

    #[test]
    fn bar_is_hidden_off_terminal_and_off_root() {
        // Test harness stderr is captured, not a terminal.
        assert!(
            !Log::speaking(true).progress(0.0, 1.0).is_drawn() || std::io::stderr().is_terminal()
        );
        assert!(!Log::speaking(false).progress(0.0, 1.0).is_drawn());
    }

    #[test]
    fn detail_lines_go_to_the_file_and_to_stderr_only_when_verbose() {
        let path = std::env::temp_dir().join(format!("depsim-log-{}.log", std::process::id()));
        let _ = std::fs::remove_file(&path);
        let log = Log::speaking(true).with_file(&path).unwrap();
        log.info("an info line");
        log.detail("a detail line");
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains("] an info line\n"), "{text}");
        assert!(text.contains("] a detail line\n"), "{text}");
        assert!(!log.verbose && log.verbose(true).verbose);
        // A silent rank writes nothing, not even a file.
        let other = path.with_extension("other");
        Log::speaking(false).with_file(&other).unwrap().info("x");
        assert!(!other.exists());
        std::fs::remove_file(&path).unwrap();
    }

    #[test]
    fn times_and_durations_read_short() {
        assert_eq!(short(0.3), "0.3");
        assert_eq!(short(5.0), "5");
        assert_eq!(short(0.0), "0");
        assert_eq!(Minutes(42.4).to_string(), "42 s");
        assert_eq!(Minutes(210.0).to_string(), "3.5 min");
        assert_eq!(Minutes(7560.0).to_string(), "2.1 h");
    }
}

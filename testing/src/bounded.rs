//! Commands bounded in time: a hung command (a rank waiting forever on another) fails its
//! test with a message naming it, instead of stalling the whole suite.

use std::io::Read;
use std::process::{Child, Command, ExitStatus, Output, Stdio};
use std::time::{Duration, Instant};

/// How long one command of a test may take before it counts as hung: far above the longest
/// measured (about 100 s on a loaded 2-core machine), far below CI's limit, so that a hang fails
/// its test with a message instead of stalling the whole suite.
pub const HANG: Duration = Duration::from_secs(600);

/// `Command::output` and `Command::status` that give up after [`HANG`]: the command and every
/// process it started (the ranks under `mpirun`) are killed and the test fails, naming it.
pub trait Bounded {
    fn bounded_output(&mut self) -> std::io::Result<Output>;
    fn bounded_status(&mut self) -> std::io::Result<ExitStatus>;
}

impl Bounded for Command {
    fn bounded_output(&mut self) -> std::io::Result<Output> {
        let child = self
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()?;
        Ok(output_within(child, &format!("{self:?}")))
    }

    fn bounded_status(&mut self) -> std::io::Result<ExitStatus> {
        let mut child = self.spawn()?;
        Ok(wait_within(&mut child, HANG, &format!("{self:?}")))
    }
}

/// `Child::wait_with_output` that gives up after [`HANG`] (see [`Bounded`]).
pub fn output_within(mut child: Child, what: &str) -> Output {
    let drain = |pipe: Option<Box<dyn Read + Send>>| {
        std::thread::spawn(move || {
            let mut bytes = Vec::new();
            if let Some(mut pipe) = pipe {
                let _ = pipe.read_to_end(&mut bytes);
            }
            bytes
        })
    };
    let stdout = drain(
        child
            .stdout
            .take()
            .map(|p| Box::new(p) as Box<dyn Read + Send>),
    );
    let stderr = drain(
        child
            .stderr
            .take()
            .map(|p| Box::new(p) as Box<dyn Read + Send>),
    );
    let status = wait_within(&mut child, HANG, what);
    Output {
        status,
        stdout: stdout.join().unwrap(),
        stderr: stderr.join().unwrap(),
    }
}

/// Waits for `child` at most `limit`; past it kills `child` and its descendants and panics.
pub fn wait_within(child: &mut Child, limit: Duration, what: &str) -> ExitStatus {
    let t0 = Instant::now();
    loop {
        if let Some(status) = child.try_wait().expect("waiting for a child") {
            return status;
        }
        if t0.elapsed() > limit {
            kill_tree(child.id());
            let _ = child.wait();
            panic!("hung: still running after {} s: {what}", limit.as_secs());
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// SIGKILL to process `pid` and all its descendants (found with `pgrep -P`, before any dies).
pub fn kill_tree(pid: u32) {
    let mut all = vec![pid.to_string()];
    let mut i = 0;
    while i < all.len() {
        if let Ok(out) = Command::new("pgrep").args(["-P", &all[i]]).output() {
            all.extend(
                String::from_utf8_lossy(&out.stdout)
                    .lines()
                    .map(str::to_string),
            );
        }
        i += 1;
    }
    let _ = Command::new("kill").arg("-KILL").args(&all).status();
}

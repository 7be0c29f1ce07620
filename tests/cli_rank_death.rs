//! A rank dying mid-run: under `mpirun -n 2`, one rank's process (rank 0, the writer, then
//! rank 1) is killed with SIGKILL while the other computes. The job must end — mpirun exits
//! non-zero and no rank is left running — within [`DEADLINE`] rather than hang in a collective,
//! and the newest checkpoint must restart the run (on 2 ranks) to the trajectories of the
//! uninterrupted run, byte for byte. Then a rank that hangs without dying (SIGSTOP), which
//! the launcher cannot see: `--watchdog 10` ends the waiting rank, and so the job.
//!
//! What ends the job is OpenMPI's runtime, not MPI error handling: mpirun sees its child die
//! (waitpid), aborts the job and takes the survivor down with SIGCONT, SIGTERM after
//! `odls_base_sigkill_timeout` (1 s) and SIGKILL after another second (measured ≈ 2 s). The
//! survivor, spinning in a collective on shared memory, never learns of the death itself.

use testing::Bounded;

use depsim::io::checkpoint;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The job must be gone this long after the kill (measured ≈ 2 s; generous for a loaded
/// machine).
const DEADLINE: Duration = Duration::from_secs(30);

/// Two similar circles at 45° (tests/inputs/two_circles.toml), 72² cells, to t = 0.5 s, a
/// checkpoint at every output.
fn scene() -> String {
    testing::two_circles(&[
        ("domain.cells", "[72, 72]"),
        ("time.end", "0.5"),
        ("output.fields", "false"),
        ("output.png", "false"),
    ])
}

fn traj(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("out/trajectories.csv")).unwrap_or_default()
}

fn start(dir: &Path, args: &[&str]) -> Child {
    testing::depsim(2, dir, args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("mpirun")
}

/// Whether process `pid` still runs (a zombie awaiting its reaper does not count).
fn running(pid: u32) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat"))
        .ok()
        .and_then(|s| {
            s.rsplit_once(')')
                .map(|(_, r)| !r.trim_start().starts_with(['Z', 'X']))
        })
        .unwrap_or(false)
}

/// Sends `signal` to rank `victim` after 4 outputs of a run with `extra` arguments; returns
/// how long the job took to end (every rank gone) and mpirun's stderr.
fn signal_rank(dir: &Path, victim: usize, signal: &str, extra: &[&str]) -> (Duration, String) {
    let mut mpirun = start(dir, &[&["run", "scene.toml"], extra].concat());
    let pids = testing::rank_pids(&mpirun, 2);
    let t0 = Instant::now();
    while traj(dir).lines().count() < 1 + 2 * 4 {
        assert!(t0.elapsed() < Duration::from_secs(120), "no progress");
        assert!(mpirun.try_wait().unwrap().is_none(), "run ended early");
        std::thread::sleep(Duration::from_millis(5));
    }
    let status = Command::new("kill")
        .args([&format!("-{signal}"), &pids[victim].to_string()])
        .bounded_status()
        .unwrap();
    assert!(status.success());
    let sent = Instant::now();
    let code = loop {
        if let Some(s) = mpirun.try_wait().unwrap() {
            break s;
        }
        if sent.elapsed() > DEADLINE {
            // Clean up before failing: the job hangs.
            let _ = mpirun.kill();
            for p in &pids {
                let _ = Command::new("kill")
                    .args(["-KILL", &p.to_string()])
                    .bounded_status();
            }
            panic!("SIG{signal} to rank {victim}: the job still runs after {DEADLINE:?}");
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    while pids.iter().any(|&p| running(p)) {
        assert!(
            sent.elapsed() < DEADLINE,
            "a rank still runs after mpirun exited"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    let ended = sent.elapsed();
    let mut err = String::new();
    std::io::Read::read_to_string(&mut mpirun.stderr.take().unwrap(), &mut err).unwrap();
    assert!(!code.success(), "mpirun exited with success: {err}");
    (ended, err)
}

/// The newest checkpoint of `dir` restarts (2 ranks) to the `reference` trajectories.
fn restarts_to(dir: &Path, reference: &str, what: &str) {
    let all = checkpoint::list(&dir.join("out")).unwrap();
    let newest = all.first().expect("a checkpoint before the fault");
    let header = checkpoint::verify_file(newest).expect("newest checkpoint whole");
    assert!(header.time > 0.0 && header.time < 0.5 && header.scene == scene());
    let o = testing::output_within(
        start(dir, &["run", "scene.toml", "--restart", "out"]),
        "the restart",
    );
    assert!(
        o.status.success(),
        "restart after {what}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(
        traj(dir),
        reference,
        "restart after {what}: trajectories differ from the uninterrupted run"
    );
}

#[test]
fn a_dead_rank_ends_the_job_and_the_checkpoint_restarts() {
    let whole = testing::scratch("rank-death-whole", &scene());
    let o = testing::depsim(1, &whole, &["run", "scene.toml"])
        .bounded_output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let reference = traj(&whole);
    for victim in [0, 1] {
        let dir = testing::scratch(&format!("rank-death-{victim}"), &scene());
        let (ended, err) = signal_rank(&dir, victim, "KILL", &[]);
        eprintln!("rank {victim} killed: the job ended {ended:.2?} later");
        assert!(
            err.contains(&format!("process rank {victim}")) && err.contains("signal 9"),
            "mpirun's message does not name the dead rank: {err}"
        );
        restarts_to(&dir, &reference, &format!("rank {victim} died"));
        std::fs::remove_dir_all(dir).unwrap();
    }
    // A rank that hangs without dying (SIGSTOP): mpirun never notices, rank 0 waits in its
    // next collective; its watchdog ends it after 10 s and mpirun then ends the job.
    let dir = testing::scratch("rank-death-stop", &scene());
    let (ended, err) = signal_rank(&dir, 1, "STOP", &["--watchdog", "10"]);
    eprintln!("rank 1 stopped: the job ended {ended:.2?} later");
    assert!(ended >= Duration::from_secs(10), "ended after {ended:?}");
    assert!(
        err.contains("rank 0: no step finished for") && err.contains("--watchdog 10"),
        "{err}"
    );
    restarts_to(&dir, &reference, "rank 1 hung");
    std::fs::remove_dir_all(dir).unwrap();
    std::fs::remove_dir_all(whole).unwrap();
}

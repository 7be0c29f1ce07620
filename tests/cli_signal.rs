//! SIGTERM during `depsim run`: the run finishes the step in progress, writes a checkpoint
//! there, says so and exits with code 4; `--restart` then continues and rewrites the
//! trajectories byte for byte as the uninterrupted run — on 1 rank, and on 2 ranks under
//! `mpirun` with the signal sent to one rank only (as a batch system's signal may reach the
//! ranks at different times): the ranks agree to stop at the same step. A signal that arrives
//! while the outputs of a time are written stops the run at that time, without another step.

use depsim::app::log::seconds;
use testing::Bounded;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Two similar circles at 45°, 96² cells (tests/inputs/two_circles.toml) to t = 1 s: ~20 steps,
/// a few seconds.
fn scene() -> String {
    testing::two_circles(&[
        ("time.end", "1.0"),
        ("output.checkpoint_every", "0.5"),
        ("output.fields", "false"),
        ("output.png", "false"),
    ])
}

fn scratch(name: &str) -> PathBuf {
    testing::scratch(&format!("cli-signal-{name}"), &scene())
}

fn start(ranks: usize, dir: &Path, extra: &[&str]) -> Child {
    testing::depsim(ranks, dir, &["run", "scene.toml"])
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("depsim or mpirun")
}

fn finish(child: Child) -> (Option<i32>, String) {
    let out = testing::output_within(child, "an interrupted run");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn traj(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("out/trajectories.csv")).unwrap_or_default()
}

/// Starts a run, sends SIGTERM once it has written the output at t = 0.15 s, and returns its
/// exit code and stderr.
fn interrupted(ranks: usize, dir: &Path) -> (Option<i32>, String) {
    let child = start(ranks, dir, &[]);
    let t0 = Instant::now();
    while !traj(dir).lines().any(|l| l.starts_with("0.15")) {
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "no output at 0.15 s"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    // On 2 ranks, rank 0 only.
    let target = testing::rank_pids(&child, ranks)[0].to_string();
    let kill = Command::new("kill")
        .args(["-TERM", &target])
        .bounded_status()
        .unwrap();
    assert!(kill.success());
    finish(child)
}

#[test]
fn sigterm_checkpoints_and_the_restart_is_bitwise() {
    let whole = scratch("whole");
    let (code, err) = finish(start(1, &whole, &[]));
    assert_eq!(code, Some(0), "{err}");
    let reference = traj(&whole);
    assert!(
        reference.lines().any(|l| l.starts_with("1,")),
        "run reached t = 1 s"
    );
    for ranks in [1, 2] {
        let dir = scratch(&format!("term{ranks}"));
        let (code, err) = interrupted(ranks, &dir);
        assert_eq!(code, Some(4), "{ranks} rank(s): exit code; stderr: {err}");
        assert!(err.contains("stopped by a signal at t = "), "{err}");
        let partial = traj(&dir);
        assert!(
            !partial.lines().any(|l| l.starts_with("1,")),
            "{ranks} rank(s): the run went on to the end"
        );
        let cks = std::fs::read_dir(dir.join("out"))
            .unwrap()
            .filter(|e| {
                let n = e.as_ref().unwrap().file_name();
                let n = n.to_str().unwrap();
                n.starts_with("checkpoint_") && !n.ends_with(".tmp")
            })
            .count();
        assert!(cks >= 1, "{ranks} rank(s): no checkpoint written");
        let (code, err) = finish(start(ranks, &dir, &["--restart", "out"]));
        assert_eq!(code, Some(0), "{ranks} rank(s) restart: {err}");
        assert_eq!(
            traj(&dir),
            reference,
            "{ranks} rank(s): restarted trajectories differ from the uninterrupted run"
        );
    }
}

/// The `fields_NNNNNN.h5.tmp` being written in `out`, with N ≥ 2, if any.
fn snapshot_in_progress(out: &Path) -> Option<(usize, PathBuf)> {
    std::fs::read_dir(out).ok()?.find_map(|e| {
        let name = e.ok()?.file_name().into_string().ok()?;
        let k: usize = name
            .strip_prefix("fields_")?
            .strip_suffix(".h5.tmp")?
            .parse()
            .ok()?;
        (k >= 2).then(|| (k, out.join(name)))
    })
}

/// A SIGTERM that reaches a rank while it writes the outputs of time t (the HDF5 snapshot's
/// `.tmp` still there after the signal was sent) stops the run at t once they are written,
/// with no further step: the checkpoint, the last trajectory rows and the reported stop are
/// all at t. (Before, the run took one more step first.) On 1 rank, and on 2 with the signal
/// to rank 1 only. The time from the signal to the end of the process is printed.
#[test]
fn sigterm_during_a_snapshot_write_stops_at_that_output() {
    let scene = testing::two_circles(&[
        ("time.end", "1.0"),
        ("output.checkpoint_every", "0.5"),
        ("output.png", "false"),
    ]);
    for ranks in [1, 2] {
        let mut caught = None;
        for attempt in 0..8 {
            let dir = testing::scratch(&format!("cli-signal-io{ranks}-{attempt}"), &scene);
            let child = testing::depsim_niced(10, ranks, &dir, &["run", "scene.toml"])
                .stdout(Stdio::piped())
                .stderr(Stdio::piped())
                .spawn()
                .expect("depsim or mpirun");
            let target = *testing::rank_pids(&child, ranks).last().unwrap() as i32;
            let out = dir.join("out");
            let t0 = Instant::now();
            let (k, tmp) = loop {
                if let Some(found) = snapshot_in_progress(&out) {
                    break found;
                }
                assert!(t0.elapsed() < Duration::from_secs(120), "no snapshot seen");
                std::thread::sleep(Duration::from_micros(200));
            };
            // SAFETY: kill(2) on a process this test started.
            assert_eq!(unsafe { libc::kill(target, libc::SIGTERM) }, 0);
            let sent = Instant::now();
            let during = tmp.exists();
            let (code, err) = finish(child);
            let latency = sent.elapsed();
            if !during {
                // The write had ended before the signal: the stop came after a step.
                std::fs::remove_dir_all(&dir).unwrap();
                continue;
            }
            assert_eq!(code, Some(4), "{ranks} rank(s): {err}");
            let t = k as f64 * 0.05;
            assert!(
                err.contains(&format!("stopped by a signal at t = {} s", seconds(t))),
                "{ranks} rank(s), snapshot {k} (t = {t} s): {err}"
            );
            let rows = traj(&dir);
            let last = rows.lines().last().unwrap().split(',').next().unwrap();
            assert_eq!(last.parse::<f64>().unwrap(), t, "{ranks} rank(s)");
            let newest = depsim::io::checkpoint::list(&out).unwrap();
            let header = depsim::io::checkpoint::verify_file(&newest[0]).unwrap();
            assert_eq!(header.time, t, "{ranks} rank(s): the stop's checkpoint");
            std::fs::remove_dir_all(&dir).unwrap();
            caught = Some((attempt, latency));
            break;
        }
        let (attempt, latency) =
            caught.expect("no signal landed inside a snapshot write in 8 attempts");
        eprintln!(
            "{ranks} rank(s): SIGTERM inside snapshot write (attempt {}): ended {:.0} ms later",
            attempt + 1,
            latency.as_secs_f64() * 1e3
        );
    }
}

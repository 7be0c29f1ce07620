//! SIGKILL at arbitrary moments of `depsim run`: a two-particle run with a checkpoint at every
//! output is killed again and again — after a pseudo-random output and delay (fixed seed),
//! and the moment a checkpoint or an HDF5 snapshot is seen being written (its `.tmp` file) —
//! and each time continued with `--restart` (from the start while no checkpoint exists).
//! After every kill every checkpoint in the directory still reads back whole and the newest
//! one is never older than before; the run finished this way writes `trajectories.csv`,
//! `fields.xmf` and every `fields_*.h5` (`h5diff`) exactly as the uninterrupted run. On 1
//! rank, and on 2 ranks under `mpirun` with every process of the job killed at once (as a
//! batch system or a lost node does).
//!
//! Open MPI's default MPI-IO module left a named semaphore taken when a kill landed inside a
//! file open, and every later open of that file name on the machine hung; the second test
//! plants such a semaphore and checks that a run goes through it.

use depsim::io::checkpoint;
use std::ffi::CString;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant, SystemTime};
use testing::{wait_within, HANG};

/// Two similar circles at 45°, 96² cells (tests/inputs/two_circles.toml), steps of at most 0.025 s: about 2 s of one core;
/// an output and a checkpoint every 0.05 s. (At 72² and 0.05 s an output took 20 ms on 2
/// ranks, and kills meant for the middle of the run landed after its end.)
fn scene() -> String {
    testing::two_circles(&[
        ("time.end", "1.0"),
        ("time.max_step", "0.025"),
        ("output.png", "false"),
    ])
}

/// Output times of the run: 0, 0.05, …, 1.
const OUTPUTS: usize = 21;

/// When a kill lands, once the run has written output `after` (0-based).
#[derive(Debug, Clone, Copy)]
enum Moment {
    /// `ms` milliseconds later.
    Delay { after: usize, ms: u64 },
    /// As soon as a `checkpoint_*.bin.tmp` is seen.
    CheckpointWrite { after: usize },
    /// As soon as a `fields_*.h5.tmp` is seen.
    SnapshotWrite { after: usize },
}

/// xorshift64: the kill moments are pseudo-random but the same on every run of the test.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
}

/// `kills` moments spread over the run in increasing output order, every third one during a
/// checkpoint write and every third during a snapshot write.
fn plan(seed: u64, kills: usize) -> Vec<Moment> {
    let mut rng = Rng(seed);
    let mut after: Vec<usize> = (0..kills)
        .map(|_| 1 + (rng.next() % (OUTPUTS as u64 - 3)) as usize)
        .collect();
    after.sort_unstable();
    after
        .into_iter()
        .enumerate()
        .map(|(i, after)| match i % 3 {
            0 => Moment::Delay {
                after,
                ms: rng.next() % 150,
            },
            1 => Moment::CheckpointWrite { after },
            _ => Moment::SnapshotWrite { after },
        })
        .collect()
}

fn names(out: &Path) -> Vec<String> {
    std::fs::read_dir(out)
        .map(|d| {
            d.filter_map(Result::ok)
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default()
}

/// Outputs in `trajectories.csv` (rows of 2 particles).
fn outputs(out: &Path) -> usize {
    std::fs::read_to_string(out.join("trajectories.csv"))
        .map(|t| t.lines().skip(1).count() / 2)
        .unwrap_or(0)
}

/// Outputs the run launched at `t` has reached: none until it has rewritten
/// `trajectories.csv` (a restart first drops the rows after its checkpoint).
fn reached(out: &Path, t: SystemTime) -> usize {
    let fresh = std::fs::metadata(out.join("trajectories.csv"))
        .and_then(|m| m.modified())
        .is_ok_and(|m| m >= t);
    if fresh {
        outputs(out)
    } else {
        0
    }
}

/// A launched run: if the test fails while it runs, it is killed with all it started.
struct Launch(Child);

impl Drop for Launch {
    fn drop(&mut self) {
        if matches!(self.0.try_wait(), Ok(None)) {
            testing::kill_tree(self.0.id());
            let _ = self.0.wait();
        }
    }
}

/// Launch `n` of the run in `dir`, its stderr in `dir/launch_n.err`.
fn start(ranks: usize, dir: &Path, n: usize) -> Launch {
    let resumable = names(&dir.join("out"))
        .iter()
        .any(|n| n.starts_with("checkpoint_") && n.ends_with(".bin"));
    let mut args = vec!["run", "scene.toml"];
    if resumable {
        args.extend(["--restart", "out"]);
    }
    // At a lower CPU priority than the test: on a 2-core machine the ranks busy-wait in MPI
    // and would otherwise starve the thread that watches for a write in flight, so that it
    // misses the `.tmp` files of whole stretches of the run.
    let child = testing::depsim_niced(10, ranks, dir, &args)
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(dir.join(format!("launch_{n}.err"))).unwrap())
        .spawn()
        .expect("depsim or mpirun");
    Launch(child)
}

/// Waits for `moment` of the run launched at `launched`; returns false if it ended first.
fn wait_for(child: &mut Child, out: &Path, moment: Moment, launched: SystemTime) -> bool {
    let (after, tmp) = match moment {
        Moment::Delay { after, .. } => (after, None),
        Moment::CheckpointWrite { after } => (after, Some(".bin.tmp")),
        Moment::SnapshotWrite { after } => (after, Some(".h5.tmp")),
    };
    let t0 = Instant::now();
    let alive = |child: &mut Child| child.try_wait().unwrap().is_none();
    while reached(out, launched) <= after {
        if !alive(child) {
            return false;
        }
        assert!(t0.elapsed() < Duration::from_secs(120), "no progress");
        std::thread::sleep(Duration::from_millis(2));
    }
    match (moment, tmp) {
        (Moment::Delay { ms, .. }, _) => std::thread::sleep(Duration::from_millis(ms)),
        (_, Some(suffix)) => {
            // A stale `.tmp` of an earlier kill does not count: wait for a new one.
            let stale: Vec<String> = names(out)
                .into_iter()
                .filter(|n| n.ends_with(suffix))
                .collect();
            while !names(out)
                .iter()
                .any(|n| n.ends_with(suffix) && !stale.contains(n))
            {
                if !alive(child) {
                    return false;
                }
                assert!(t0.elapsed() < Duration::from_secs(120), "no {suffix} file");
                std::hint::spin_loop();
            }
        }
        _ => unreachable!(),
    }
    alive(child)
}

/// SIGKILL to the run: to the process itself on 1 rank; to every rank and to mpirun at once
/// on more.
fn kill(child: &mut Child, ranks: &[String]) {
    if ranks.is_empty() {
        child.kill().unwrap();
    } else {
        let status = Command::new("kill")
            .arg("-KILL")
            .args(ranks)
            .arg(child.id().to_string())
            .status()
            .unwrap();
        assert!(status.success());
    }
    let _ = child.wait();
}

/// The `.tmp` files modified since `t` left in `out`: writes the kill cut short.
fn cut_short(out: &Path, t: SystemTime) -> Vec<String> {
    names(out)
        .into_iter()
        .filter(|n| {
            n.ends_with(".tmp")
                && std::fs::metadata(out.join(n))
                    .and_then(|m| m.modified())
                    .is_ok_and(|m| m >= t)
        })
        .collect()
}

/// Steps of the checkpoints in `out`, each read back whole (for this scene).
fn checkpoints(out: &Path) -> Vec<u64> {
    let scene = scene();
    let mut steps: Vec<u64> = names(out)
        .iter()
        .filter(|n| n.starts_with("checkpoint_") && n.ends_with(".bin"))
        .map(|n| {
            let header = checkpoint::verify_file(&out.join(n))
                .unwrap_or_else(|e| panic!("a kill spoilt a checkpoint: {e}"));
            assert_eq!(header.scene, scene);
            header.step
        })
        .collect();
    steps.sort_unstable();
    steps
}

fn scratch(name: &str) -> PathBuf {
    testing::scratch(&format!("cli-kill-{name}"), &scene())
}

/// Kills a run at each of `moments`, restarts it to the end, and checks it against `reference`.
fn killed_and_restarted(ranks: usize, moments: &[Moment], reference: &Path) {
    let dir = scratch(&format!("{ranks}"));
    let out = dir.join("out");
    let (mut landed, mut cut) = (0, Vec::new());
    for (n, &moment) in moments.iter().enumerate() {
        let before = checkpoints(&out);
        let launched = SystemTime::now();
        let mut child = start(ranks, &dir, n);
        let pids: Vec<String> = if ranks > 1 {
            let pids = testing::rank_pids(&child.0, ranks);
            pids.iter().map(u32::to_string).collect()
        } else {
            Vec::new()
        };
        if !wait_for(&mut child.0, &out, moment, launched) {
            // The run ended before the moment came: it must have ended well (or found the
            // run complete, when the previous kill came after the last checkpoint).
            let o = wait_within(&mut child.0, HANG, "a run that ended before its kill");
            let err = std::fs::read_to_string(dir.join(format!("launch_{n}.err"))).unwrap();
            assert!(
                o.success() || (outputs(&out) == OUTPUTS && err.contains("already complete")),
                "{ranks} rank(s), {moment:?}: {err}"
            );
            break;
        }
        kill(&mut child.0, &pids);
        eprintln!("{ranks} rank(s): killed at {moment:?}");
        landed += 1;
        cut.extend(cut_short(&out, launched));
        let after = checkpoints(&out);
        assert!(
            after.last() >= before.last(),
            "{ranks} rank(s), {moment:?}: newest checkpoint went from {:?} to {:?}",
            before.last(),
            after.last()
        );
    }
    let cut_checkpoints = cut.iter().filter(|n| n.ends_with(".bin.tmp")).count();
    eprintln!(
        "{ranks} rank(s): {landed} kills; writes cut short: {cut_checkpoints} checkpoints, {} others ({cut:?})",
        cut.len() - cut_checkpoints
    );
    assert!(
        landed >= moments.len() - 1,
        "{ranks} rank(s): the run ended before most kills"
    );
    if ranks == 1 {
        // The kill follows the sight of the `.tmp` file within microseconds here (no `kill`
        // process to start), well inside a write and sync of the checkpoint's 0.3 MB.
        assert!(
            cut_checkpoints >= 1,
            "no kill landed inside a checkpoint write"
        );
    }
    let newest = checkpoints(&out).last().copied();
    let status = wait_within(
        &mut start(ranks, &dir, moments.len()).0,
        HANG,
        "the final restart",
    );
    let err = std::fs::read_to_string(dir.join(format!("launch_{}.err", moments.len()))).unwrap();
    let done = outputs(&out) == OUTPUTS;
    assert!(
        status.success() || (done && err.contains("already complete")),
        "{ranks} rank(s): final restart: {err}"
    );
    if let (Some(step), true) = (newest, status.success()) {
        assert!(
            err.contains(&format!("restarting from out/checkpoint_{step:08}.bin")),
            "{ranks} rank(s): restart not from the newest checkpoint ({step}): {err}"
        );
    }
    for name in ["trajectories.csv", "fields.xmf"] {
        assert!(
            std::fs::read(out.join(name)).unwrap()
                == std::fs::read(reference.join("out").join(name)).unwrap(),
            "{ranks} rank(s): {name} differs from the uninterrupted run"
        );
    }
    let snapshots = |d: &Path| {
        let mut v: Vec<String> = names(d)
            .into_iter()
            .filter(|n| n.starts_with("fields_") && n.ends_with(".h5"))
            .collect();
        v.sort();
        v
    };
    let files = snapshots(&out);
    assert_eq!(files, snapshots(&reference.join("out")), "{ranks} rank(s)");
    for f in &files {
        testing::same_h5(&reference.join("out").join(f), &out.join(f));
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn sigkill_at_any_moment_loses_nothing_and_the_restart_is_bitwise() {
    let reference = scratch("whole");
    let o = testing::depsim(1, &reference, &["run", "scene.toml"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(outputs(&reference.join("out")), OUTPUTS);
    killed_and_restarted(1, &plan(0x5eed_0001, 9), &reference);
    killed_and_restarted(2, &plan(0x5eed_0002, 6), &reference);
    std::fs::remove_dir_all(reference).unwrap();
}

/// A POSIX named semaphore left taken (value 0), as a process killed inside Open MPI's OMPIO
/// file open leaves `/dev/shm/sem.OMPIO_<file name>`; unlinked on drop.
struct TakenSemaphore(CString);

impl TakenSemaphore {
    fn plant(name: &str) -> Self {
        let name = CString::new(name).unwrap();
        // SAFETY: a NUL-terminated name, and the two variadic arguments sem_open takes with
        // O_CREAT (mode_t, unsigned int); the handle is closed before it goes out of scope.
        unsafe {
            let sem = libc::sem_open(name.as_ptr(), libc::O_CREAT, 0o600 as libc::c_uint, 0u32);
            assert!(sem != libc::SEM_FAILED, "sem_open {name:?}");
            while libc::sem_trywait(sem) == 0 {}
            libc::sem_close(sem);
        }
        Self(name)
    }
}

impl Drop for TakenSemaphore {
    fn drop(&mut self) {
        // SAFETY: a NUL-terminated name.
        unsafe {
            libc::sem_unlink(self.0.as_ptr());
        }
    }
}

#[test]
fn a_kill_inside_a_snapshot_open_leaves_nothing_that_blocks_the_next_run() {
    let _left = TakenSemaphore::plant("/OMPIO_fields_000001.h5.tmp");
    for ranks in [1, 2] {
        let dir = testing::scratch(
            &format!("cli-kill-semaphore-{ranks}"),
            &testing::two_circles(&[("time.max_step", "0.025"), ("output.png", "false")]),
        );
        let mut child = Launch(
            testing::depsim(ranks, &dir, &["run", "scene.toml"])
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .expect("depsim or mpirun"),
        );
        // The run takes about a second.
        let status = wait_within(
            &mut child.0,
            Duration::from_secs(120),
            "a run past a semaphore a kill left taken",
        );
        assert!(status.success(), "{ranks} rank(s): {status}");
        assert!(dir.join("out/fields_000002.h5").exists(), "{ranks} rank(s)");
        std::fs::remove_dir_all(dir).unwrap();
    }
}

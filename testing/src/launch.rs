//! Programs of the build: the `depsim` binary and the examples, on one rank (the program
//! itself) or on P ranks (`mpirun --oversubscribe -n P`, root allowed, as on CI).
//!
//! Paths come from the running program's own: a test runs from `target/PROFILE/deps/`, an
//! example from `target/PROFILE/examples/`; both find `target/PROFILE/`. `cargo test` builds
//! the binary and the examples before it runs the tests.

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::Command;

/// `target/PROFILE/` of the running test or example.
pub fn profile_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("the running program's path");
    exe.parent()
        .and_then(Path::parent)
        .expect("tests run from target/PROFILE/deps, examples from target/PROFILE/examples")
        .to_path_buf()
}

/// The `depsim` binary of this build.
pub fn depsim_bin() -> PathBuf {
    profile_dir().join("depsim")
}

/// The example program `name` of this build; panics, saying how to build it, when missing.
pub fn example(name: &str) -> PathBuf {
    let path = profile_dir().join("examples").join(name);
    assert!(
        path.exists(),
        "{} is not built: `cargo test` builds the examples; with `--test NAME` alone run \
         `cargo build --release --example {name}` first",
        path.display()
    );
    path
}

/// `program` on `ranks` ranks: itself on one, `mpirun --oversubscribe -n P program` on more,
/// with OpenMPI allowed to run as root.
pub fn mpirun(ranks: usize, program: &Path) -> Command {
    launch(&[], ranks, program)
}

/// `depsim ARGS` in `dir` on `ranks` ranks (see [`mpirun`]).
pub fn depsim(ranks: usize, dir: &Path, args: &[&str]) -> Command {
    let mut cmd = launch(&[], ranks, &depsim_bin());
    cmd.args(args).current_dir(dir);
    cmd
}

/// Runs `cmd` to its end (bounded in time), asserting that it succeeded (`what` names it in
/// the failure, with its standard error): its standard output.
pub fn stdout_of(cmd: &mut Command, what: &str) -> String {
    let out = crate::Bounded::bounded_output(cmd)
        .expect("mpirun not found: install OpenMPI (scripts/setup.sh)");
    assert!(
        out.status.success(),
        "{what} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("UTF-8 output")
}

/// Runs [`depsim`] to its end (bounded in time), asserting success: its standard output.
pub fn depsim_stdout(ranks: usize, dir: &Path, args: &[&str]) -> String {
    stdout_of(
        &mut depsim(ranks, dir, args),
        &format!("depsim {args:?} on {ranks} ranks"),
    )
}

/// Runs [`depsim`] to its end (bounded in time): its exit code and its standard error.
pub fn depsim_stderr(ranks: usize, dir: &Path, args: &[&str]) -> (Option<i32>, String) {
    let out = crate::Bounded::bounded_output(&mut depsim(ranks, dir, args)).unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// [`depsim`] at CPU priority `niceness` (`nice -n`, which execs: the pid is depsim's or
/// mpirun's, and the ranks inherit it).
pub fn depsim_niced(niceness: u32, ranks: usize, dir: &Path, args: &[&str]) -> Command {
    let n = niceness.to_string();
    let mut cmd = launch(&["nice", "-n", &n], ranks, &depsim_bin());
    cmd.args(args).current_dir(dir);
    cmd
}

fn launch(prefix: &[&str], ranks: usize, program: &Path) -> Command {
    let n = ranks.to_string();
    let mut words: Vec<&OsStr> = prefix.iter().map(OsStr::new).collect();
    if ranks > 1 {
        words.extend(["mpirun", "--oversubscribe", "-n", &n].map(OsStr::new));
    }
    words.push(program.as_os_str());
    let mut cmd = Command::new(words[0]);
    cmd.args(&words[1..])
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1");
    cmd
}

/// The `depsim` processes of a run launched with [`depsim`] on `ranks` ranks, in rank order:
/// the process itself on 1 rank; under `mpirun` its children, ordered by the
/// `OMPI_COMM_WORLD_RANK` of each (waits until all have started, at most 60 s).
pub fn rank_pids(launched: &std::process::Child, ranks: usize) -> Vec<u32> {
    if ranks == 1 {
        return vec![launched.id()];
    }
    let rank = |pid: u32| -> Option<usize> {
        let env = std::fs::read(format!("/proc/{pid}/environ")).ok()?;
        env.split(|&b| b == 0)
            .find_map(|v| v.strip_prefix(b"OMPI_COMM_WORLD_RANK="))
            .and_then(|r| std::str::from_utf8(r).ok()?.parse().ok())
    };
    let t0 = std::time::Instant::now();
    loop {
        let out = crate::Bounded::bounded_output(Command::new("pgrep").args([
            "-P",
            &launched.id().to_string(),
            "depsim",
        ]))
        .expect("pgrep (procps)");
        let mut ranked: Vec<(usize, u32)> = String::from_utf8_lossy(&out.stdout)
            .lines()
            .filter_map(|l| l.trim().parse().ok())
            .filter_map(|p| rank(p).map(|r| (r, p)))
            .collect();
        if ranked.len() == ranks {
            ranked.sort_unstable();
            return ranked.into_iter().map(|(_, p)| p).collect();
        }
        assert!(
            t0.elapsed() < std::time::Duration::from_secs(60),
            "the {ranks} ranks did not start"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
}

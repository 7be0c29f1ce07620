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

//! The memory estimate per rank (`app::memory`) against the peak resident set the commands
//! reach: within 25% on the test scene at 512² and 1024² cells, on 1 and 2 ranks, for
//! `forces`, `velocities` and `run`. The peak is the largest `ru_maxrss` of the command and
//! the processes it waited for (`wait4`: on 2 ranks the largest rank under `mpirun`).

use depsim::app::memory::{estimate, Bytes, Command};
use depsim::scene::{Limits, Scene};
use std::process::Stdio;

/// Relative error allowed between the estimate and the measured peak (the bound).
const TOLERANCE: f64 = 0.25;

/// Runs `depsim ARGS` in `dir` on `ranks` ranks and returns its peak resident set, bytes.
fn peak_rss(ranks: usize, dir: &std::path::Path, args: &[&str]) -> f64 {
    // Reaped by `wait4` below, for its resource usage.
    #[allow(clippy::zombie_processes)]
    let child = testing::depsim(ranks, dir, args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("mpirun not found: install OpenMPI (scripts/setup.sh)");
    let mut status = 0;
    // SAFETY: a zeroed rusage is a valid value; wait4 fills it for our own child.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let pid = child.id() as libc::pid_t;
    let got = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    assert_eq!(got, pid, "wait4: {}", std::io::Error::last_os_error());
    assert!(
        libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0,
        "{args:?} on {ranks} ranks failed: status {status}"
    );
    usage.ru_maxrss as f64 * 1024.0
}

#[test]
fn estimated_peak_memory_is_within_a_quarter_of_the_measured() {
    // (cells, command, ranks) at the scene's solver defaults: the grid terms dominate the
    // base from 512² on. The estimate counts the interface GMRES basis full (the default
    // restart of 12); a cold `forces` solve of this scene converges in 4 iterations, so the
    // `forces` rows are the high ones (docs/robustness.md, "Memory per rank").
    // `ac`: the same scene at 200 kHz (two potentials per interface GMRES vector).
    let cases = [
        (512, Command::Forces, 1, false),
        (512, Command::Velocities, 1, false),
        (512, Command::Run, 1, false),
        (512, Command::Forces, 2, false),
        (512, Command::Velocities, 2, false),
        (1024, Command::Velocities, 1, false),
        (1024, Command::Forces, 1, false),
        (1024, Command::Forces, 1, true),
    ];
    let mut report = Vec::new();
    let mut worst = 0.0f64;
    for (n, command, ranks, ac) in cases {
        let cells = format!("[{n}, {n}]");
        let mut text = testing::two_circles(&[
            ("domain.cells", &cells),
            ("time.end", "0.05"),
            ("output.checkpoint_every", "0.05"),
        ]);
        if ac {
            text = testing::with_keys(&text, &[("electric.frequency", "2e5")]).replace(
                "conductivity = 1e-5\n",
                "conductivity = 1e-5\nrelative_permittivity = 2.5\n",
            );
        }
        let scene = Scene::from_toml(&text, "memory test", &Limits::ranks(ranks)).unwrap();
        let name = format!("memory-{n}-{}-{ranks}-{ac}", command.name());
        let dir = testing::scratch(&name, &text);
        let estimated = estimate(&scene, command, ranks).peak();
        let measured = peak_rss(ranks, &dir, &[command.name(), "scene.toml"]);
        let error = estimated / measured - 1.0;
        worst = worst.max(error.abs());
        report.push(format!(
            "{n}² {}{} on {ranks}: estimated {}, measured {}, {:+.1}%",
            command.name(),
            if ac { " (AC)" } else { "" },
            Bytes(estimated),
            Bytes(measured),
            100.0 * error
        ));
        let _ = std::fs::remove_dir_all(&dir);
    }
    eprintln!("{}", report.join("\n"));
    assert!(worst <= TOLERANCE, "{}", report.join("\n"));
}

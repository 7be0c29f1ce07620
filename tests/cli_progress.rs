//! What `depsim run` tells a person: by default progress and a compact summary on stderr,
//! the per-output phase line only with `--verbose`; every line, the phase lines included, in
//! `OUT/run.log`. On 1 and 2 ranks (rank 0 speaks; the log is written once).

use testing::Bounded;

/// A per-output phase line: `t = … s, N evaluations: … wall: electric …`.
fn is_phase_line(l: &str) -> bool {
    l.contains("] t = ") && l.contains(" evaluations: ") && l.contains("wall: electric")
}

#[test]
fn phase_lines_go_to_the_log_and_to_stderr_only_when_verbose() {
    for ranks in [1, 2] {
        for verbose in [false, true] {
            let dir = testing::scratch(
                &format!("cli-progress-{ranks}-{verbose}"),
                &testing::two_circles(&[]),
            );
            let mut args = vec!["run", "scene.toml"];
            if verbose {
                args.push("--verbose");
            }
            let out = testing::depsim(ranks, &dir, &args)
                .bounded_output()
                .expect("mpirun not found: install OpenMPI (scripts/setup.sh)");
            let err = String::from_utf8_lossy(&out.stderr).into_owned();
            assert!(out.status.success(), "{err}");
            // Outputs at t = 0, 0.05 and 0.1 s: three phase lines in the log, once each.
            let log = std::fs::read_to_string(dir.join("out/run.log")).unwrap();
            let logged = log.lines().filter(|l| is_phase_line(l)).count();
            assert_eq!(logged, 3, "{ranks} ranks:\n{log}");
            let shown = err.lines().filter(|l| is_phase_line(l)).count();
            assert_eq!(shown, if verbose { 3 } else { 0 }, "{ranks} ranks:\n{err}");
            // The compact summary ends stderr and the log alike.
            let last = err.lines().last().unwrap_or_default();
            assert!(
                last.contains("s wall: electric") && last.contains("every phase in"),
                "{last}"
            );
            assert_eq!(log.lines().last(), Some(last));
            assert!(err.contains("finished at t = 0.1 s"), "{err}");
            std::fs::remove_dir_all(&dir).unwrap();
        }
    }
}

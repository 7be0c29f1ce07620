//! Damaged checkpoints.
//!
//! - Single-bit flips (every bit of the preamble and the header, one bit in every fifth byte
//!   of the arrays) and every truncation of a checkpoint are found by the checks a restart
//!   makes (`verify_bytes`, on one process).
//! - Bit flips and truncations at random offsets of the newest checkpoint (proptest, fixed
//!   seed), restarted on 1 or 2 ranks: the run warns naming the damaged file, continues from
//!   the checkpoint before it, and ends with the uninterrupted run's trajectories byte for
//!   byte. A flip in the last chunk of the potential, which on 2 ranks only rank 1 reads, is
//!   found there and agreed on by both ranks.
//! - A complete run whose final checkpoint is damaged in its arrays continues from the one
//!   before it (on 1 and 2 ranks), rather than being reported complete.
//! - Every checkpoint damaged: exit code 2, each fault listed, the directory unchanged.
//! - The checksums do not depend on the rank count: a 2-rank run's checkpoints hold the
//!   1-rank run's arrays and sums byte for byte, and verify when read by slab on 3 ranks.
//!
//! `PROPTEST_CASES` overrides the number of random damages (24 by default, about 7 s).

use depsim::io::checkpoint::{self, verify_bytes};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::path::{Path, PathBuf};
use testing::{copy_dir, dir_contents as contents};

/// The test scene to t = 0.15 s, a checkpoint at 0.05, 0.1 and 0.15; no fields or pictures
/// (the restart path reads the same checkpoint either way).
fn scene() -> String {
    testing::two_circles(&[
        ("time.end", "0.15"),
        ("output.fields", "false"),
        ("output.png", "false"),
    ])
}

fn run(ranks: usize, dir: &Path, args: &[&str]) -> (Option<i32>, String) {
    testing::depsim_stderr(ranks, dir, args)
}

/// The uninterrupted run: its directory, and a copy as a run killed after its checkpoint at
/// t = 0.1 s leaves it (the final checkpoint removed), with its two checkpoints.
struct Runs {
    base: PathBuf,
    reference: Vec<u8>,
    cut: PathBuf,
    newest: PathBuf,
    older: PathBuf,
}

fn runs(name: &str) -> Runs {
    let base = testing::scratch(&format!("checkpoint-faults-{name}"), &scene());
    let (code, err) = run(1, &base, &["run", "scene.toml"]);
    assert_eq!(code, Some(0), "{err}");
    let out = base.join("out");
    let reference = std::fs::read(out.join("trajectories.csv")).unwrap();
    let cks = checkpoint::list(&out).unwrap();
    assert_eq!(cks.len(), 3, "{cks:?}");
    let cut = base.join("cut");
    copy_dir(&out, &cut);
    std::fs::remove_file(cut.join(cks[0].file_name().unwrap())).unwrap();
    let name = |p: &PathBuf| cut.join(p.file_name().unwrap());
    Runs {
        reference,
        newest: name(&cks[1]),
        older: name(&cks[2]),
        cut,
        base,
    }
}

#[derive(Debug, Clone, Copy)]
enum Damage {
    Flip { at: usize, bit: u8 },
    Cut { to: usize },
}

fn damaged(bytes: &[u8], d: Damage) -> Vec<u8> {
    match d {
        Damage::Flip { at, bit } => {
            let mut b = bytes.to_vec();
            b[at] ^= 1 << bit;
            b
        }
        Damage::Cut { to } => bytes[..to].to_vec(),
    }
}

#[test]
fn every_flip_and_every_cut_is_found() {
    let r = runs("all");
    let bytes = std::fs::read(&r.newest).unwrap();
    let header = verify_bytes(&bytes).expect("the written checkpoint is intact");
    let end_of_data = header
        .arrays
        .last()
        .map_or(48, |a| a.offset as usize + 8 * a.len());
    let t0 = std::time::Instant::now();
    let mut tried = 0;
    for at in 0..bytes.len() {
        // Every bit of the preamble and the header; in the arrays one byte in 5, each with
        // another bit (5 and 8 coprime: every bit position comes round), as every value's
        // every bit is checked in `cargo test --lib checksum`.
        let bits: Vec<u8> = if at < 48 || at >= end_of_data {
            (0..8).collect()
        } else if at % 5 == 0 {
            vec![(at % 8) as u8]
        } else {
            Vec::new()
        };
        for bit in bits {
            let d = Damage::Flip { at, bit };
            assert!(
                verify_bytes(&damaged(&bytes, d)).is_err(),
                "{d:?} not found"
            );
            tried += 1;
        }
    }
    for to in 0..bytes.len() {
        assert!(verify_bytes(&bytes[..to]).is_err(), "cut to {to} not found");
    }
    eprintln!(
        "{tried} flips and {} cuts of a {}-byte checkpoint, all found, in {:.1} s",
        bytes.len(),
        bytes.len(),
        t0.elapsed().as_secs_f64()
    );
    std::fs::remove_dir_all(r.base).unwrap();
}

fn cases(default: u32) -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// Restarts a copy of the cut run whose newest checkpoint is `d`-damaged, on `ranks`.
fn restart_past(r: &Runs, n: usize, ranks: usize, d: Damage) -> Result<(), TestCaseError> {
    let dir = r.base.join(format!("case{n}"));
    restart_damaged(r, &r.cut, [&r.newest, &r.older], &dir, ranks, d)
}

/// Restarts, on `ranks`, a copy of the run directory `from` (as `dir/out`) whose checkpoint
/// `skipped` is `d`-damaged: the run warns naming it, continues from `used` and ends with
/// the uninterrupted run's trajectories byte for byte.
fn restart_damaged(
    r: &Runs,
    from: &Path,
    [skipped, used]: [&PathBuf; 2],
    dir: &Path,
    ranks: usize,
    d: Damage,
) -> Result<(), TestCaseError> {
    copy_dir(from, &dir.join("out"));
    let bytes = std::fs::read(skipped).unwrap();
    let target = dir.join("out").join(skipped.file_name().unwrap());
    std::fs::write(&target, damaged(&bytes, d)).unwrap();
    let (code, err) = run(ranks, dir, &["run", "--restart", "out"]);
    let name = |p: &PathBuf| format!("out/{}", p.file_name().unwrap().to_str().unwrap());
    prop_assert_eq!(code, Some(0), "{} rank(s), {:?}: {}", ranks, d, err);
    prop_assert!(
        err.contains(&format!("warning: checkpoint {}", name(skipped))),
        "{} rank(s), {:?}: no warning: {}",
        ranks,
        d,
        err
    );
    prop_assert!(
        err.contains(&format!("restarting from {}", name(used))),
        "{} rank(s), {:?}: {}",
        ranks,
        d,
        err
    );
    let traj = std::fs::read(dir.join("out/trajectories.csv")).unwrap();
    prop_assert!(
        traj == r.reference,
        "{} rank(s), {:?}: trajectories differ",
        ranks,
        d
    );
    std::fs::remove_dir_all(dir).unwrap();
    Ok(())
}

/// The offset of the last value of the potential, which on 2 ranks (48 of 96 columns each)
/// rank 1 alone reads.
fn last_of_potential(path: &Path) -> usize {
    let header = checkpoint::verify_file(path).unwrap();
    let phi = header
        .arrays
        .iter()
        .find(|a| a.name == "force.phi")
        .unwrap();
    phi.offset as usize + 8 * phi.len() - 8
}

#[test]
fn a_damaged_checkpoint_is_skipped_and_the_run_is_the_same() {
    let r = runs("random");
    let len = std::fs::read(&r.newest).unwrap().len();
    let last = last_of_potential(&r.newest);
    restart_past(&r, 0, 2, Damage::Flip { at: last, bit: 52 }).unwrap();

    let mut runner = TestRunner::new_with_rng(
        Config {
            cases: cases(24),
            failure_persistence: None,
            max_shrink_iters: 4,
            ..Config::default()
        },
        TestRng::deterministic_rng(RngAlgorithm::ChaCha),
    );
    let damage = prop_oneof![
        3 => (0..len, 0u8..8).prop_map(|(at, bit)| Damage::Flip { at, bit }),
        1 => (0..len).prop_map(|to| Damage::Cut { to }),
    ];
    let n = std::cell::Cell::new(0);
    let t0 = std::time::Instant::now();
    runner
        .run(&(1usize..=2, damage), |(ranks, d)| {
            n.set(n.get() + 1);
            restart_past(&r, n.get(), ranks, d)
        })
        .unwrap();
    eprintln!(
        "{} damaged restarts, each the uninterrupted run, in {:.1} s",
        n.get(),
        t0.elapsed().as_secs_f64()
    );
    std::fs::remove_dir_all(r.base).unwrap();
}

/// A complete run whose final checkpoint is damaged in its arrays (its header intact, at the
/// scene's end) is not "already complete": the final checkpoint is skipped with a warning and
/// the run continues from the one before, to the same trajectories.
#[test]
fn a_complete_run_with_a_damaged_final_checkpoint_continues_from_the_one_before() {
    let r = runs("complete");
    let out = r.base.join("out");
    let cks = checkpoint::list(&out).unwrap();
    let last = last_of_potential(&cks[0]);
    for (n, ranks, d) in [
        (0, 1, Damage::Flip { at: last, bit: 52 }),
        (1, 2, Damage::Flip { at: last, bit: 52 }),
        (2, 2, Damage::Flip { at: 48, bit: 0 }),
    ] {
        let dir = r.base.join(format!("complete{n}"));
        restart_damaged(&r, &out, [&cks[0], &cks[1]], &dir, ranks, d).unwrap();
    }
    std::fs::remove_dir_all(r.base).unwrap();
}

#[test]
fn with_every_checkpoint_damaged_nothing_is_written() {
    let r = runs("none");
    for (ranks, d) in [
        (
            1,
            [Damage::Cut { to: 1000 }, Damage::Flip { at: 40000, bit: 3 }],
        ),
        (
            2,
            [
                Damage::Flip { at: 7, bit: 0 },
                Damage::Flip { at: 60000, bit: 7 },
            ],
        ),
    ] {
        let dir = r.base.join(format!("none{ranks}"));
        copy_dir(&r.cut, &dir.join("out"));
        for (p, d) in [&r.newest, &r.older].into_iter().zip(d) {
            let target = dir.join("out").join(p.file_name().unwrap());
            std::fs::write(&target, damaged(&std::fs::read(p).unwrap(), d)).unwrap();
        }
        let before = contents(&dir.join("out"));
        let (code, err) = run(ranks, &dir, &["run", "--restart", "out"]);
        assert_eq!(code, Some(2), "{ranks} rank(s): {err}");
        assert!(
            err.contains("no intact checkpoint in out (2 tried)"),
            "{err}"
        );
        assert!(
            err.contains("truncated") || err.contains("not a depsim checkpoint"),
            "{err}"
        );
        assert!(err.contains("checksum mismatch"), "{err}");
        assert!(
            contents(&dir.join("out")) == before,
            "{ranks} rank(s): a refused restart changed the run directory"
        );
    }
    std::fs::remove_dir_all(r.base).unwrap();
}

/// The same run on 2 ranks writes checkpoints whose arrays and chunk sums are those of the
/// 1-rank run's, byte for byte (only the `ranks` field of the header differs); the 2-rank
/// checkpoint read by slab on 3 ranks verifies and continues to the same trajectories.
#[test]
fn checksums_do_not_depend_on_the_rank_count() {
    let r = runs("ranks");
    let two = r.base.join("two");
    std::fs::create_dir_all(&two).unwrap();
    std::fs::write(two.join("scene.toml"), scene()).unwrap();
    let (code, err) = run(2, &two, &["run", "scene.toml"]);
    assert_eq!(code, Some(0), "{err}");
    let one_cks = checkpoint::list(&r.base.join("out")).unwrap();
    let two_cks = checkpoint::list(&two.join("out")).unwrap();
    assert_eq!(one_cks.len(), two_cks.len());
    for (a, b) in one_cks.iter().zip(&two_cks) {
        let (ha, hb) = (
            checkpoint::verify_file(a).unwrap(),
            checkpoint::verify_file(b).unwrap(),
        );
        assert_eq!((ha.ranks, hb.ranks), (1, 2));
        assert_eq!(ha.arrays, hb.arrays, "{}: array entries", b.display());
        assert_eq!(ha.replicated, hb.replicated);
        let end = ha
            .arrays
            .last()
            .map_or(48, |e| e.offset as usize + 8 * e.len());
        let (ba, bb) = (std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
        assert!(ba[48..end] == bb[48..end], "{}: array bytes", b.display());
    }
    // Cut after the 0.1 s checkpoint, continued on 3 ranks (32 of the 96 columns each).
    std::fs::remove_file(&two_cks[0]).unwrap();
    let (code, err) = run(3, &two, &["run", "--restart", "out"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        std::fs::read(two.join("out/trajectories.csv")).unwrap() == r.reference,
        "the 3-rank continuation of the 2-rank run differs from the 1-rank run"
    );
    std::fs::remove_dir_all(r.base).unwrap();
}

//! `depsim run --restart` on a bad checkpoint: a truncated file, or one written for another
//! scene, is refused with a message naming the problem, and nothing in the run directory is
//! changed.

use testing::Bounded;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The test scene (tests/inputs/two_circles.toml).
fn scene() -> String {
    testing::TWO_CIRCLES.to_string()
}

fn depsim(dir: &Path, args: &[&str]) -> (Option<i32>, String) {
    let out = testing::depsim(1, dir, args).bounded_output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Every file of the run directory with its bytes.
fn contents(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let p = e.unwrap().path();
            let b = std::fs::read(&p).unwrap();
            (p, b)
        })
        .collect()
}

/// `depsim run SCENE --restart out` fails (exit 1) with `needle` in its message and leaves
/// every file of `out` as it was.
fn refused(dir: &Path, scene: &str, needle: &str) {
    let out = dir.join("out");
    let before = contents(&out);
    let (code, err) = depsim(dir, &["run", scene, "--restart", "out"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains(needle), "{err}");
    assert!(
        contents(&out) == before,
        "a refused restart changed the run directory"
    );
}

#[test]
fn bad_checkpoints_are_refused_and_nothing_is_touched() {
    let dir = testing::scratch("restart-errors", &scene());
    let (code, err) = depsim(&dir, &["run", "scene.toml"]);
    assert_eq!(code, Some(0), "{err}");
    let out = dir.join("out");
    let mut cks: Vec<PathBuf> = contents(&out)
        .into_keys()
        .filter(|p| {
            p.file_name()
                .unwrap()
                .to_str()
                .unwrap()
                .starts_with("checkpoint_")
        })
        .collect();
    cks.sort();
    let newest = cks.last().expect("a checkpoint").clone();

    // Another scene (the end time changed): refused, nothing written.
    std::fs::write(
        dir.join("other.toml"),
        testing::two_circles(&[("time.end", "0.2")]),
    )
    .unwrap();
    refused(&dir, "other.toml", "written for a different scene");

    // The newest checkpoint cut short (as by a full disk): refused, nothing written.
    let bytes = std::fs::read(&newest).unwrap();
    std::fs::write(&newest, &bytes[..bytes.len() / 2]).unwrap();
    refused(&dir, "scene.toml", "truncated");
}

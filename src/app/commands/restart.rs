//! `depsim run --restart DIR`: the checkpoint a run continues from, and the scene it runs.
//!
//! ```text
//!   checkpoints of DIR, newest first ──▶ open: preamble, header verified ────┐ fails: warn,
//!     load this rank's slabs of the checkpoint's grid, every chunk verified  ┘ try the next
//!     scene = the one given, or the checkpoint's own text
//!     same physics and discretisation? (scene::compare)  no ─▶ exit 2, key named
//!     not yet at its end?                                 no ─▶ exit 2
//!   none intact ─▶ exit 2, every fault listed, nothing written
//! ```
//!
//! Every step is collective and agreed, so every rank takes the same checkpoint or none.
//! Nothing in DIR is written before a checkpoint has been chosen.

use super::slab_grid;
use crate::app::log::Log;
use crate::dynamics::time_loop::check_restart;
use crate::io::checkpoint::{list_agreed, Checkpoint, CheckpointFile};
use crate::scene::compare::restart_changes;
use crate::scene::{Limits, Scene, SceneError, SceneErrors};
use decomposition::Comm;
use std::path::{Path, PathBuf};

/// The checkpoint a run restarts from, read and verified on this rank.
#[derive(Debug)]
pub struct Restart {
    /// The run's directory.
    pub dir: PathBuf,
    pub checkpoint: Checkpoint,
}

fn refused(source: &str, key: &str, message: impl Into<String>) -> SceneErrors {
    SceneErrors {
        source: source.to_string(),
        errors: vec![SceneError::new(key, None, message)],
    }
}

/// Chooses the newest intact checkpoint of `dir` and the scene to run: `given`, which must
/// agree with the checkpoint's scene on everything but `[time] end` and `[output]`, or the
/// checkpoint's own. Collective. Every refusal is bad input (exit code 2).
pub fn select(
    dir: &Path,
    given: Option<Scene>,
    comm: &Comm,
    limits: &Limits,
    log: &Log,
) -> Result<(Scene, Restart), SceneErrors> {
    let source = format!("--restart {}", dir.display());
    let paths = list_agreed(comm, dir).map_err(|e| refused(&source, "", e.to_string()))?;
    if paths.is_empty() {
        return Err(refused(
            &source,
            "",
            format!("no checkpoint_*.bin in {}", dir.display()),
        ));
    }
    let mut faults = Vec::new();
    for path in &paths {
        let skip = |reason: String, faults: &mut Vec<String>| {
            log.warn(format_args!("{reason}; trying an older checkpoint"));
            faults.push(reason);
        };
        let file = match CheckpointFile::open(comm, path) {
            Ok(f) => f,
            Err(e) => {
                skip(e.to_string(), &mut faults);
                continue;
            }
        };
        // The checkpoint is verified completely (every array, read by the slabs of its own
        // scene's grid) before anything is decided from it: a damaged one is skipped, even
        // when its header says the run is complete or names another scene.
        let own = format!("the scene stored in {}", path.display());
        let before = match Scene::from_toml(&file.header().scene, &own, limits) {
            Ok(s) => s,
            Err(e) => {
                file.close();
                return Err(e);
            }
        };
        let slab = match slab_grid(&before, comm) {
            Ok(s) => s,
            Err(e) => {
                file.close();
                return Err(refused(&own, "domain.cells", e.to_string()));
            }
        };
        let ck = match file.load(comm, &slab.partition) {
            Ok(ck) => ck,
            Err(e) => {
                skip(e.to_string(), &mut faults);
                continue;
            }
        };
        let scene = given.clone().unwrap_or_else(|| before.clone());
        match restart_changes(&before, &scene, limits) {
            Ok(changes) if changes.is_empty() => {}
            Ok(changes) => {
                return Err(SceneErrors {
                    source: scene.source.clone(),
                    errors: changes
                        .into_iter()
                        .map(|c| SceneError::new(c.key.clone(), None, c.to_string()))
                        .collect(),
                });
            }
            Err(e) => return Err(refused(&scene.source, "", e)),
        }
        if ck.header.time >= scene.time.end {
            return Err(refused(
                &scene.source,
                "time.end",
                format!(
                    "the run is already complete: its newest intact checkpoint is at t = {} s, \
                     the scene ends at {} s; extend [time] end to go on",
                    crate::app::log::seconds(ck.header.time),
                    scene.time.end
                ),
            ));
        }
        match check_restart(&ck, scene.particles.len(), scene.time.end) {
            Ok(()) => {
                log.info(format_args!("restarting from {}", path.display()));
                return Ok((
                    scene,
                    Restart {
                        dir: dir.to_path_buf(),
                        checkpoint: ck,
                    },
                ));
            }
            Err(e) => skip(format!("checkpoint {}: {e}", path.display()), &mut faults),
        }
    }
    let mut errors: Vec<SceneError> = faults
        .into_iter()
        .map(|f| SceneError::new("", None, f))
        .collect();
    errors.push(SceneError::new(
        "",
        None,
        format!(
            "no intact checkpoint in {} ({} tried); nothing was written",
            dir.display(),
            paths.len()
        ),
    ));
    Err(SceneErrors { source, errors })
}

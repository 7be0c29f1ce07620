//! `depsim check SCENE [--ranks N]`: the scene is valid; what it holds, in one line.

use crate::scene::{Limits, Scene};
use std::fmt;

/// The line `depsim check` prints for a valid scene.
pub struct CheckReport<'a> {
    pub scene: &'a Scene,
    pub limits: &'a Limits,
}

impl fmt::Display for CheckReport<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (scene, ranks) = (self.scene, self.limits.ranks);
        let g = &scene.grid;
        let gap = scene.min_gap().map_or(String::new(), |d| {
            format!(", closest surface gap {:.4} µm", d * 1e6)
        });
        let n = scene.particles.len();
        write!(
            f,
            "ok: {}: {} x {} µm, {} x {} cells of {:.4} µm, {n} particle{}{gap}; valid for {ranks} rank{}",
            scene.source,
            g.width * 1e6,
            g.height * 1e6,
            g.nx,
            g.ny,
            g.h * 1e6,
            if n == 1 { "" } else { "s" },
            if ranks == 1 { "" } else { "s" },
        )
    }
}

//! Reading back what a snapshot holds, to continue a series after a restart.
//!
//! [`read_layout`] rebuilds the [`SnapshotLayout`] of a finished file from its own metadata
//! (root attributes, `/fields` and `/markers` name lists, dataset shapes), so that a resumed
//! [`super::OutputSeries`] writes the same `fields.xmf` as an uninterrupted run.

use super::error::{Hdf5Context, OutputError};
use super::snapshot::SnapshotLayout;
use decomposition::Stagger;
use hdf5::types::VarLenUnicode;
use std::path::Path;

fn names(group: &hdf5::Group) -> Result<Vec<String>, OutputError> {
    let s: VarLenUnicode = group
        .attr("names")
        .and_then(|a| a.read_scalar())
        .ctx(|| format!("reading the name list of {}", group.name()))?;
    Ok(s.as_str()
        .split(',')
        .filter(|n| !n.is_empty())
        .map(str::to_string)
        .collect())
}

/// The layout of the snapshot file at `path` (opened read-only by the calling process).
pub fn read_layout(path: &Path) -> Result<SnapshotLayout, OutputError> {
    let what = || format!("reading {}", path.display());
    let file = hdf5::File::open(path).ctx(what)?;
    let time: f64 = file.attr("time").and_then(|a| a.read_scalar()).ctx(what)?;
    let nx: u64 = file.attr("nx").and_then(|a| a.read_scalar()).ctx(what)?;
    let ny: u64 = file.attr("ny").and_then(|a| a.read_scalar()).ctx(what)?;
    let fields_group = file.group("fields").ctx(what)?;
    let mut fields = Vec::new();
    for name in names(&fields_group)? {
        let ds = fields_group.dataset(&name).ctx(what)?;
        let s: VarLenUnicode = ds.attr("stagger").and_then(|a| a.read_scalar()).ctx(what)?;
        let stagger = match s.as_str() {
            "cell" => Stagger::Cell,
            "face_x" => Stagger::FaceX,
            "face_y" => Stagger::FaceY,
            other => {
                return Err(OutputError::invalid(format!(
                    "{}: field {name} has unknown staggering {other:?}",
                    path.display()
                )))
            }
        };
        let shape = ds.shape();
        if shape.len() != 2 {
            return Err(OutputError::invalid(format!(
                "{}: field {name} is not two-dimensional",
                path.display()
            )));
        }
        fields.push((name, stagger, [shape[0], shape[1]]));
    }
    let particles = file
        .dataset("particles/angle")
        .map(|d| d.shape()[0])
        .ctx(what)?;
    let (mut markers, mut marker_quantities) = (0, Vec::new());
    if file.link_exists("markers") {
        let g = file.group("markers").ctx(what)?;
        markers = g.dataset("id").map(|d| d.shape()[0]).ctx(what)?;
        for name in names(&g)? {
            let shape = g.dataset(&name).map(|d| d.shape()).ctx(what)?;
            marker_quantities.push((name, shape.get(1).copied().unwrap_or(1)));
        }
    }
    Ok(SnapshotLayout {
        time,
        nx: nx as usize,
        ny: ny as usize,
        fields,
        particles,
        markers,
        marker_quantities,
    })
}

//! One output time: fields, particle states and boundary markers in one HDF5 file.
//!
//! Layout (shapes row-major, slowest axis first; SI units):
//!
//! ```text
//! /                     attrs: depsim_version, scene, time [s], step, width, height [m],
//!                              nx, ny (cells), h [m]
//! /grid/x_nodes [nx+1]  cell corners in x, m       /grid/x_centers [nx]  cell centres in x
//! /grid/y_nodes [ny+1]                             /grid/y_centers [ny]
//! /fields               attr names: the field names in written order, comma-separated
//! /fields/NAME  [ny_points, nx_points]   x fastest; attrs: stagger, unit, origin, spacing,
//!                                         periodic_x
//!     cell   : [ny,   nx  ] at (x_centers, y_centers)
//!     face_x : [ny,   nx+1] at (x_nodes,   y_centers)   ([ny, nx] when periodic in x)
//!     face_y : [ny+1, nx  ] at (x_centers, y_nodes)
//! /particles/center [n,2] m, angle [n] rad, velocity [n,2] m/s, angular_velocity [n] rad/s,
//!            force [n,2] N/m, torque [n] N m/m          (scene order)
//! /markers/id [N] (ascending), position [N,2] m, NAME [N] or [N,k]  (caller's quantities;
//!            attr names: their names in written order)
//! /run                  attrs: ranks, written_unix_time   (differs between runs; exclude it
//!                              when comparing: `h5diff --exclude-path /run a.h5 b.h5`)
//! ```
//!
//! Each rank writes its own column block of every field; particle arrays are replicated and
//! written by rank 0; markers are gathered, sorted by global id and written by rank 0, so
//! the file does not depend on which rank owned which marker.

use super::error::OutputError;
use super::h5file::{check_name, Attributes, ParallelFile};
use super::markers::MarkerData;
use crate::grid::Grid;
use crate::physics::motion::{BodyState, Evaluation};
use decomposition::{Comm, Field, Stagger};
use std::path::Path;

/// The run's description, written into every file.
#[derive(Debug, Clone, PartialEq)]
pub struct RunInfo {
    /// The scene file's text, verbatim.
    pub scene: String,
    pub version: String,
}

impl RunInfo {
    pub fn new(scene: impl Into<String>) -> Self {
        Self {
            scene: scene.into(),
            version: env!("CARGO_PKG_VERSION").to_string(),
        }
    }
}

/// A named field with its unit.
#[derive(Debug, Clone, Copy)]
pub struct FieldData<'a> {
    pub name: &'a str,
    pub unit: &'a str,
    pub field: &'a Field,
}

impl<'a> FieldData<'a> {
    pub fn new(name: &'a str, unit: &'a str, field: &'a Field) -> Self {
        Self { name, unit, field }
    }
}

/// One particle's state, replicated on every rank (SI, per metre of depth).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ParticleRecord {
    pub center: [f64; 2],
    pub angle: f64,
    pub velocity: [f64; 2],
    pub angular_velocity: f64,
    pub force: [f64; 2],
    pub torque: f64,
}

impl ParticleRecord {
    /// The record of a particle's state and its evaluation (what the run loop holds).
    pub fn new(state: &BodyState, eval: &Evaluation) -> Self {
        Self {
            center: state.center,
            angle: state.angle,
            velocity: eval.velocity,
            angular_velocity: eval.angular_velocity,
            force: eval.force,
            torque: eval.torque,
        }
    }

    /// Records of all particles, in scene order.
    pub fn all(states: &[BodyState], evals: &[Evaluation]) -> Vec<Self> {
        states
            .iter()
            .zip(evals)
            .map(|(s, e)| Self::new(s, e))
            .collect()
    }
}

/// Everything written at one output time.
#[derive(Debug, Clone, Copy)]
pub struct Snapshot<'a> {
    pub time: f64,
    pub step: u64,
    pub fields: &'a [FieldData<'a>],
    pub particles: &'a [ParticleRecord],
    pub markers: Option<&'a MarkerData<'a>>,
}

/// What a file holds, for the XDMF description.
#[derive(Debug, Clone, PartialEq)]
pub struct SnapshotLayout {
    pub time: f64,
    pub nx: usize,
    pub ny: usize,
    /// `(name, stagger, [ny_points, nx_points])` in the order written.
    pub fields: Vec<(String, Stagger, [usize; 2])>,
    pub particles: usize,
    pub markers: usize,
    /// `(name, components)` of the marker quantities.
    pub marker_quantities: Vec<(String, usize)>,
}

/// Name of a staggering in files.
pub fn stagger_name(s: Stagger) -> &'static str {
    match s {
        Stagger::Cell => "cell",
        Stagger::FaceX => "face_x",
        Stagger::FaceY => "face_y",
    }
}

/// Checks a field against the grid and the communicator; returns its `[ny, nx]` points.
fn check_field(grid: &Grid, comm: &Comm, f: &FieldData) -> Result<[usize; 2], OutputError> {
    check_name("field", f.name)?;
    let l = f.field.layout();
    let (nx, ny) = match l.stagger {
        Stagger::Cell => (grid.nx, grid.ny),
        Stagger::FaceX => (grid.nx + usize::from(!l.periodic_x), grid.ny),
        Stagger::FaceY => (grid.nx, grid.ny + 1),
    };
    if (l.nx, l.ny) != (nx, ny) {
        return Err(OutputError::invalid(format!(
            "field {} ({}) has {} x {} points, the {} x {} grid needs {nx} x {ny}",
            f.name,
            stagger_name(l.stagger),
            l.nx,
            l.ny,
            grid.nx,
            grid.ny
        )));
    }
    if l.ranks() != comm.size() || l.rank != comm.rank() {
        return Err(OutputError::invalid(format!(
            "field {} is laid out for rank {} of {}, but this is rank {} of {}",
            f.name,
            l.rank,
            l.ranks(),
            comm.rank(),
            comm.size()
        )));
    }
    Ok([ny, nx])
}

/// Writes `snap` collectively to `path` (atomically, see [`ParallelFile`]).
pub fn write_snapshot(
    comm: &Comm,
    path: &Path,
    grid: &Grid,
    run: &RunInfo,
    snap: &Snapshot,
) -> Result<SnapshotLayout, OutputError> {
    // Validate before the first collective call, identically on every rank.
    let mut layout = SnapshotLayout {
        time: snap.time,
        nx: grid.nx,
        ny: grid.ny,
        fields: Vec::new(),
        particles: snap.particles.len(),
        markers: 0,
        marker_quantities: Vec::new(),
    };
    let checked: Result<(), OutputError> = (|| {
        for f in snap.fields {
            let shape = check_field(grid, comm, f)?;
            if layout.fields.iter().any(|(n, _, _)| n == f.name) {
                return Err(OutputError::invalid(format!(
                    "field {} given twice",
                    f.name
                )));
            }
            layout
                .fields
                .push((f.name.to_string(), f.field.layout().stagger, shape));
        }
        Ok(())
    })();
    comm.agree(checked, || {
        OutputError::OtherRank("checking the fields to write".into())
    })?;
    let markers = match snap.markers {
        Some(m) => Some(super::markers::gather(comm, m)?),
        None => None,
    };
    if let Some(m) = &markers {
        layout.markers = m.count;
        layout.marker_quantities = m.quantities.iter().map(|q| (q.0.clone(), q.2)).collect();
    }

    let file = ParallelFile::create(comm, path)?;
    let root = file.root();
    root.attr_str("depsim_version", &run.version)?;
    root.attr_str("scene", &run.scene)?;
    root.attr_f64("time", snap.time)?;
    root.attr_u64("step", snap.step)?;
    root.attr_f64("width", grid.width)?;
    root.attr_f64("height", grid.height)?;
    root.attr_u64("nx", grid.nx as u64)?;
    root.attr_u64("ny", grid.ny as u64)?;
    root.attr_f64("h", grid.h)?;
    root.attr_str("length_unit", "m")?;
    {
        let run_group = file.group(root, "run")?;
        run_group.attr_u64("ranks", comm.size() as u64)?;
        let now = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_secs())
            .unwrap_or(0);
        // Rank 0's clock, so the attribute is identical on all ranks as HDF5 requires.
        let now = u64::from_le_bytes(
            comm.broadcast_bytes(0, &now.to_le_bytes())
                .try_into()
                .unwrap_or([0; 8]),
        );
        run_group.attr_u64("written_unix_time", now)?;
    }
    write_grid(&file, grid)?;
    {
        let g = file.group(root, "fields")?;
        // HDF5 lists members alphabetically; the written order is kept here for readers.
        let names: Vec<&str> = snap.fields.iter().map(|f| f.name).collect();
        g.attr_str("names", &names.join(","))?;
        for (f, (_, _, shape)) in snap.fields.iter().zip(&layout.fields) {
            write_field(&file, &g, grid, f, *shape)?;
        }
    }
    write_particles(&file, snap.particles)?;
    if let Some(m) = &markers {
        super::markers::write(&file, m)?;
    }
    file.finish()?;
    Ok(layout)
}

fn write_grid(file: &ParallelFile, grid: &Grid) -> Result<(), OutputError> {
    let g = file.group(file.root(), "grid")?;
    let h = grid.h;
    let nodes = |n: usize| (0..=n).map(|i| i as f64 * h).collect::<Vec<_>>();
    let centers = |n: usize| (0..n).map(|i| (i as f64 + 0.5) * h).collect::<Vec<_>>();
    for (name, v) in [
        ("x_nodes", nodes(grid.nx)),
        ("y_nodes", nodes(grid.ny)),
        ("x_centers", centers(grid.nx)),
        ("y_centers", centers(grid.ny)),
    ] {
        let ds = file.replicated(&g, name, &[v.len()], &v)?;
        ds.attr_str("unit", "m")?;
    }
    Ok(())
}

/// Writes this rank's columns of `f` as the block `[0..ny, x0..x1]` of `[ny, nx]`.
fn write_field(
    file: &ParallelFile,
    group: &hdf5::Group,
    grid: &Grid,
    f: &FieldData,
    shape: [usize; 2],
) -> Result<(), OutputError> {
    let l = f.field.layout();
    let ds = file.dataset::<f64>(group, f.name, &shape)?;
    let h = grid.h;
    let origin = match l.stagger {
        Stagger::Cell => [0.5 * h, 0.5 * h],
        Stagger::FaceX => [0.0, 0.5 * h],
        Stagger::FaceY => [0.5 * h, 0.0],
    };
    ds.attr_str("stagger", stagger_name(l.stagger))?;
    ds.attr_str("unit", f.unit)?;
    ds.attr_f64s("origin", &origin)?;
    ds.attr_f64s("spacing", &[h, h])?;
    ds.attr_u64("periodic_x", u64::from(l.periodic_x))?;
    let owned = f.field.owned_x();
    let (ny, lnx, g) = (shape[0], owned.len(), l.ghost);
    // Column-major slab -> row-major [ny, local_nx] block.
    let mut buf = vec![0.0; ny * lnx];
    for (c, i) in owned.clone().enumerate() {
        let col = &f.field.column(i as isize)[g..g + ny];
        for (j, &v) in col.iter().enumerate() {
            buf[j * lnx + c] = v;
        }
    }
    file.write_block(&ds, &[0, owned.start], &[ny, lnx], &buf)
}

fn write_particles(file: &ParallelFile, p: &[ParticleRecord]) -> Result<(), OutputError> {
    let g = file.group(file.root(), "particles")?;
    let n = p.len();
    let pairs = |f: fn(&ParticleRecord) -> [f64; 2]| p.iter().flat_map(f).collect::<Vec<_>>();
    let singles = |f: fn(&ParticleRecord) -> f64| p.iter().map(f).collect::<Vec<_>>();
    let columns: [(&str, &str, Vec<f64>, usize); 6] = [
        ("center", "m", pairs(|r| r.center), 2),
        ("angle", "rad", singles(|r| r.angle), 1),
        ("velocity", "m/s", pairs(|r| r.velocity), 2),
        (
            "angular_velocity",
            "rad/s",
            singles(|r| r.angular_velocity),
            1,
        ),
        ("force", "N/m", pairs(|r| r.force), 2),
        ("torque", "N m/m", singles(|r| r.torque), 1),
    ];
    for (name, unit, v, k) in columns {
        let shape: Vec<usize> = if k == 1 { vec![n] } else { vec![n, k] };
        let ds = file.replicated(&g, name, &shape, &v)?;
        ds.attr_str("unit", unit)?;
    }
    Ok(())
}

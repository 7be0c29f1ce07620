//! What goes into a checkpoint ([`SaveSet`], each rank's own part of each named array) and
//! what a rank gets back ([`Restored`], its slab of each grid array, the points, the
//! replicated arrays).
//!
//! Names are dotted paths, the owner first (`force.phi`, `mobility.flow.u`, `stepper.…`), so
//! a solver that gains state adds an array without touching the others or the format.

use decomposition::{Comm, Field, Layout};
use std::collections::BTreeMap;
use std::ops::Range;
use std::sync::Arc;

/// Points keyed by global index `0..count`, `components` values each, of which this rank
/// writes `runs` (first index and values; disjoint across ranks, covering every index once).
#[derive(Debug, Clone, PartialEq)]
pub struct PointValues {
    pub count: usize,
    pub components: usize,
    pub runs: Vec<(usize, Vec<f64>)>,
}

impl PointValues {
    /// Points held identically on every rank (`all`, `components` per point): rank `r` of
    /// `P` writes the block `[r·n/P, (r+1)·n/P)`. Points that have an owner (a marker's slab)
    /// write theirs instead; the file does not say which it was.
    pub fn replicated(comm: &Comm, all: &[f64], components: usize) -> Self {
        assert!(components > 0 && all.len() % components == 0);
        let n = all.len() / components;
        let (r, p) = (comm.rank(), comm.size());
        let (lo, hi) = (r * n / p, (r + 1) * n / p);
        let runs = if hi > lo {
            vec![(lo, all[lo * components..hi * components].to_vec())]
        } else {
            Vec::new()
        };
        Self {
            count: n,
            components,
            runs,
        }
    }
}

/// One named array of a [`SaveSet`].
#[derive(Debug, Clone)]
pub enum Saved<'a> {
    /// Small and the same on every rank: kept in the header.
    Replicated(Vec<f64>),
    /// A grid field: each rank writes its owned columns.
    Grid(&'a Field),
    /// Per-point values: each rank writes the points it owns.
    Points(PointValues),
}

/// The named arrays of one checkpoint, as one rank holds them.
#[derive(Debug, Clone, Default)]
pub struct SaveSet<'a> {
    pub(super) entries: Vec<(String, Saved<'a>)>,
}

impl<'a> SaveSet<'a> {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn push(&mut self, name: impl Into<String>, saved: Saved<'a>) {
        self.entries.push((name.into(), saved));
    }

    /// Adds `entries` under `prefix` (`force.` + `phi`).
    pub fn extend_prefixed(&mut self, prefix: &str, entries: Vec<(String, Saved<'a>)>) {
        for (n, s) in entries {
            self.entries.push((format!("{prefix}{n}"), s));
        }
    }

    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.entries.iter().map(|(n, _)| n.as_str())
    }
}

/// This rank's slab of a grid array: the x-point columns `columns` of `shape = [nx, ny]`
/// points, x-major.
#[derive(Debug, Clone, PartialEq)]
pub struct SlabValues {
    pub shape: [usize; 2],
    pub columns: Range<usize>,
    pub values: Vec<f64>,
}

impl SlabValues {
    /// The slab as a field of `layout` (ghosts zero; fill the halo before use). The layout
    /// must be the one the slab was read for: same global shape, same owned columns.
    pub fn to_field(&self, name: &str, layout: Arc<Layout>) -> Result<Field, String> {
        if [layout.nx, layout.ny] != self.shape || layout.owned_x() != self.columns {
            return Err(format!(
                "checkpoint array {name} holds columns {:?} of {}x{} points; the solver needs \
                 columns {:?} of {}x{}",
                self.columns,
                self.shape[0],
                self.shape[1],
                layout.owned_x(),
                layout.nx,
                layout.ny
            ));
        }
        let mut f = Field::zeros(layout);
        f.set_owned_values(&self.values);
        Ok(f)
    }
}

/// What a rank read back from a checkpoint, every value verified.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Restored {
    pub(super) replicated: BTreeMap<String, Vec<f64>>,
    pub(super) grids: BTreeMap<String, SlabValues>,
    /// Every point of each point array (`components`, values), as the solvers hold them
    /// today (replicated).
    pub(super) points: BTreeMap<String, (usize, Vec<f64>)>,
}

impl Restored {
    /// The arrays whose names start with `prefix`, named without it.
    pub fn scope<'r>(&'r self, prefix: &str) -> Scope<'r> {
        Scope {
            all: self,
            prefix: prefix.to_string(),
        }
    }
}

/// The arrays of one owner (a solver) in a [`Restored`].
#[derive(Debug, Clone)]
pub struct Scope<'r> {
    all: &'r Restored,
    prefix: String,
}

impl<'r> Scope<'r> {
    fn key(&self, name: &str) -> String {
        format!("{}{name}", self.prefix)
    }

    pub fn replicated(&self, name: &str) -> Option<&'r [f64]> {
        self.all.replicated.get(&self.key(name)).map(Vec::as_slice)
    }

    pub fn grid(&self, name: &str) -> Option<&'r SlabValues> {
        self.all.grids.get(&self.key(name))
    }

    /// All points of `name`: (components, values).
    pub fn points(&self, name: &str) -> Option<(usize, &'r [f64])> {
        self.all
            .points
            .get(&self.key(name))
            .map(|(c, v)| (*c, v.as_slice()))
    }

    /// A narrower scope (`mobility.` then `flow.`).
    pub fn scope(&self, prefix: &str) -> Scope<'r> {
        Scope {
            all: self.all,
            prefix: self.key(prefix),
        }
    }

    /// Whether any array of this scope is present.
    pub fn is_empty(&self) -> bool {
        let p = &self.prefix;
        !(self.all.replicated.keys().any(|k| k.starts_with(p))
            || self.all.grids.keys().any(|k| k.starts_with(p))
            || self.all.points.keys().any(|k| k.starts_with(p)))
    }
}

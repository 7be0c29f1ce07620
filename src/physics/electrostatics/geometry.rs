//! Per-solve interface geometry: control points, region labels, crossings and the
//! jump-aware fits owned by this rank, with the checks that reject unresolvable scenes.
//!
//! A control point belongs to the rank whose slab holds its column, a particle to the rank
//! whose slab holds its centre ([`InterfaceGeometry::owners`]). A rank *reads* a particle
//! when it owns it or when the particle's bounding box widened by [`READ_MARGIN`] cells
//! reaches its slab; only readers build the particle's curve data ([`ControlPoints`]), so
//! no rank holds the curves of particles far from its slab. The control-point counts per
//! particle (from the perimeters) stay on every rank, and so do the owners: a rank that
//! does not read a particle names its owner, which reads it and can name the owner of
//! each of its control points ([`InterfaceGeometry::control_owner`]).

use super::jumps::JumpLayout;
use super::ElectricError;
use crate::grid::SlabGrid;
use crate::operators::iim::{ControlPoints, Crossings, InterfaceFit, LocalFit, Regions};
use crate::physics::Particle;
use decomposition::{Comm, Layout, Partition};

/// Cells beyond a particle's bounding disc within which a rank still reads it. Of particle
/// k's curve a rank touches: the fits at the control points in its columns (on the
/// boundary, so inside the bounding box); the crossings of its owned cells with their
/// neighbours (on the boundary, at most one cell outside its columns), their Lagrange nodes
/// and the nodes' ±2 neighbours for `dq/dt` (found by index along the read curve, wherever
/// they lie); and the ghost jumps of those points, named by the curve it reads. The fits
/// (radius 2.6 cells) and the region labels of the ghost layer ([`super::GHOST`] = 5
/// columns) read the grid and the particles' shapes, not their curves. So one cell would
/// do; 8 (the ghost layer and the fit radius, rounded up) leaves room for any stencil that
/// reaches farther and costs only the curves of particles within 8 cells of a slab.
pub const READ_MARGIN: f64 = 8.0;

pub struct InterfaceGeometry {
    /// Curve data of the particles this rank reads (`None` for the others).
    controls: Vec<Option<ControlPoints>>,
    /// `offsets[k]..offsets[k + 1]` index particle k's controls in the flat `q`.
    pub offsets: Vec<usize>,
    pub regions: Regions,
    pub crossings: Crossings,
    /// Fits at the control points this rank owns.
    pub fits: Vec<InterfaceFit>,
    /// Owner rank of each particle: the rank whose slab holds its centre. It forms the
    /// particle's sums (force, torque, net charge) from its markers' contributions.
    pub owners: Vec<usize>,
    /// The distribution of `q` over the ranks (owned control points and ghosts).
    pub jumps: JumpLayout,
    partition: Partition,
    h: f64,
    nx: usize,
}

/// Rank-independent owner column of a point.
pub fn owner_column(x: f64, h: f64, nx: usize) -> usize {
    ((x / h).floor().max(0.0) as usize).min(nx - 1)
}

impl InterfaceGeometry {
    /// Control points spaced about `spacing` cells apart on every boundary. Collective.
    pub fn new(
        comm: &Comm,
        slab: &SlabGrid,
        layout: &Layout,
        particles: &[Particle],
        spacing: f64,
    ) -> Result<Self, ElectricError> {
        let g = &slab.grid;
        let h = g.h;
        let gh = layout.ghost as isize;
        let own = layout.owned_x();
        let regions = Regions::new(g, particles, own.start as isize - gh..own.end as isize + gh);
        let crossings = Crossings::new(g, particles, &regions, own.clone());
        let owners: Vec<usize> = particles
            .iter()
            .map(|p| {
                slab.partition
                    .owner(owner_column(p.body.pose.center[0], h, g.nx))
            })
            .collect();
        let me = comm.rank();
        let mut controls = Vec::new();
        let mut offsets = vec![0];
        let mut fits = Vec::new();
        let mut unfit = None;
        for (k, p) in particles.iter().enumerate() {
            let n = crate::geometry::symmetric_count(p.body.shape.perimeter() / (spacing * h), 16);
            offsets.push(offsets.last().unwrap() + n);
            if owners[k] != me && !reaches(p, h, &own) {
                controls.push(None);
                continue;
            }
            let c = ControlPoints::new(p.body.shape.as_ref(), &p.body.frame(), n);
            let zero = vec![0.0; n];
            for m in 0..n {
                let x = c.markers.markers[m].x;
                if !own.contains(&owner_column(x[0], h, g.nx)) {
                    continue;
                }
                let jd = c.at_control(m, &zero, &zero);
                let Some(fit) = LocalFit::new(x, h, &regions, Some((k as u32 + 1, &jd))) else {
                    unfit.get_or_insert(format!(
                        "particle {k}: no least-squares stencil at boundary point {m}; the grid is too coarse"
                    ));
                    continue;
                };
                fits.push(InterfaceFit {
                    particle: k,
                    index: m,
                    fit,
                });
            }
            controls.push(Some(c));
        }
        // Every rank learns of a failure before the collective layout below.
        comm.agree_reason(unfit.map_or(Ok(()), Err))
            .map_err(ElectricError::Input)?;
        let owned = fits.iter().map(|f| (f.particle, f.index)).collect();
        let point_owner = |k: usize, m: usize| {
            let c = controls[k].as_ref().expect("a particle this rank reads");
            slab.partition
                .owner(owner_column(c.markers.markers[m].x[0], h, g.nx))
        };
        let jumps = JumpLayout::new(comm, &controls, &offsets, &crossings, owned, point_owner);
        Ok(Self {
            controls,
            offsets,
            regions,
            crossings,
            fits,
            owners,
            jumps,
            partition: slab.partition.clone(),
            h,
            nx: g.nx,
        })
    }

    /// The particle of control point `id` (a global index, `offsets[k] + m`).
    pub fn particle_of(&self, id: usize) -> usize {
        self.offsets.partition_point(|&o| o <= id) - 1
    }

    /// The rank owning control point `id` (a global index): the rank whose slab holds it;
    /// `None` if this rank does not read its particle (its owner, `owners[particle_of(id)]`,
    /// does).
    pub fn control_owner(&self, id: usize) -> Option<usize> {
        let k = self.particle_of(id);
        let c = self.controls[k].as_ref()?;
        let x = c.markers.markers[id - self.offsets[k]].x[0];
        Some(self.partition.owner(owner_column(x, self.h, self.nx)))
    }

    /// Whether this rank reads particle k (holds its curve data).
    pub fn reads(&self, k: usize) -> bool {
        self.controls[k].is_some()
    }

    /// Particle k's control points; panics unless this rank reads it ([`Self::reads`]).
    pub fn control(&self, k: usize) -> &ControlPoints {
        self.controls[k]
            .as_ref()
            .unwrap_or_else(|| panic!("particle {k} is not read on this rank"))
    }

    /// The curve data by particle (`None` where this rank does not read it).
    pub fn controls(&self) -> &[Option<ControlPoints>] {
        &self.controls
    }

    /// Control points per particle (every particle's, on every rank).
    pub fn counts(&self) -> Vec<usize> {
        self.offsets.windows(2).map(|w| w[1] - w[0]).collect()
    }

    /// `(particles, control points)` whose curve data this rank holds.
    pub fn held(&self) -> (usize, usize) {
        self.controls
            .iter()
            .flatten()
            .fold((0, 0), |(p, n), c| (p + 1, n + c.len()))
    }

    /// Total number of control points.
    pub fn len(&self) -> usize {
        *self.offsets.last().unwrap()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Particle k's slice of a flat per-control vector.
    pub fn split<'a>(&self, v: &'a [f64]) -> Vec<&'a [f64]> {
        self.offsets.windows(2).map(|w| &v[w[0]..w[1]]).collect()
    }

    /// `(q_k, dq_k/dt)` per particle from a flat `q` over all control points (as one rank
    /// holds it, reading every particle; the solver's distributed `q` goes through
    /// [`JumpLayout::expand`]).
    pub fn per_particle(&self, q: &[f64]) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
        let qs: Vec<Vec<f64>> = self.split(q).into_iter().map(|s| s.to_vec()).collect();
        let dq = qs
            .iter()
            .enumerate()
            .map(|(k, qk)| self.control(k).dq_dt(qk))
            .collect();
        (qs, dq)
    }
}

/// Whether particle `p`'s bounding box widened by [`READ_MARGIN`] cells meets the columns
/// `own`.
fn reaches(p: &Particle, h: f64, own: &std::ops::Range<usize>) -> bool {
    let (x, r) = (p.body.pose.center[0], p.body.shape.bounding_radius());
    let lo = ((x - r) / h).floor() - READ_MARGIN;
    let hi = ((x + r) / h).floor() + READ_MARGIN;
    lo < own.end as f64 && hi >= own.start as f64
}

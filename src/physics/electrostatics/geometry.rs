//! Per-solve interface geometry: control points, region labels, crossings and the
//! jump-aware fits owned by this rank, with the checks that reject unresolvable scenes.

use super::jumps::JumpLayout;
use super::ElectricError;
use crate::grid::SlabGrid;
use crate::operators::iim::{ControlPoints, Crossings, InterfaceFit, LocalFit, Regions};
use crate::physics::Particle;
use decomposition::{Comm, Layout, Partition};

pub struct InterfaceGeometry {
    pub controls: Vec<ControlPoints>,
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
        let mut controls = Vec::new();
        let mut offsets = vec![0];
        let mut fits = Vec::new();
        let mut unfit = None;
        for (k, p) in particles.iter().enumerate() {
            let n = crate::geometry::symmetric_count(p.body.shape.perimeter() / (spacing * h), 16);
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
            offsets.push(offsets.last().unwrap() + n);
            controls.push(c);
        }
        // Every rank learns of a failure before the collective layout below.
        comm.agree_reason(unfit.map_or(Ok(()), Err))
            .map_err(ElectricError::Input)?;
        let owned = fits.iter().map(|f| (f.particle, f.index)).collect();
        let point_owner = |k: usize, m: usize| {
            slab.partition
                .owner(owner_column(controls[k].markers.markers[m].x[0], h, g.nx))
        };
        let jumps = JumpLayout::new(comm, &controls, &offsets, &crossings, owned, point_owner);
        let owners = particles
            .iter()
            .map(|p| {
                slab.partition
                    .owner(owner_column(p.body.pose.center[0], h, g.nx))
            })
            .collect();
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

    /// The rank owning control point `id` (a global index, `offsets[k] + m`): the rank
    /// whose slab holds it.
    pub fn control_owner(&self, id: usize) -> usize {
        let k = self.offsets.partition_point(|&o| o <= id) - 1;
        let x = self.controls[k].markers.markers[id - self.offsets[k]].x[0];
        self.partition.owner(owner_column(x, self.h, self.nx))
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
    /// holds it; the solver's distributed `q` goes through [`JumpLayout::expand`]).
    pub fn per_particle(&self, q: &[f64]) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
        let qs: Vec<Vec<f64>> = self.split(q).into_iter().map(|s| s.to_vec()).collect();
        let dq = qs
            .iter()
            .zip(&self.controls)
            .map(|(qk, c)| c.dq_dt(qk))
            .collect();
        (qs, dq)
    }
}

//! Per-solve interface geometry: control points, region labels, crossings and the
//! jump-aware fits owned by this rank, with the checks that reject unresolvable scenes.

use super::ElectricError;
use crate::grid::SlabGrid;
use crate::operators::iim::{ControlPoints, Crossings, InterfaceFit, LocalFit, Regions};
use crate::physics::Particle;
use decomposition::Layout;

pub struct InterfaceGeometry {
    pub controls: Vec<ControlPoints>,
    /// `offsets[k]..offsets[k + 1]` index particle k's controls in the flat `q`.
    pub offsets: Vec<usize>,
    pub regions: Regions,
    pub crossings: Crossings,
    /// Fits at the control points this rank owns.
    pub fits: Vec<InterfaceFit>,
}

/// Rank-independent owner column of a point.
pub fn owner_column(x: f64, h: f64, nx: usize) -> usize {
    ((x / h).floor().max(0.0) as usize).min(nx - 1)
}

impl InterfaceGeometry {
    /// Control points spaced about `spacing` cells apart on every boundary.
    pub fn new(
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
                let fit = LocalFit::new(x, h, &regions, Some((k as u32 + 1, &jd))).ok_or_else(
                    || {
                        ElectricError::Input(format!(
                            "particle {k}: no least-squares stencil at boundary point {m}; the grid is too coarse"
                        ))
                    },
                )?;
                fits.push(InterfaceFit {
                    particle: k,
                    index: m,
                    fit,
                });
            }
            offsets.push(offsets.last().unwrap() + n);
            controls.push(c);
        }
        Ok(Self {
            controls,
            offsets,
            regions,
            crossings,
            fits,
        })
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

    /// `(q_k, dq_k/dt)` per particle.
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

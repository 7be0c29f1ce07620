//! Which region each grid point lies in: 0 for the fluid, `k + 1` inside particle `k`.
//!
//! Labels cover the points a rank stores (owned columns plus ghost columns), so stencils and
//! fits near slab edges see the same labels on every rank. The points are the cell centres
//! `((i + ½) h, (j + ½) h)` of the electric problem, or any MAC staggering
//! `((i + o_x) h, (j + o_y) h)` ([`Regions::staggered`]); on an x-periodic domain the columns
//! are not clipped and a particle is seen through its periodic image nearest each point.

use crate::geometry::{Body, Pose, Vec2};
use crate::grid::Grid;
use std::ops::Range;

#[derive(Debug, Clone)]
pub struct Regions {
    /// Global columns covered.
    pub columns: Range<isize>,
    pub nx: usize,
    /// Rows of points (cells: `ny`; y-faces: `ny + 1`).
    pub ny: usize,
    labels: Vec<u32>,
}

/// The frame of body `p` translated by the multiple of `width` (if periodic) that brings its centre
/// nearest to `x`: the image a point at abscissa `x` sees.
pub fn nearest_image(p: &Body, x: f64, width: Option<f64>) -> Pose {
    let mut f = p.frame();
    if let Some(w) = width {
        f.center[0] += ((x - f.center[0]) / w).round() * w;
    }
    f
}

/// Level set of body `p` at `x` through its nearest periodic image.
pub fn level_set_at(p: &Body, x: Vec2, width: Option<f64>) -> f64 {
    p.shape.level_set(nearest_image(p, x[0], width).to_body(x))
}

impl Regions {
    /// Cell-centre labels of columns `columns` (clipped to the domain), electrodes in x.
    pub fn new(grid: &Grid, bodies: &[impl AsRef<Body>], columns: Range<isize>) -> Self {
        let columns = columns.start.max(0)..columns.end.min(grid.nx as isize);
        Self::staggered(grid, bodies, columns, [0.5, 0.5], grid.ny, false)
    }

    /// Labels of the points `((i + o_x) h, (j + o_y) h)`, `i ∈ columns`, `j < rows`; with
    /// `periodic` the x-axis wraps (columns outside `0..nx` are periodic images).
    pub fn staggered(
        grid: &Grid,
        bodies: &[impl AsRef<Body>],
        columns: Range<isize>,
        offset: Vec2,
        rows: usize,
        periodic: bool,
    ) -> Self {
        let ny = rows;
        let h = grid.h;
        let width = periodic.then_some(grid.width);
        let mut labels = vec![0u32; columns.len() * ny];
        let point = |i: isize, j: isize| [(i as f64 + offset[0]) * h, (j as f64 + offset[1]) * h];
        for (k, p) in bodies.iter().map(AsRef::as_ref).enumerate() {
            let r = p.shape.bounding_radius();
            let c = p.pose.center;
            // The particle's columns, and with periodic x those of its images one width away.
            let shifts: &[f64] = if periodic {
                &[-grid.width, 0.0, grid.width]
            } else {
                &[0.0]
            };
            let lo = |v: f64, o: f64| ((v - r) / h - o - 1.0).floor() as isize;
            let hi = |v: f64, o: f64| ((v + r) / h - o + 1.0).ceil() as isize;
            let j0 = lo(c[1], offset[1]).max(0);
            let j1 = hi(c[1], offset[1]).min(ny as isize - 1);
            for s in shifts {
                let i0 = lo(c[0] + s, offset[0]).max(columns.start);
                let i1 = hi(c[0] + s, offset[0]).min(columns.end - 1);
                for i in i0..=i1 {
                    for j in j0..=j1 {
                        if level_set_at(p, point(i, j), width) < 0.0 {
                            labels[(i - columns.start) as usize * ny + j as usize] = k as u32 + 1;
                        }
                    }
                }
            }
        }
        Self {
            columns,
            nx: grid.nx,
            ny,
            labels,
        }
    }

    /// Label of point `(i, j)`; `None` outside the covered columns or rows.
    #[inline]
    pub fn get(&self, i: isize, j: isize) -> Option<u32> {
        if !self.columns.contains(&i) || j < 0 || j >= self.ny as isize {
            return None;
        }
        Some(self.labels[(i - self.columns.start) as usize * self.ny + j as usize])
    }
}

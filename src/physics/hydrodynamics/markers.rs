//! The multiblob markers a rank needs, regenerated at every solve from the replicated particle
//! state: the rings of the bodies that reach its slab (markers it owns) or whose centre lies in
//! it (bodies it owns). Marker ids are global (body by body, along each ring), and every rank
//! computes them from the bodies' marker counts alone, so no marker list is ever exchanged.

use super::{HydroError, HydroOptions};
use crate::geometry::{symmetric_count, MarkerSet, Vec2};
use crate::grid::SlabGrid;
use crate::operators::ib::{owner_column, MarkerCloud};
use crate::physics::Particle;
use crate::solvers::rigid::distributed::{BodyRing, MarkerLayout};
use decomposition::Comm;

/// This rank's markers and bodies.
pub(super) struct LocalMarkers {
    pub layout: MarkerLayout,
    /// This rank's markers (those it owns), in the layout's order.
    pub cloud: MarkerCloud,
    /// Markers of every body (replicated).
    pub counts: Vec<usize>,
    /// The owner of every body (replicated).
    pub owners: Vec<usize>,
}

/// Markers of a body of `shape` (the count [`MarkerSet::with_spacing`] makes).
fn marker_count(p: &Particle, spacing: f64) -> usize {
    symmetric_count(p.body.shape.perimeter() / spacing, 16)
}

/// Whether any column of `lo..=hi` (cell indices, unwrapped) lies in `mine` modulo `nx`.
fn reaches(lo: isize, hi: isize, nx: usize, mine: &std::ops::Range<usize>) -> bool {
    if hi - lo + 1 >= nx as isize {
        return true;
    }
    let a = lo.rem_euclid(nx as isize) as usize;
    let b = a + (hi - lo) as usize; // inclusive, may exceed nx (wraps)
    let (s, e) = (mine.start, mine.end);
    (a < e && b >= s) || (a < e + nx && b >= s + nx)
}

/// Builds this rank's markers. Collective (a marker outside the channel is reported by every
/// rank, as the lowest such particle and its first such marker).
pub(super) fn local_markers(
    slab: &SlabGrid,
    comm: &Comm,
    options: &HydroOptions,
    particles: &[Particle],
) -> Result<LocalMarkers, HydroError> {
    let (h, height, nx) = (slab.grid.h, slab.grid.height, slab.grid.nx);
    let spacing = options.marker_spacing * h;
    let inset = options.marker_inset * h;
    let me = slab.rank;
    let mine = slab.partition.range(me);
    let counts: Vec<usize> = particles.iter().map(|p| marker_count(p, spacing)).collect();
    let owners: Vec<usize> = particles
        .iter()
        .map(|p| {
            slab.partition
                .owner(owner_column(slab, p.body.pose.center[0]))
        })
        .collect();
    let mut rings = Vec::new();
    let mut positions: Vec<Vec<Vec2>> = Vec::new();
    let mut outside: Option<(usize, f64)> = None;
    let mut offset = 0;
    for (k, p) in particles.iter().enumerate() {
        let c = p.body.pose.center;
        let r = p.body.shape.bounding_radius();
        let (lo, hi) = (((c[0] - r) / h).floor(), ((c[0] + r) / h).floor());
        if owners[k] == me || reaches(lo as isize, hi as isize, nx, &mine) {
            let set = MarkerSet::with_spacing(&*p.body.shape, &p.body.frame(), spacing);
            assert_eq!(set.len(), counts[k], "marker count of particle {k}");
            let mut rel = Vec::with_capacity(set.len());
            let mut pos = Vec::with_capacity(set.len());
            let mut ranks = Vec::with_capacity(set.len());
            for m in &set.markers {
                let x = [m.x[0] - inset * m.normal[0], m.x[1] - inset * m.normal[1]];
                if !(x[1] > 0.0 && x[1] < height) && outside.is_none() {
                    outside = Some((k, x[1]));
                }
                rel.push([(x[0] - c[0]) / h, (x[1] - c[1]) / h]);
                ranks.push(slab.partition.owner(owner_column(slab, x[0])));
                pos.push(x);
            }
            rings.push(BodyRing {
                index: k,
                owner: owners[k],
                offset,
                rel,
                ranks,
            });
            positions.push(pos);
        }
        offset += counts[k];
    }
    // Every rank that built the failing ring found the same first marker.
    let first = comm.min(outside.map_or(f64::INFINITY, |(k, _)| k as f64));
    if first.is_finite() {
        let y = comm.min(outside.map_or(f64::INFINITY, |(k, y)| {
            if k as f64 == first {
                y
            } else {
                f64::INFINITY
            }
        }));
        return Err(HydroError::OutsideChannel {
            particle: first as usize,
            y,
            height,
        });
    }
    let owned: Vec<Vec2> = rings
        .iter()
        .zip(&positions)
        .flat_map(|(ring, pos)| {
            pos.iter()
                .zip(&ring.ranks)
                .filter(|&(_, &r)| r == me)
                .map(|(x, _)| *x)
        })
        .collect();
    let layout = MarkerLayout::new(me, comm.size(), rings);
    debug_assert_eq!(layout.markers(), owned.len());
    Ok(LocalMarkers {
        layout,
        cloud: MarkerCloud::from_owned(slab, owned),
        counts,
        owners,
    })
}

#[cfg(test)]
mod tests {
    use super::reaches;

    #[test]
    fn column_ranges_wrap_around_the_periodic_seam() {
        let nx = 10;
        assert!(reaches(2, 4, nx, &(4..6)));
        assert!(!reaches(2, 3, nx, &(4..6)));
        assert!(reaches(-2, 0, nx, &(8..10)));
        assert!(reaches(-2, 0, nx, &(0..2)));
        assert!(!reaches(-2, -1, nx, &(0..8)));
        assert!(reaches(9, 10, nx, &(0..1)));
        assert!(!reaches(9, 9, nx, &(0..9)));
        assert!(reaches(-30, -20, nx, &(3..4)));
    }
}

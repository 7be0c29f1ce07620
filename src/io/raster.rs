//! A field picture's map resampled to pixels, and its contour segments, computed from any
//! range of cell columns: one rank's slab, or the whole field. The pieces of all slabs,
//! concatenated in column order, are exactly what the whole field gives.
//!
//! ```text
//!   pixel column k (0 ≤ k < w) shows the cell column  i(k) = ⌊x_k / W · nx⌋,
//!        x_k = x0 + (k + 1/2) / w · (x1 − x0)                         (view [x0, x1])
//!   pixel row r (0 at the top)  shows the cell row     j(r) = ⌊y_r / H · ny⌋,
//!        y_r = y0 + (h − r − 1/2) / h · (y1 − y0)
//!   i(k) never decreases with k, so a slab of cell columns shows one run of pixel columns.
//! ```
//!
//! Pixels are coloured where their cell is ([`paint`]), column by column (`w · h` RGB
//! triples, column-major). A contour square between cell centres `(i, j)` and
//! `(i + 1, j + 1)` belongs to the owner of column `i`, which needs column `i + 1` too.

use super::colormap::{viridis, Colormap};
use std::ops::Range;

/// A contour segment, metres.
pub type Segment = [[f64; 2]; 2];

/// How the map's pixels cover the domain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapFrame {
    pub nx: usize,
    pub ny: usize,
    /// Domain size, metres.
    pub width: f64,
    pub height: f64,
    /// The part shown, `[x0, x1, y0, y1]` metres.
    pub view: [f64; 4],
    /// Map size in pixels.
    pub w: usize,
    pub h: usize,
}

impl MapFrame {
    /// The map of `nx x ny` cells over `width x height` metres showing `view` (all of it if
    /// `None`), `map_height` pixels high (at least 100) and as wide as the view's aspect
    /// ratio makes it (at least 100).
    pub fn new(
        [nx, ny]: [usize; 2],
        [width, height]: [f64; 2],
        view: Option<[f64; 4]>,
        map_height: u32,
    ) -> Result<Self, String> {
        if nx == 0 || ny == 0 {
            return Err(format!("no cells to draw ({nx} x {ny})"));
        }
        if !(width > 0.0 && height > 0.0) {
            return Err(format!("domain size {width} x {height} m is not positive"));
        }
        let view = view.unwrap_or([0.0, width, 0.0, height]);
        let [vx0, vx1, vy0, vy1] = view;
        if !(vx1 > vx0 && vy1 > vy0) {
            return Err(format!("view [{vx0}, {vx1}] x [{vy0}, {vy1}] m is empty"));
        }
        let h = map_height.max(100);
        let w = ((h as f64) * (vx1 - vx0) / (vy1 - vy0)).round().max(100.0);
        Ok(Self {
            nx,
            ny,
            width,
            height,
            view,
            w: w as usize,
            h: h as usize,
        })
    }

    /// The cell column shown by pixel column `k`.
    pub fn cell_i(&self, k: usize) -> usize {
        let [vx0, vx1, ..] = self.view;
        let x = vx0 + (k as f64 + 0.5) / self.w as f64 * (vx1 - vx0);
        ((x / self.width * self.nx as f64).max(0.0) as usize).min(self.nx - 1)
    }

    /// The cell row shown by pixel row `r` (row 0 at the top).
    pub fn cell_j(&self, r: usize) -> usize {
        let [.., vy0, vy1] = self.view;
        let y = vy0 + ((self.h - r) as f64 - 0.5) / self.h as f64 * (vy1 - vy0);
        ((y / self.height * self.ny as f64).max(0.0) as usize).min(self.ny - 1)
    }

    /// The pixel columns that show cell columns `cells`.
    pub fn pixel_columns(&self, cells: &Range<usize>) -> Range<usize> {
        let first = |c: usize| (0..self.w).find(|&k| self.cell_i(k) >= c).unwrap_or(self.w);
        first(cells.start)..first(cells.end)
    }

    /// Whether a point lies in the view (contour pieces outside it are not drawn).
    pub fn shows(&self, p: &[f64; 2]) -> bool {
        let [vx0, vx1, vy0, vy1] = self.view;
        (vx0..=vx1).contains(&p[0]) && (vy0..=vy1).contains(&p[1])
    }
}

/// The smallest and largest finite value (`(∞, −∞)` if none).
pub fn finite_extremes(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        })
}

/// The colour range from the data's extremes: a degenerate range widened to ±1/2 around its
/// value, none at all to `[0, 1]`.
pub fn colour_range((lo, hi): (f64, f64)) -> (f64, f64) {
    if lo.is_finite() && hi.is_finite() && hi > lo {
        (lo, hi)
    } else if lo.is_finite() {
        (lo - 0.5, lo + 0.5)
    } else {
        (0.0, 1.0)
    }
}

/// `n` levels at equal steps strictly between `lo` and `hi` (none if `hi ≤ lo`).
pub fn levels_between((lo, hi): (f64, f64), n: usize) -> Vec<f64> {
    if hi <= lo {
        return Vec::new();
    }
    (1..=n)
        .map(|k| lo + (hi - lo) * k as f64 / (n + 1) as f64)
        .collect()
}

/// RGB of the pixel columns `columns`, column-major, each pixel coloured by the value
/// `at(i, j)` of the cell it shows, scaled to `[lo, hi]`; non-finite values are white.
pub fn paint(
    frame: &MapFrame,
    columns: Range<usize>,
    at: impl Fn(usize, usize) -> f64,
    (lo, hi): (f64, f64),
) -> Vec<u8> {
    let cmap = viridis();
    let rows: Vec<usize> = (0..frame.h).map(|r| frame.cell_j(r)).collect();
    let mut out = Vec::with_capacity(3 * columns.len() * frame.h);
    for k in columns {
        let i = frame.cell_i(k);
        for &j in &rows {
            let v = at(i, j);
            let rgb = if v.is_finite() {
                cmap.rgb((v - lo) / (hi - lo))
            } else {
                [255, 255, 255]
            };
            out.extend_from_slice(&rgb);
        }
    }
    out
}

/// Segments, metres, of the contour `level` of cell values `at(i, j)` (cell `(i, j)`'s value
/// at its centre, cells of size `[cx, cy]`, `ny` rows) on the squares whose lower-left
/// centre is in a column of `squares`, by marching squares: a level crosses every edge
/// whose end values straddle it, at the linearly interpolated point, and the crossings are
/// joined in pairs (the saddle case by the mean of the four values). (The tests' one-level
/// form of [`level_segments`].)
#[cfg(test)]
pub fn square_segments(
    at: impl Fn(usize, usize) -> f64,
    squares: Range<usize>,
    ny: usize,
    cell: [f64; 2],
    level: f64,
) -> Vec<Segment> {
    level_segments(at, squares, ny, cell, &[level])
        .pop()
        .unwrap_or_default()
}

/// [`square_segments`] of every level in one pass over the squares: each square's values
/// are read once, and only the levels between its least and largest value are traced. The
/// segments of each level come in the same order as from [`square_segments`].
pub fn level_segments(
    at: impl Fn(usize, usize) -> f64,
    squares: Range<usize>,
    ny: usize,
    [cx, cy]: [f64; 2],
    levels: &[f64],
) -> Vec<Vec<Segment>> {
    let centre = |i: usize, j: usize| [(i as f64 + 0.5) * cx, (j as f64 + 0.5) * cy];
    let mut out = vec![Vec::new(); levels.len()];
    for i in squares {
        for j in 0..ny.saturating_sub(1) {
            // Corners counter-clockwise from the lower left.
            let corners = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            let v = corners.map(|(a, b)| at(a, b));
            if v.iter().any(|x| !x.is_finite()) {
                continue;
            }
            let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            for (level, segments) in levels.iter().zip(&mut out) {
                let level = *level;
                // No corner on either side of the level: no crossing (`x >= level` below).
                if !(lo < level && level <= hi) {
                    continue;
                }
                let above = v.map(|x| x >= level);
                // Crossings on edges k = (corner k, corner k + 1).
                let mut cross = [(0usize, [0.0f64; 2]); 4];
                let mut n = 0;
                for k in 0..4 {
                    let l = (k + 1) % 4;
                    if above[k] != above[l] {
                        let t = (level - v[k]) / (v[l] - v[k]);
                        let (p, q) = (
                            centre(corners[k].0, corners[k].1),
                            centre(corners[l].0, corners[l].1),
                        );
                        cross[n] = (k, [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
                        n += 1;
                    }
                }
                match n {
                    2 => segments.push([cross[0].1, cross[1].1]),
                    4 => {
                        // Saddle: the mean decides whether corner 0's side joins edges 3–0 or
                        // 0–1 with their neighbours.
                        let mean = v.iter().sum::<f64>() / 4.0;
                        if (mean >= level) == above[0] {
                            segments.push([cross[0].1, cross[1].1]);
                            segments.push([cross[2].1, cross[3].1]);
                        } else {
                            segments.push([cross[1].1, cross[2].1]);
                            segments.push([cross[3].1, cross[0].1]);
                        }
                    }
                    _ => {}
                }
            }
        }
    }
    out
}

/// The contour segments inside the frame's view, level by level, of the squares in
/// `squares` (see [`square_segments`]).
pub fn view_contours(
    frame: &MapFrame,
    at: impl Fn(usize, usize) -> f64 + Copy,
    squares: Range<usize>,
    levels: &[f64],
) -> Vec<Vec<Segment>> {
    let cell = [
        frame.width / frame.nx as f64,
        frame.height / frame.ny as f64,
    ];
    let mut all = level_segments(at, squares, frame.ny, cell, levels);
    for lines in &mut all {
        lines.retain(|[a, b]| frame.shows(a) && frame.shows(b));
    }
    all
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The pixel columns of any split of the cell columns tile the map in order, each showing
    /// only cells of its part.
    #[test]
    fn pixel_columns_of_slabs_tile_the_map() {
        for (nx, view) in [
            (47, None),
            (5, None),
            (2000, None),
            (300, Some([20e-6, 90e-6, 10e-6, 60e-6])),
        ] {
            let f = MapFrame::new([nx, 31], [150e-6, 100e-6], view, 640).unwrap();
            for cuts in [vec![nx / 2], vec![1, nx / 3, nx - 1]] {
                let mut bounds = vec![0];
                bounds.extend(&cuts);
                bounds.push(nx);
                let mut next = 0;
                for w in bounds.windows(2) {
                    let cols = f.pixel_columns(&(w[0]..w[1]));
                    assert_eq!(cols.start, next, "nx {nx}, cuts {cuts:?}");
                    assert!(cols.clone().all(|k| (w[0]..w[1]).contains(&f.cell_i(k))));
                    next = cols.end;
                }
                assert_eq!(next, f.w, "nx {nx}, cuts {cuts:?}");
            }
        }
    }
}

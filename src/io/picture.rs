//! Pictures of distributed data: every rank resamples its slab of a cell field to the map's
//! pixels and traces its contour squares; rank 0 receives only the picture's pieces and draws.
//!
//! ```text
//!   all ranks   extremes of the field and the contour field ── min/max reductions
//!               own pixel columns → RGB          (3 · w · h bytes in all, w x h the map)
//!               own contour squares (+ the next rank's first column) → segments in view
//!   rank 0      gathers pixels, segments and arrows in rank order = column order, draws
//! ```
//!
//! No rank holds the whole field. The pieces concatenated in rank order are those the whole
//! field gives ([`super::raster`]), in the same order, so the PNG is byte for byte the one
//! [`super::plot_field`] draws from the gathered field, for any rank count. What rank 0
//! receives is bounded by the picture, not the grid: the pixels, and per contour level one
//! segment (4 values) per contour square crossed, about `levels · (nx + ny)` segments.

use super::error::OutputError;
use super::figure::{draw_map, frame_of, Arrow, FieldPlot, Layers, PlotArea};
use super::raster::{self, MapFrame, Segment};
use crate::grid::Grid;
use decomposition::{Comm, Field, Stagger};
use std::path::Path;

/// Every rank's arrows, on rank 0 (rank order); empty elsewhere.
pub fn gather_arrows(comm: &Comm, local: &[Arrow]) -> Vec<Arrow> {
    let flat: Vec<f64> = local
        .iter()
        .flat_map(|a| [a.at[0], a.at[1], a.vector[0], a.vector[1]])
        .collect();
    comm.gather_f64_to(0, &flat)
        .chunks_exact(4)
        .map(|c| Arrow {
            at: [c[0], c[1]],
            vector: [c[2], c[3]],
        })
        .collect()
}

/// The value of owned cell `(i, j)` of `f`.
fn owned_at(f: &Field, i: usize, j: usize) -> f64 {
    f.column(i as isize)[f.layout().ghost + j]
}

/// The finite extremes of `f` over all ranks.
fn extremes(comm: &Comm, f: &Field) -> (f64, f64) {
    let ny = f.ny();
    let local = raster::finite_extremes(
        f.owned_x()
            .flat_map(|i| (0..ny).map(move |j| owned_at(f, i, j))),
    );
    (comm.min(local.0), comm.max(local.1))
}

/// The first owned column of the next rank (empty on the last rank).
fn next_column(comm: &Comm, f: &Field) -> Vec<f64> {
    let (me, p, ny) = (comm.rank(), comm.size(), f.ny());
    let mut send_counts = vec![0; p];
    let mut recv_counts = vec![0; p];
    if me > 0 {
        send_counts[me - 1] = ny;
    }
    if me + 1 < p {
        recv_counts[me + 1] = ny;
    }
    let first = f.owned_x().start;
    let send: Vec<f64> = if me > 0 {
        (0..ny).map(|j| owned_at(f, first, j)).collect()
    } else {
        Vec::new()
    };
    comm.all_to_all_f64(&send, &send_counts, &recv_counts)
}

/// This rank's contour segments of `c` inside the view, level by level, on rank 0 for all
/// ranks (rank order, so square order).
fn contours(comm: &Comm, frame: &MapFrame, c: &Field, n_levels: usize) -> Vec<Vec<Segment>> {
    let levels = raster::levels_between(extremes(comm, c), n_levels);
    let next = next_column(comm, c);
    let own = c.owned_x();
    let end = own.end;
    let at = |i: usize, j: usize| {
        if i < end {
            owned_at(c, i, j)
        } else {
            next[j]
        }
    };
    let squares = own.start..end.min(frame.nx.saturating_sub(1));
    let mine = raster::view_contours(frame, at, squares, &levels);
    // Per rank: the segment count of each level, then the segments' coordinates.
    let mut flat: Vec<f64> = mine.iter().map(|l| l.len() as f64).collect();
    flat.extend(
        mine.iter()
            .flatten()
            .flat_map(|[a, b]| [a[0], a[1], b[0], b[1]]),
    );
    let all = comm.gather_f64_to(0, &flat);
    let mut out = vec![Vec::new(); levels.len()];
    let mut at = 0;
    while at < all.len() {
        let counts: Vec<usize> = all[at..at + levels.len()]
            .iter()
            .map(|&n| n as usize)
            .collect();
        at += levels.len();
        for (lines, n) in out.iter_mut().zip(counts) {
            lines.extend(
                all[at..at + 4 * n]
                    .chunks_exact(4)
                    .map(|s| [[s[0], s[1]], [s[2], s[3]]]),
            );
            at += 4 * n;
        }
    }
    out
}

/// That `field` and `contour` are cell fields of `grid` on the slabs of `comm`'s ranks.
fn check_fields(
    comm: &Comm,
    grid: &Grid,
    field: &Field,
    contour: Option<&Field>,
) -> Result<(), OutputError> {
    let named = std::iter::once(("field", field)).chain(contour.map(|c| ("contour field", c)));
    for (name, f) in named {
        let l = f.layout();
        if l.stagger != Stagger::Cell
            || (l.nx, l.ny) != (grid.nx, grid.ny)
            || l.ranks() != comm.size()
            || l.owned_x() != field.owned_x()
        {
            return Err(OutputError::invalid(format!(
                "a field picture needs cell-centred {} x {} fields on the slabs of {} rank(s); \
                 the {name} is {:?}, {} x {}, columns {:?} of {} slab(s) (the field's: {:?})",
                grid.nx,
                grid.ny,
                comm.size(),
                l.stagger,
                l.nx,
                l.ny,
                l.owned_x(),
                l.ranks(),
                field.owned_x()
            )));
        }
    }
    Ok(())
}

/// Draws the cell field `field` over `grid` into `path` on rank 0, with the contour lines of
/// `contour` (another cell field on the same slabs) and this rank's `arrows`; `style` gives
/// title, label, outlines, view, ... (its values, sizes and arrows are replaced).
/// Collective: every rank calls it and gets the same `Ok`/`Err`; the map's pixel rectangle
/// on rank 0.
pub fn plot_cell_field(
    comm: &Comm,
    path: &Path,
    grid: &Grid,
    field: &Field,
    contour: Option<&Field>,
    arrows: &[Arrow],
    style: &FieldPlot,
) -> Result<Option<PlotArea>, OutputError> {
    let plot = FieldPlot {
        values: &[],
        nx: grid.nx,
        ny: grid.ny,
        width: grid.width,
        height: grid.height,
        arrows: &[],
        contour: None,
        ..style.clone()
    };
    // Checked on every rank and agreed, so that no rank enters the collectives alone.
    let checked = check_fields(comm, grid, field, contour).and_then(|()| {
        frame_of(&plot).map_err(|message| OutputError::Plot {
            path: path.to_path_buf(),
            message,
        })
    });
    let frame = comm.agree(checked, || {
        OutputError::OtherRank(format!("checking the fields of {}", path.display()))
    })?;
    let range = raster::colour_range(match style.range {
        Some(r) => r,
        None => extremes(comm, field),
    });
    let columns = frame.pixel_columns(&field.owned_x());
    let pixels = raster::paint(&frame, columns, |i, j| owned_at(field, i, j), range);
    let pixels = comm.gather_bytes_to(0, &pixels);
    let contours = match contour {
        Some(c) => contours(comm, &frame, c, style.contour_levels),
        None => Vec::new(),
    };
    let arrows = gather_arrows(comm, arrows);
    let drawn = if comm.is_root() {
        let layers = Layers {
            range,
            pixels,
            contours,
        };
        let plot = FieldPlot {
            arrows: &arrows,
            ..plot
        };
        draw_map(path, &plot, &frame, &layers).map(Some)
    } else {
        Ok(None)
    };
    comm.agree(drawn, || {
        OutputError::OtherRank(format!("drawing {}", path.display()))
    })
}

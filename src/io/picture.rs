//! Pictures of distributed data: gather a cell field (and per-rank arrows) onto every rank,
//! let rank 0 draw, and give every rank the same result.
//!
//! ```text
//!   ranks: Field slab + own arrows ──all-gather──> global values, all arrows ──> rank 0 draws
//! ```
//!
//! Arrows come from markers, which live on the rank owning their position; drawing order
//! does not change the picture (all arrows share one colour), so the PNG is the same for any
//! rank count.

use super::error::OutputError;
use super::figure::{plot_field, Arrow, FieldPlot, PlotArea};
use crate::grid::Grid;
use decomposition::{Comm, Field, Stagger};
use std::path::Path;

/// Every rank's arrows, on every rank (rank order).
pub fn gather_arrows(comm: &Comm, local: &[Arrow]) -> Vec<Arrow> {
    let flat: Vec<f64> = local
        .iter()
        .flat_map(|a| [a.at[0], a.at[1], a.vector[0], a.vector[1]])
        .collect();
    comm.all_gather_f64(&flat)
        .chunks_exact(4)
        .map(|c| Arrow {
            at: [c[0], c[1]],
            vector: [c[2], c[3]],
        })
        .collect()
}

/// Draws the cell field `field` over `grid` into `path` on rank 0, with the contour lines of
/// `contour` (another cell field, gathered likewise) and this rank's `arrows`
/// gathered from all ranks; `style` gives title, label, outlines, view, ... (its values,
/// sizes and arrows are replaced). Collective: every rank calls it and gets the same
/// `Ok`/`Err`; the map's pixel rectangle on rank 0.
pub fn plot_cell_field(
    comm: &Comm,
    path: &Path,
    grid: &Grid,
    field: &Field,
    contour: Option<&Field>,
    arrows: &[Arrow],
    style: &FieldPlot,
) -> Result<Option<PlotArea>, OutputError> {
    let l = field.layout();
    if l.stagger != Stagger::Cell || (l.nx, l.ny) != (grid.nx, grid.ny) {
        return Err(OutputError::invalid(format!(
            "a field picture needs a cell-centred {} x {} field, got {:?} {} x {}",
            grid.nx, grid.ny, l.stagger, l.nx, l.ny
        )));
    }
    let values = field.gather_global(comm);
    let contour = contour.map(|c| c.gather_global(comm));
    let arrows = gather_arrows(comm, arrows);
    let drawn = if comm.is_root() {
        let plot = FieldPlot {
            values: &values,
            nx: grid.nx,
            ny: grid.ny,
            width: grid.width,
            height: grid.height,
            arrows: &arrows,
            contour: contour.as_deref(),
            ..style.clone()
        };
        plot_field(path, &plot).map(Some)
    } else {
        Ok(None)
    };
    comm.agree(drawn, || {
        OutputError::OtherRank(format!("drawing {}", path.display()))
    })
}

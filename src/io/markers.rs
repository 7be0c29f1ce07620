//! Boundary markers in a P-independent order: gathered from their owners, sorted by global id.
//!
//! Markers are owned by the rank whose slab holds them, so which rank holds which marker
//! changes with the rank count. Writing them sorted by their unique global id makes the file
//! the same for any rank count. Only when a file is written, rank 0 gathers them and writes;
//! the other ranks learn only their number.

use super::error::OutputError;
use super::h5file::{broadcast_text, check_name, Attributes, ParallelFile};
use decomposition::Comm;

/// A per-marker quantity of `components` values per marker, in the order of the ids.
#[derive(Debug, Clone, Copy)]
pub struct MarkerQuantity<'a> {
    pub name: &'a str,
    pub unit: &'a str,
    pub components: usize,
    pub values: &'a [f64],
}

/// This rank's boundary markers: unique global ids, positions `[x0, y0, x1, y1, ...]`.
#[derive(Debug, Clone, Default)]
pub struct MarkerData<'a> {
    pub ids: &'a [u64],
    pub positions: &'a [f64],
    pub quantities: Vec<MarkerQuantity<'a>>,
}

/// All markers on rank 0, sorted by id: ids, positions (2 per marker), `(name, unit, k,
/// values)`; on the other ranks the vectors are empty and only `count` is set.
#[derive(Debug, Clone, PartialEq)]
pub struct GatheredMarkers {
    /// Number of markers on all ranks (the same on every rank).
    pub count: usize,
    pub ids: Vec<u64>,
    pub positions: Vec<f64>,
    pub quantities: Vec<(String, String, usize, Vec<f64>)>,
}

fn check_local(m: &MarkerData) -> Result<(), OutputError> {
    let n = m.ids.len();
    if m.positions.len() != 2 * n {
        return Err(OutputError::invalid(format!(
            "{n} markers need {} position values, got {}",
            2 * n,
            m.positions.len()
        )));
    }
    for (k, q) in m.quantities.iter().enumerate() {
        check_name("marker quantity", q.name)?;
        if q.components == 0 || q.values.len() != q.components * n {
            return Err(OutputError::invalid(format!(
                "marker quantity {} needs {} x {n} values, got {}",
                q.name,
                q.components,
                q.values.len()
            )));
        }
        if m.quantities[..k].iter().any(|p| p.name == q.name)
            || ["id", "position"].contains(&q.name)
        {
            return Err(OutputError::invalid(format!(
                "marker quantity name {} is used twice",
                q.name
            )));
        }
    }
    Ok(())
}

/// Gathers every rank's markers onto rank 0 and sorts them by id there.
pub fn gather(comm: &Comm, m: &MarkerData) -> Result<GatheredMarkers, OutputError> {
    comm.agree(check_local(m), || {
        OutputError::OtherRank("checking the markers to write".into())
    })?;
    // The quantity list must be the same everywhere (its names become datasets).
    let names: String = m
        .quantities
        .iter()
        .map(|q| format!("{}:{}:{};", q.name, q.unit, q.components))
        .collect();
    let same = broadcast_text(comm, &names) == names;
    comm.agree(
        if same {
            Ok(())
        } else {
            Err(OutputError::invalid(
                "marker quantities differ between ranks (every rank must pass the same names)",
            ))
        },
        || OutputError::OtherRank("checking the marker quantities".into()),
    )?;
    let ids = comm.gather_u64_to(0, m.ids);
    let pos = comm.gather_f64_to(0, m.positions);
    let mut order: Vec<usize> = (0..ids.len()).collect();
    order.sort_by_key(|&i| ids[i]);
    let twice = order
        .windows(2)
        .find(|w| ids[w[0]] == ids[w[1]])
        .map(|w| ids[w[0]]);
    comm.agree(
        match twice {
            Some(id) => Err(OutputError::invalid(format!(
                "marker id {id} is held by two markers"
            ))),
            None => Ok(()),
        },
        || OutputError::OtherRank("checking the marker ids".into()),
    )?;
    let count = comm.sum_u64(m.ids.len() as u64) as usize;
    let quantities = m
        .quantities
        .iter()
        .map(|q| {
            let all = comm.gather_f64_to(0, q.values);
            let k = q.components;
            let sorted = order
                .iter()
                .flat_map(|&i| all[i * k..(i + 1) * k].iter().copied())
                .collect();
            (q.name.to_string(), q.unit.to_string(), k, sorted)
        })
        .collect();
    Ok(GatheredMarkers {
        count,
        ids: order.iter().map(|&i| ids[i]).collect(),
        positions: order
            .iter()
            .flat_map(|&i| [pos[2 * i], pos[2 * i + 1]])
            .collect(),
        quantities,
    })
}

/// Writes the group `/markers` (rank 0 writes, all ranks call).
pub fn write(file: &ParallelFile, m: &GatheredMarkers) -> Result<(), OutputError> {
    let g = file.group(file.root(), "markers")?;
    let names: Vec<&str> = m.quantities.iter().map(|q| q.0.as_str()).collect();
    g.attr_str("names", &names.join(","))?;
    let n = m.count;
    file.replicated(&g, "id", &[n], &m.ids)?;
    let ds = file.replicated(&g, "position", &[n, 2], &m.positions)?;
    ds.attr_str("unit", "m")?;
    for (name, unit, k, v) in &m.quantities {
        let shape: Vec<usize> = if *k == 1 { vec![n] } else { vec![n, *k] };
        let ds = file.replicated(&g, name, &shape, v)?;
        ds.attr_str("unit", unit)?;
    }
    Ok(())
}

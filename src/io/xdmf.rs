//! XDMF 3 description of an HDF5 time series, so ParaView and VisIt open it directly.
//!
//! A temporal collection holds one spatial collection per output time. Each staggering gets
//! its own rectilinear mesh (`2DRectMesh`, coordinates given explicitly as `VXVY` arrays from
//! `/grid`, which avoids the axis-order ambiguity of `ORIGIN_DXDY`):
//!
//! ```text
//!   cells   : the (nx+1) x (ny+1) cell corners; cell-centred fields are Center="Cell",
//!             so ParaView shows each value over its own h x h square
//!   face_x  : the u points (x_nodes, y_centers), fields Center="Node"
//!   face_y  : the v points (x_centers, y_nodes), fields Center="Node"
//!   particles, markers : Polyvertex point sets with their per-point quantities
//! ```
//!
//! XDMF lists dimensions slowest first, so `Dimensions="NY NX"` matches the row-major
//! `[ny, nx]` datasets.

use super::snapshot::{stagger_name, SnapshotLayout};
use decomposition::Stagger;
use std::fmt::Write;

/// One output file of a series: its name (relative to the XDMF file) and contents.
#[derive(Debug, Clone, PartialEq)]
pub struct SeriesEntry {
    pub file: String,
    pub layout: SnapshotLayout,
}

fn data_item(out: &mut String, dims: &str, number: &str, precision: u8, path: &str) {
    let _ = writeln!(
        out,
        "          <DataItem Dimensions=\"{dims}\" NumberType=\"{number}\" Precision=\"{precision}\" \
         Format=\"HDF\">{path}</DataItem>"
    );
}

/// A `Dimensions="N"` piece of `/grid/{name}` (the first `n` values).
fn coordinate(out: &mut String, file: &str, name: &str, full: usize, n: usize) {
    if n == full {
        data_item(
            out,
            &n.to_string(),
            "Float",
            8,
            &format!("{file}:/grid/{name}"),
        );
    } else {
        let _ = writeln!(
            out,
            "          <DataItem ItemType=\"HyperSlab\" Dimensions=\"{n}\">\n\
             \x20           <DataItem Dimensions=\"3 1\" Format=\"XML\">0 1 {n}</DataItem>"
        );
        data_item(
            out,
            &full.to_string(),
            "Float",
            8,
            &format!("{file}:/grid/{name}"),
        );
        out.push_str("          </DataItem>\n");
    }
}

fn attribute_type(components: usize) -> &'static str {
    match components {
        1 => "Scalar",
        2 | 3 => "Vector",
        _ => "Matrix",
    }
}

/// The mesh of the fields of one staggering and shape. Face fields periodic in x have one
/// point fewer in x than the others and get a mesh of their own (`face_x_periodic`).
fn mesh(out: &mut String, e: &SeriesEntry, stagger: Stagger, shape: [usize; 2]) {
    let l = &e.layout;
    let fields: Vec<_> = l
        .fields
        .iter()
        .filter(|f| f.1 == stagger && f.2 == shape)
        .collect();
    let [fny, fnx] = shape;
    // Points of the mesh: corners for cell data, the field's own points otherwise.
    let (mx, my, xname, yname, center) = match stagger {
        Stagger::Cell => (l.nx + 1, l.ny + 1, "x_nodes", "y_nodes", "Cell"),
        Stagger::FaceX => (fnx, fny, "x_nodes", "y_centers", "Node"),
        Stagger::FaceY => (fnx, fny, "x_centers", "y_nodes", "Node"),
    };
    let name = if stagger == Stagger::FaceX && fnx == l.nx {
        "face_x_periodic"
    } else {
        stagger_name(stagger)
    };
    let full = |name: &str| if name.starts_with('x') { l.nx } else { l.ny } + usize::from(name.ends_with("nodes"));
    let _ = writeln!(
        out,
        "      <Grid Name=\"{}\" GridType=\"Uniform\">\n        <Time Value=\"{:e}\"/>\n        \
         <Topology TopologyType=\"2DRectMesh\" Dimensions=\"{my} {mx}\"/>\n        \
         <Geometry GeometryType=\"VXVY\">",
        name, l.time
    );
    coordinate(out, &e.file, xname, full(xname), mx);
    coordinate(out, &e.file, yname, full(yname), my);
    out.push_str("        </Geometry>\n");
    for (name, _, [ny, nx]) in fields {
        let _ = writeln!(
            out,
            "        <Attribute Name=\"{name}\" AttributeType=\"Scalar\" Center=\"{center}\">"
        );
        data_item(
            out,
            &format!("{ny} {nx}"),
            "Float",
            8,
            &format!("{}:/fields/{name}", e.file),
        );
        out.push_str("        </Attribute>\n");
    }
    out.push_str("      </Grid>\n");
}

fn point_set(
    out: &mut String,
    e: &SeriesEntry,
    name: &str,
    n: usize,
    pos: &str,
    attrs: &[(String, usize)],
) {
    if n == 0 {
        return;
    }
    let _ = writeln!(
        out,
        "      <Grid Name=\"{name}\" GridType=\"Uniform\">\n        <Time Value=\"{:e}\"/>\n        \
         <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{n}\" NodesPerElement=\"1\"/>\n        \
         <Geometry GeometryType=\"XY\">",
        e.layout.time
    );
    data_item(
        out,
        &format!("{n} 2"),
        "Float",
        8,
        &format!("{}:/{name}/{pos}", e.file),
    );
    out.push_str("        </Geometry>\n");
    for (q, k) in attrs {
        let dims = if *k == 1 {
            n.to_string()
        } else {
            format!("{n} {k}")
        };
        let _ = writeln!(
            out,
            "        <Attribute Name=\"{q}\" AttributeType=\"{}\" Center=\"Node\">",
            attribute_type(*k)
        );
        data_item(out, &dims, "Float", 8, &format!("{}:/{name}/{q}", e.file));
        out.push_str("        </Attribute>\n");
    }
    out.push_str("      </Grid>\n");
}

/// The XDMF document for the series `entries` (in time order).
pub fn xdmf_document(entries: &[SeriesEntry]) -> String {
    let mut out = String::from(
        "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n\
         <Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n  <Domain>\n    \
         <Grid Name=\"depsim\" GridType=\"Collection\" CollectionType=\"Temporal\">\n",
    );
    for e in entries {
        let _ = writeln!(
            out,
            "    <Grid Name=\"{}\" GridType=\"Collection\" CollectionType=\"Spatial\">\n      \
             <Time Value=\"{:e}\"/>",
            e.file.trim_end_matches(".h5"),
            e.layout.time
        );
        let mut meshes: Vec<(Stagger, [usize; 2])> = Vec::new();
        for (_, s, shape) in &e.layout.fields {
            if !meshes.contains(&(*s, *shape)) {
                meshes.push((*s, *shape));
            }
        }
        for (s, shape) in meshes {
            mesh(&mut out, e, s, shape);
        }
        let particle_attrs: Vec<(String, usize)> = [
            ("angle", 1),
            ("velocity", 2),
            ("angular_velocity", 1),
            ("force", 2),
            ("torque", 1),
        ]
        .iter()
        .map(|&(n, k)| (n.to_string(), k))
        .collect();
        point_set(
            &mut out,
            e,
            "particles",
            e.layout.particles,
            "center",
            &particle_attrs,
        );
        point_set(
            &mut out,
            e,
            "markers",
            e.layout.markers,
            "position",
            &e.layout.marker_quantities,
        );
        out.push_str("    </Grid>\n");
    }
    out.push_str("    </Grid>\n  </Domain>\n</Xdmf>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entry(file: &str, time: f64) -> SeriesEntry {
        SeriesEntry {
            file: file.into(),
            layout: SnapshotLayout {
                time,
                nx: 4,
                ny: 3,
                fields: vec![
                    ("phi".into(), Stagger::Cell, [3, 4]),
                    ("u".into(), Stagger::FaceX, [3, 4]),
                    ("v".into(), Stagger::FaceY, [4, 4]),
                ],
                particles: 2,
                markers: 0,
                marker_quantities: vec![],
            },
        }
    }

    #[test]
    fn document_is_balanced_and_describes_each_staggering() {
        let doc = xdmf_document(&[entry("a.h5", 0.0), entry("b.h5", 0.5)]);
        for tag in ["Grid", "DataItem", "Attribute", "Geometry"] {
            let open =
                doc.matches(&format!("<{tag} ")).count() + doc.matches(&format!("<{tag}>")).count();
            assert_eq!(
                open,
                doc.matches(&format!("</{tag}>")).count(),
                "{tag}:\n{doc}"
            );
        }
        // Cell data on the (nx+1) x (ny+1) corner mesh.
        assert!(doc.contains("Name=\"cell\""));
        assert!(doc.contains("TopologyType=\"2DRectMesh\" Dimensions=\"4 5\""));
        assert!(doc.contains("Center=\"Cell\""));
        // Periodic u (4 of the 5 x-nodes) on its own mesh, through a hyperslab.
        assert!(doc.contains("Name=\"face_x_periodic\""));
        assert!(doc.contains("<DataItem Dimensions=\"3 1\" Format=\"XML\">0 1 4</DataItem>"));
        assert!(doc.contains("b.h5:/fields/v"));
        // No marker grid when there are no markers; two time steps.
        assert!(!doc.contains("Name=\"markers\""));
        assert_eq!(doc.matches("CollectionType=\"Spatial\"").count(), 2);
        assert!(doc.contains("<Time Value=\"5e-1\"/>"));
    }
}

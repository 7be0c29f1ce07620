//! `depsim forces SCENE [--json]`: electrostatics only (no fluid solver is built): the DEP
//! force and torque on every particle, and, as the scene's `[output]` asks, an HDF5 file of
//! φ, E, |E| and the boundary markers with their tractions (`forces.h5`) and a picture of
//! |E| with the particle outlines and traction arrows (`forces.png`).

use super::{draw_field, electric_options, slab_grid, Error};
use crate::dynamics::electric_forces::ElectricForces;
use crate::dynamics::stepper::{BodyState, Evaluation};
use crate::io::{
    write_snapshot, FieldData, MarkerData, MarkerQuantity, ParticleRecord, RunInfo, Snapshot,
};
use crate::physics::electrostatics::{ElectricSolution, ForcesReport};
use crate::scene::Scene;
use decomposition::Comm;

/// Solves once and writes what the scene asks for; returns the report (same on all ranks).
pub fn forces(scene: &Scene, comm: &Comm) -> Result<ForcesReport, Error> {
    let slab = slab_grid(scene, comm)?;
    let mut electric = ElectricForces::new(
        comm,
        &slab,
        scene.electric,
        scene.fluid,
        electric_options(scene),
    )?;
    let sol = electric.solve(&scene.particles)?;
    let report = ForcesReport::new(&scene.grid, scene.electric.frequency, sol);
    let dir = &scene.output.directory;
    if scene.output.fields || scene.output.png {
        if comm.is_root() {
            std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        }
        comm.barrier();
    }
    if scene.output.fields {
        write_fields(scene, comm, sol, &dir.join("forces.h5"))?;
    }
    if scene.output.png {
        draw(scene, comm, sol, &dir.join("forces.png"))?;
    }
    Ok(report)
}

fn write_fields(
    scene: &Scene,
    comm: &Comm,
    sol: &ElectricSolution,
    path: &std::path::Path,
) -> Result<(), Error> {
    // In AC: phi, E_x, E_y are the real parts of the amplitudes, E_magnitude the rms value.
    let mut fields = vec![
        FieldData::new("phi", "V", &sol.potential),
        FieldData::new("E_x", "V/m", &sol.field_x),
        FieldData::new("E_y", "V/m", &sol.field_y),
        FieldData::new("E_magnitude", "V/m", &sol.field_magnitude),
    ];
    if let Some(im) = &sol.imaginary {
        fields.extend([
            FieldData::new("phi_im", "V", &im.potential),
            FieldData::new("E_x_im", "V/m", &im.field_x),
            FieldData::new("E_y_im", "V/m", &im.field_y),
        ]);
    }
    let states: Vec<BodyState> = scene
        .particles
        .iter()
        .map(|p| BodyState {
            center: p.body.pose.center,
            angle: p.body.pose.angle,
        })
        .collect();
    let evals: Vec<Evaluation> = sol
        .forces
        .iter()
        .map(|f| Evaluation {
            force: f.dep_force(),
            torque: f.torque,
            ..Default::default()
        })
        .collect();
    let particles = ParticleRecord::all(&states, &evals);
    // Each rank hands its own markers to the writer, which gathers them on rank 0.
    let mine: &[_] = &sol.markers;
    let ids: Vec<u64> = mine
        .iter()
        .map(|m| ((m.particle as u64) << 32) | m.index as u64)
        .collect();
    let flat =
        |f: &dyn Fn(&crate::physics::electrostatics::mst::MarkerRecord) -> [f64; 2]| -> Vec<f64> {
            mine.iter().flat_map(f).collect()
        };
    let positions = flat(&|m| m.position);
    let normals = flat(&|m| m.normal);
    let traction = flat(&|m| m.traction);
    let e_fluid = flat(&|m| m.field_fluid);
    let e_particle = flat(&|m| m.field_particle);
    let particle: Vec<f64> = mine.iter().map(|m| m.particle as f64).collect();
    let weight: Vec<f64> = mine.iter().map(|m| m.weight).collect();
    let q = |name, unit, components, values| MarkerQuantity {
        name,
        unit,
        components,
        values,
    };
    let markers = MarkerData {
        ids: &ids,
        positions: &positions,
        quantities: vec![
            q("particle", "1", 1, &particle),
            q("normal", "1", 2, &normals),
            q("weight", "m", 1, &weight),
            q("traction", "N/m^2", 2, &traction),
            q("E_fluid", "V/m", 2, &e_fluid),
            q("E_particle", "V/m", 2, &e_particle),
        ],
    };
    let snap = Snapshot {
        time: 0.0,
        step: 0,
        fields: &fields,
        particles: &particles,
        markers: Some(&markers),
    };
    write_snapshot(
        comm,
        path,
        &scene.grid,
        &RunInfo::new(scene.text.clone()),
        &snap,
    )?;
    Ok(())
}

fn draw(
    scene: &Scene,
    comm: &Comm,
    sol: &ElectricSolution,
    path: &std::path::Path,
) -> Result<(), Error> {
    let title = "|E|, equipotentials and Maxwell-stress traction";
    draw_field(
        comm,
        path,
        &scene.grid,
        &scene.particles,
        sol,
        title,
        view(scene),
    )
}

/// A square view on the particles with a margin of their largest size, inside the domain;
/// `None` (the whole domain) without particles.
fn view(scene: &Scene) -> Option<[f64; 4]> {
    if scene.particles.is_empty() {
        return None;
    }
    let g = &scene.grid;
    let r = scene
        .particles
        .iter()
        .map(|p| p.body.shape.bounding_radius())
        .fold(0.0, f64::max);
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for p in &scene.particles {
        let (c, b) = (p.body.pose.center, p.body.shape.bounding_radius());
        (x0, x1, y0, y1) = (
            x0.min(c[0] - b),
            x1.max(c[0] + b),
            y0.min(c[1] - b),
            y1.max(c[1] + b),
        );
    }
    let half = 0.5 * (x1 - x0).max(y1 - y0) + 2.0 * r;
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let clamp = |c: f64, len: f64| {
        let half = half.min(0.5 * len);
        let lo = (c - half).clamp(0.0, len - 2.0 * half);
        [lo, lo + 2.0 * half]
    };
    let ([a, b], [c, d]) = (clamp(cx, g.width), clamp(cy, g.height));
    Some([a, b, c, d])
}

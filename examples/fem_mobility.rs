//! depsim's rigid-body mobility matrix for the particles of a body-fitted FEM reference
//! (`benchmarks/fem/reference/NAME.json`), to compare with the reference's `mobility.matrix`.
//!
//! `cargo run --release --example fem_mobility -- REFERENCE.json NX [KEY=VALUE ...]`
//! keys: `coupling` (`interface` or `multiblob`, default the solver's), `control_spacing`,
//! `control_blob` (the interface coupling's control points and preconditioner blob, cells),
//! `spacing` (marker spacing, cells), `inset` (marker inset, cells), `rtol` (constraint
//! tolerance), `stokes_rtol` (tightest inner tolerance), `shift_x`, `shift_y` (every centre
//! moved by this many cells: the grid-position dependence), `blob_eps`, `blob_cutoff` (the
//! preconditioner's Stokeslet, cells: it changes the iterations, not the solution). Prints one JSON line: the 3N x 3N
//! mobility `M` (rows and columns `U_x, U_y, Ω` / `F_x, F_y, τ` per body, SI) from 3N solves,
//! each with a unit load on one body (force 1e-8 N/m, torque 1e-8 N/m times the body's largest
//! semi-axis), and the options used. `benchmarks/fem/mobility_study.py` drives it.

use decomposition::Environment;
use depsim::geometry::{Circle, Ellipse, Pose, Shape};
use depsim::grid::{Grid, SlabGrid};
use depsim::physics::hydrodynamics::{HydroMethod, HydroOptions, HydroSolver};
use depsim::physics::{FluidModel, FluidParams, NetFlux, Particle};
use serde_json::Value;
use std::sync::Arc;

const UM: f64 = 1e-6;

fn num(v: &Value, what: &str) -> f64 {
    v.as_f64()
        .unwrap_or_else(|| panic!("{what}: expected a number"))
}

fn main() {
    let env = Environment::init().expect("MPI");
    let comm = env.comm();
    let args: Vec<String> = std::env::args().collect();
    let path = args
        .get(1)
        .expect("usage: fem_mobility REFERENCE.json NX [KEY=VALUE ...]");
    let nx: usize = args.get(2).expect("NX").parse().expect("NX: an integer");
    let mut opts = HydroOptions::default();
    let mut shift = [0.0, 0.0];
    for kv in &args[3..] {
        let (k, v) = kv.split_once('=').expect("options are KEY=VALUE");
        if k == "coupling" {
            opts.method = match v {
                "interface" => HydroMethod::Interface,
                "multiblob" => HydroMethod::Multiblob,
                _ => panic!("coupling: interface or multiblob, got {v}"),
            };
            continue;
        }
        let v: f64 = v.parse().expect("option value: a number");
        match k {
            "control_spacing" => opts.control_spacing = v,
            "control_blob" => opts.control_blob = v,
            "spacing" => opts.marker_spacing = v,
            "inset" => opts.marker_inset = v,
            "rtol" => opts.rtol = v,
            "stokes_rtol" => opts.stokes_rtol = v,
            "blob_eps" => opts.blob.epsilon = v,
            "blob_cutoff" => opts.blob.cutoff = v,
            "shift_x" => shift[0] = v,
            "shift_y" => shift[1] = v,
            _ => panic!("unknown option {k}"),
        }
    }
    let text = std::fs::read_to_string(path).expect("reading the reference");
    let root: Value = serde_json::from_str(&text).expect("reference JSON");
    let cfg = root.get("config").unwrap_or(&root);
    let (w, h) = (
        num(&cfg["domain"]["width"], "domain.width") * UM,
        num(&cfg["domain"]["height"], "domain.height") * UM,
    );
    let ny = (nx as f64 * h / w).round() as usize;
    let grid = Grid::new(w, h, nx, ny);
    let slab = SlabGrid::new(grid, comm, 2).expect("slab");
    let fl = &cfg["fluid"];
    let fluid = FluidParams {
        conductivity: num(&fl["conductivity"], "fluid.conductivity"),
        relative_permittivity: 80.0,
        viscosity: num(&fl["viscosity"], "fluid.viscosity"),
        density: 1000.0,
        model: FluidModel::Stokes,
        net_flux: if fl["net_flux"].as_str() == Some("zero") {
            NetFlux::Zero
        } else {
            NetFlux::Free
        },
    };
    let mut particles = Vec::new();
    let mut lengths = Vec::new();
    for p in cfg["particles"].as_array().expect("particles") {
        let shape: Arc<dyn Shape> = if p["shape"] == "circle" {
            let r = num(&p["radius"], "radius") * UM;
            lengths.push(r);
            Arc::new(Circle::new(r))
        } else {
            let (a, b) = (
                num(&p["semi_axes"][0], "semi_axes") * UM,
                num(&p["semi_axes"][1], "semi_axes") * UM,
            );
            lengths.push(a.max(b));
            Arc::new(Ellipse::new(a, b))
        };
        let c = [
            num(&p["center"][0], "center") * UM + shift[0] * slab.grid.h,
            num(&p["center"][1], "center") * UM + shift[1] * slab.grid.h,
        ];
        let angle = p["angle"].as_f64().unwrap_or(0.0).to_radians();
        particles.push(Particle::new(
            shape,
            Pose::new(c, angle),
            fluid.conductivity,
        ));
    }
    let n = particles.len();
    let mut solver = HydroSolver::new(&slab, &fluid, opts).expect("solver");
    let mut m = vec![vec![0.0; 3 * n]; 3 * n];
    let (mut its, mut secs) = (0, 0.0);
    let f = 1e-8;
    for j in 0..3 * n {
        let mut loads = vec![([0.0, 0.0], 0.0); n];
        let unit = if j % 3 == 2 { f * lengths[j / 3] } else { f };
        match j % 3 {
            0 => loads[j / 3].0[0] = unit,
            1 => loads[j / 3].0[1] = unit,
            _ => loads[j / 3].1 = unit,
        }
        solver.set_warm_start(&[], &[]);
        let sol = solver.solve(comm, &particles, &loads).expect("solve");
        its += sol.iterations;
        secs += sol.wall_time;
        for k in 0..n {
            m[3 * k][j] = sol.velocities[k][0] / unit;
            m[3 * k + 1][j] = sol.velocities[k][1] / unit;
            m[3 * k + 2][j] = sol.angular_velocities[k] / unit;
        }
    }
    if comm.is_root() {
        let out = serde_json::json!({
            "reference": path,
            "cells": [nx, ny],
            "options": {
                "coupling": match opts.method {
                    HydroMethod::Interface => "interface",
                    HydroMethod::Multiblob => "multiblob",
                },
                "control_spacing": opts.control_spacing,
                "control_blob": opts.control_blob,
                "spacing": opts.marker_spacing,
                "inset": opts.marker_inset,
                "rtol": opts.rtol,
                "stokes_rtol": opts.stokes_rtol,
                "shift": shift,
                "blob": [opts.blob.epsilon, opts.blob.cutoff],
            },
            "mobility": m,
            "constraint_iterations": its,
            "seconds": secs,
        });
        println!("{out}");
    }
}

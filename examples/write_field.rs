//! Writes analytic fields on every staggering, particle states and markers through the
//! parallel HDF5 output, as a two-step series. Run on any number of ranks; the files must
//! not depend on it (`tests/output_hdf5.rs` compares 1, 2 and 3 ranks with `h5diff`).
//!
//! ```text
//! mpirun -n 2 target/release/examples/write_field OUT_DIR [--cells NX NY] [--png] [--one-field]
//! ```
//!
//! The fields are `f(x, y) = sin(2πx/W) cos(πy/H) + x/W` times `1 + step` sampled at each
//! staggering's points; markers lie on a circle with ids in a scrambled order.

use decomposition::{Environment, Field, Stagger};
use depsim::geometry::{Circle, Ellipse, Pose, Shape};
use depsim::grid::{Grid, SlabGrid};
use depsim::io::{
    plot_cell_field, plot_lines, Arrow, FieldData, FieldPlot, LinePlot, MarkerData, MarkerQuantity,
    Outline, OutputSeries, ParticleRecord, RunInfo, Series, Snapshot,
};
use depsim::physics::Particle;
use std::f64::consts::PI;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

/// The analytic field (shared with the test that reads it back).
fn analytic(x: f64, y: f64, w: f64, h: f64, step: u64) -> f64 {
    ((2.0 * PI * x / w).sin() * (PI * y / h).cos() + x / w) * (1.0 + step as f64)
}

fn main() {
    if let Err(e) = run() {
        eprintln!("write_field: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let env = Environment::init()?;
    let comm = env.comm();
    let args: Vec<String> = std::env::args().collect();
    let dir = PathBuf::from(
        args.get(1)
            .ok_or("usage: write_field OUT_DIR [--cells NX NY] [--png]")?,
    );
    let (mut nx, mut ny) = (48usize, 32usize);
    if let Some(k) = args.iter().position(|a| a == "--cells") {
        nx = args.get(k + 1).ok_or("--cells needs NX NY")?.parse()?;
        ny = args.get(k + 2).ok_or("--cells needs NX NY")?.parse()?;
    }
    let png = args.iter().any(|a| a == "--png");
    // Only the cell field (for timing one field).
    let one = args.iter().any(|a| a == "--one-field");
    let h = 150e-6 / nx as f64;
    let grid = Grid::new(150e-6, h * ny as f64, nx, ny);
    let slabs = SlabGrid::new(grid.clone(), comm, 2)?;
    let (w, hh) = (grid.width, grid.height);

    // Points of each staggering: Cell (i+1/2, j+1/2)h, FaceX (i, j+1/2)h, FaceY (i+1/2, j)h.
    let sample = |stagger: Stagger,
                  periodic: bool,
                  step: u64|
     -> Result<Field, Box<dyn std::error::Error>> {
        let layout = slabs.layout(stagger, 2, periodic)?;
        let (ox, oy) = match stagger {
            Stagger::Cell => (0.5, 0.5),
            Stagger::FaceX => (0.0, 0.5),
            Stagger::FaceY => (0.5, 0.0),
        };
        Ok(Field::from_fn(layout, |i, j| {
            analytic((i as f64 + ox) * h, (j as f64 + oy) * h, w, hh, step)
        }))
    };

    // Markers on a circle; this rank keeps those in its cell columns.
    let n_markers = 40u64;
    let cells = slabs.layout(Stagger::Cell, 2, false)?;
    let owned = cells.owned_x();
    let (mut ids, mut pos, mut traction, mut pressure) = (vec![], vec![], vec![], vec![]);
    for k in 0..n_markers {
        let t = 2.0 * PI * k as f64 / n_markers as f64;
        let (x, y) = (0.4 * w + 20e-6 * t.cos(), 0.5 * hh + 20e-6 * t.sin());
        if owned.contains(&((x / h) as usize)) {
            ids.push((k * 17) % n_markers); // scrambled, still unique (17 and 40 coprime)
            pos.extend_from_slice(&[x, y]);
            traction.extend_from_slice(&[t.cos(), t.sin()]);
            pressure.push(x * 1e6 + y);
        }
    }
    let particles = [
        ParticleRecord {
            center: [0.4 * w, 0.5 * hh],
            angle: 0.25,
            velocity: [1e-6, -2e-6],
            angular_velocity: 0.01,
            force: [3e-12, 4e-12],
            torque: -1e-18,
        },
        ParticleRecord {
            center: [0.7 * w, 0.3 * hh],
            ..Default::default()
        },
    ];

    let scene =
        format!("[domain]\nwidth = 150.0\ncells = [{nx}, {ny}]\n# write_field example, µm\n");
    let mut series = OutputSeries::new(comm, &dir, &grid, RunInfo::new(scene))?;
    for step in 0..2u64 {
        let cell = sample(Stagger::Cell, false, step)?;
        let u = sample(Stagger::FaceX, false, step)?;
        let u_periodic = sample(Stagger::FaceX, true, step)?;
        let v = sample(Stagger::FaceY, false, step)?;
        let fields = [
            FieldData::new("cell_f", "V", &cell),
            FieldData::new("u", "m/s", &u),
            FieldData::new("u_periodic", "m/s", &u_periodic),
            FieldData::new("v", "m/s", &v),
        ];
        let fields = if one { &fields[..1] } else { &fields[..] };
        let markers = MarkerData {
            ids: &ids,
            positions: &pos,
            quantities: vec![
                MarkerQuantity {
                    name: "traction",
                    unit: "N/m^2",
                    components: 2,
                    values: &traction,
                },
                MarkerQuantity {
                    name: "pressure",
                    unit: "Pa",
                    components: 1,
                    values: &pressure,
                },
            ],
        };
        let snap = Snapshot {
            time: 0.1 * step as f64,
            step,
            fields,
            particles: &particles,
            markers: Some(&markers),
        };
        comm.barrier();
        let start = Instant::now();
        let path = series.write_step(comm, &snap)?;
        let seconds = comm.max(start.elapsed().as_secs_f64());
        if comm.is_root() {
            println!(
                "wrote {} ({nx} x {ny} cells, {} fields, {} ranks) in {seconds:.4} s",
                path.display(),
                fields.len(),
                comm.size()
            );
        }
        if png && step == 0 {
            draw_pictures(comm, &dir, &grid, &cell, &pos, &traction)?;
        }
    }
    Ok(())
}

/// The cell field with particle outlines and arrows at this rank's markers (gathered and
/// drawn by rank 0: the PNG must not depend on the rank count), and a line plot.
fn draw_pictures(
    comm: &decomposition::Comm,
    dir: &std::path::Path,
    grid: &Grid,
    cell: &Field,
    pos: &[f64],
    traction: &[f64],
) -> Result<(), Box<dyn std::error::Error>> {
    let (w, h) = (grid.width, grid.height);
    let particle = |shape: Arc<dyn Shape>, center: [f64; 2], angle: f64| {
        Particle::new(shape, Pose::new(center, angle), 1e-5)
    };
    let outlines = [
        Outline::of_particle(&particle(
            Arc::new(Circle::new(20e-6)),
            [0.4 * w, 0.5 * h],
            0.0,
        )),
        Outline::of_particle(&particle(
            Arc::new(Ellipse::new(12e-6, 6e-6)),
            [0.7 * w, 0.3 * h],
            PI / 6.0,
        )),
    ];
    // Marker arrows along the outward normal n = (cos t, sin t), length ∝ 1 + cos t.
    let arrows: Vec<Arrow> = pos
        .chunks_exact(2)
        .zip(traction.chunks_exact(2))
        .map(|(p, n)| Arrow {
            at: [p[0], p[1]],
            vector: [(1.0 + n[0]) * n[0], (1.0 + n[0]) * n[1]],
        })
        .collect();
    let style = FieldPlot {
        title: "f(x, y) = sin(2πx/W) cos(πy/H) + x/W",
        label: "f (V)",
        outlines: &outlines,
        ..FieldPlot::default()
    };
    plot_cell_field(
        comm,
        &dir.join("cell_f.png"),
        grid,
        cell,
        None,
        &arrows,
        &style,
    )?;
    if !comm.is_root() {
        return Ok(());
    }

    let angle: Vec<(f64, f64)> = (0..200)
        .map(|k| {
            let t = k as f64 * 0.025;
            (t, 45.0 * (-t).exp())
        })
        .collect();
    let other: Vec<(f64, f64)> = angle.iter().map(|&(t, a)| (t, 90.0 - a)).collect();
    let series = [
        Series {
            label: "similar pair",
            points: &angle,
        },
        Series {
            label: "dissimilar pair",
            points: &other,
        },
    ];
    let lines = LinePlot::new("pair angle", "t (s)", "θ (degrees)", &series);
    plot_lines(&dir.join("angle.png"), &lines)?;
    Ok(())
}

//! Bytes each rank sends to the others while writing a checkpoint, reading it back and
//! drawing a field picture with equipotentials, on an `NX x NY` grid. `tests/output_traffic.rs`
//! holds them to bounds set by the picture and the checksum chunks (docs/output.md): none of
//! the three gathers a field.
//!
//! ```text
//! mpirun -n 2 target/release/examples/output_traffic OUT_DIR [--cells NX NY]
//! ```
//!
//! Prints one line per rank, in rank order:
//! `rank R columns C checkpoint_write B checkpoint_read B picture B`.

use decomposition::{Environment, Field, Stagger};
use depsim::grid::{Grid, SlabGrid};
use depsim::io::checkpoint::{self, CheckpointFile, SaveSet, Saved, Schedule, Stamp};
use depsim::io::{plot_cell_field, FieldPlot};
use std::f64::consts::PI;
use std::path::PathBuf;

fn main() {
    if let Err(e) = run() {
        eprintln!("output_traffic: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let env = Environment::init()?;
    let comm = env.comm();
    let args: Vec<String> = std::env::args().collect();
    let dir = PathBuf::from(
        args.get(1)
            .ok_or("usage: output_traffic OUT_DIR [--cells NX NY]")?,
    );
    let (mut nx, mut ny) = (512usize, 512usize);
    if let Some(k) = args.iter().position(|a| a == "--cells") {
        nx = args.get(k + 1).ok_or("--cells needs NX NY")?.parse()?;
        ny = args.get(k + 2).ok_or("--cells needs NX NY")?.parse()?;
    }
    if comm.is_root() {
        std::fs::create_dir_all(&dir)?;
    }
    comm.barrier();
    let grid = Grid::new(150e-6, 150e-6 * ny as f64 / nx as f64, nx, ny);
    let slabs = SlabGrid::new(grid.clone(), comm, 2)?;
    let layout = slabs.layout(Stagger::Cell, 1, false)?;
    // A potential between electrodes with a bump, and a field magnitude: smooth, with
    // equipotentials across the whole domain.
    let (w, h) = (grid.width, grid.height);
    let phi = Field::from_fn(layout.clone(), |i, j| {
        let [x, y] = grid.cell_center(i as isize, j as isize);
        x / w - 0.5 + 0.1 * (2.0 * PI * x / w).sin() * (PI * y / h).cos()
    });
    let magnitude = Field::from_fn(layout.clone(), |i, j| {
        let [x, y] = grid.cell_center(i as isize, j as isize);
        1.0 + (2.0 * PI * x / w).cos() * (PI * y / h).sin()
    });

    let sent = || comm.times().bytes_sent;
    let mut set = SaveSet::new();
    set.push("force.phi", Saved::Grid(&phi));
    set.push("mobility.flow.u", Saved::Grid(&magnitude));
    set.push("bodies.state", Saved::Replicated(vec![1.0, 2.0, 0.5]));
    let stamp = Stamp {
        time: 0.5,
        step: 7,
        schedule: Schedule {
            end: 1.0,
            output_every: 0.1,
            checkpoint_every: Some(0.5),
            next_output: 6,
            outputs: 6,
            next_checkpoint: 2,
        },
    };
    let b0 = sent();
    let path = checkpoint::write(comm, &dir, &stamp, "[domain]", &set)?;
    let b1 = sent();
    let file = CheckpointFile::open(comm, &path)?;
    let back = file.load(comm, &slabs.partition)?;
    let b2 = sent();
    let restored = back
        .data
        .scope("force.")
        .grid("phi")
        .ok_or("no phi read back")?;
    if restored.values != phi.owned_values() {
        return Err("the checkpoint read back differs".into());
    }
    let style = FieldPlot {
        title: "traffic",
        label: "|E| (V/m)",
        contour_levels: 24,
        ..FieldPlot::default()
    };
    let b3 = sent();
    plot_cell_field(
        comm,
        &dir.join("picture.png"),
        &grid,
        &magnitude,
        Some(&phi),
        &[],
        &style,
    )?;
    let b4 = sent();
    let line = format!(
        "rank {} columns {} checkpoint_write {} checkpoint_read {} picture {}",
        comm.rank(),
        layout.local_nx(),
        b1 - b0,
        b2 - b1,
        b4 - b3
    );
    // Rank order: each rank prints in turn.
    for r in 0..comm.size() {
        if r == comm.rank() {
            println!("{line}");
            use std::io::Write;
            std::io::stdout().flush()?;
        }
        comm.barrier();
    }
    Ok(())
}

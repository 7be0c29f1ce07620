//! Writes the scene of a large chain-assembly suspension: circles of two radii and ellipses,
//! most of them less conductive than the fluid, placed at random without overlap in a box
//! that grows with the particle count at a fixed cell size and field strength.
//!
//! `chain_suspension [OUT] [SEED] [COUNT] [END] [NX NY]` (defaults
//! `inputs/examples/chains_256.toml`, 1, 256, 3 s; `NX NY` a box of that many cells instead of
//! the square one, for the weak-scaling scenes of `scripts/weak_scaling.sh`). The cell size is 0.8 µm (the smallest semi-axis, 3 µm, spans 3.75 cells;
//! scenes need 3); the box is `n × n` cells with `n = 64 ⌈384 √(COUNT/256) / 64⌉` (384² for
//! 256 particles, 768² for 1024), so the area fraction stays near 13% and every grid is a
//! multiple of 64 (the multigrid halves it to a direct coarse solve). The electrode potentials are ±0.5 V × width / 150 µm, the paper's
//! field E₀ = 1 V / 150 µm whatever the box, so DEP velocities and times to chain match the
//! paper's pairs.
//!
//! Each particle is, with probability 0.4 / 0.4 / 0.2, a circle of radius 3 µm, a
//! circle of radius 4.5 µm, or an ellipse of semi-axes 6 × 3 µm at a random angle; one in
//! eight is more conductive than the fluid (1e-3 S/m), the rest less (1e-5 S/m in 1e-4 S/m).
//! Placement is rejection sampling with the LCG of `random_suspension` (Knuth's MMIX
//! constants, top 53 bits), so a seed always gives the same file. Bounding circles keep at
//! least 4 cells (the default repulsion range) apart and 10 µm from the walls and electrodes.
//! Centres are written to 1e-3 µm, angles to 0.1°; the text is validated as a scene (which
//! recomputes the true gaps) before it is written.

use depsim::scene::{Limits, Scene};
use std::fmt::Write as _;

const H: f64 = 0.8;
const WALL_CLEARANCE: f64 = 10.0;
const GAP_CELLS: f64 = 4.0;

struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn round(x: f64, digits: i32) -> f64 {
    let s = 10f64.powi(digits);
    (x * s).round() / s
}

#[derive(Clone, Copy)]
enum Kind {
    Circle(f64),
    Ellipse { a: f64, b: f64, angle: f64 },
}

struct Body {
    kind: Kind,
    center: [f64; 2],
    conductivity: f64,
}

impl Body {
    fn bounding_radius(&self) -> f64 {
        match self.kind {
            Kind::Circle(r) => r,
            Kind::Ellipse { a, b, .. } => a.max(b),
        }
    }
}

/// Cells per side for `count` particles.
fn cells(count: usize) -> usize {
    let n = 384.0 * (count as f64 / 256.0).sqrt();
    64 * ((n / 64.0).ceil() as usize).max(1)
}

fn place(seed: u64, count: usize, [width, height]: [f64; 2]) -> Result<Vec<Body>, String> {
    let mut rng = Lcg(seed);
    let min_gap = GAP_CELLS * H;
    let mut bodies: Vec<Body> = Vec::new();
    let mut tries = 0;
    while bodies.len() < count {
        tries += 1;
        if tries > 200 * count + 100_000 {
            return Err(format!(
                "placed only {} of {count} particles in {tries} tries",
                bodies.len()
            ));
        }
        let pick = rng.next();
        let kind = if pick < 0.4 {
            Kind::Circle(3.0)
        } else if pick < 0.8 {
            Kind::Circle(4.5)
        } else {
            Kind::Ellipse {
                a: 6.0,
                b: 3.0,
                angle: round(180.0 * rng.next(), 1),
            }
        };
        let conductivity = if rng.next() < 0.125 { 1e-3 } else { 1e-5 };
        let r = match kind {
            Kind::Circle(r) => r,
            Kind::Ellipse { a, .. } => a,
        };
        let span = [width, height].map(|w| w - 2.0 * (WALL_CLEARANCE + r));
        let center = [
            round(WALL_CLEARANCE + r + span[0] * rng.next(), 3),
            round(WALL_CLEARANCE + r + span[1] * rng.next(), 3),
        ];
        let clear = bodies.iter().all(|b| {
            let d = (center[0] - b.center[0]).hypot(center[1] - b.center[1]);
            d - r - b.bounding_radius() >= min_gap
        });
        if clear {
            bodies.push(Body {
                kind,
                center,
                conductivity,
            });
        }
    }
    Ok(bodies)
}

fn scene_text(seed: u64, end: f64, [nx, ny]: [usize; 2], square: bool, bodies: &[Body]) -> String {
    let width = round(nx as f64 * H, 6);
    let height = round(ny as f64 * H, 6);
    let cells = if square {
        String::new()
    } else {
        format!(" {nx} {ny}")
    };
    let v = round(0.5 * width / 150.0, 6);
    let count = bodies.len();
    let more = bodies.iter().filter(|b| b.conductivity > 1e-4).count();
    let mut s = format!(
        "# A chain-assembly suspension of {count} particles ({more} of them 1e-3 S/m, the rest 1e-5 S/m,\n\
         # in 1e-4 S/m fluid): circles of radius 3 and 4.5 µm and 6 x 3 µm ellipses, written by\n\
         # `cargo run --release --example chain_suspension --\n\
         # inputs/examples/chains_{count}.toml {seed} {count} {end}{cells}`;\n\
         # do not edit by hand. Cells of 0.8 µm; bounding circles at least 4 cells apart and\n\
         # 10 µm from the walls; ±{v} V across {width} µm is the paper's field, 1 V / 150 µm.\n\
         #\n\
         # What to expect: electrically similar neighbours attract along the field and repel\n\
         # across it, so most particles assemble into chains parallel to the field (x); the\n\
         # few more conductive ones pair across the field with their less conductive neighbours.\n\
         [domain]\nwidth = {width}\nheight = {height}\ncells = [{nx}, {ny}]\n\n\
         [electric]\nleft_potential = -{v}\nright_potential = {v}\n\n\
         [fluid]\nconductivity = 1e-4\n"
    );
    for b in bodies {
        let [x, y] = b.center;
        match b.kind {
            Kind::Circle(r) => {
                let _ = write!(s, "\n[[particles]]\nshape = \"circle\"\nradius = {r}\n");
            }
            Kind::Ellipse { a, b, angle } => {
                let _ = write!(
                    s,
                    "\n[[particles]]\nshape = \"ellipse\"\nsemi_axes = [{a}, {b}]\nangle = {angle}\n"
                );
            }
        }
        let _ = writeln!(
            s,
            "center = [{x:.3}, {y:.3}]\nconductivity = {:e}",
            b.conductivity
        );
    }
    let _ = write!(
        s,
        "\n[time]\nend = {end}\nmax_step = 0.05\n\n\
         [output]\ndirectory = \"out/chains_{count}\"\nevery = 0.25\ncheckpoint_every = 0.5\n"
    );
    s
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let fail = |msg: String| -> ! {
        eprintln!("chain_suspension: {msg}");
        std::process::exit(1)
    };
    let out = args
        .first()
        .cloned()
        .unwrap_or_else(|| "inputs/examples/chains_256.toml".into());
    let seed: u64 = args.get(1).map_or(1, |s| {
        s.parse()
            .unwrap_or_else(|_| fail(format!("SEED: not an integer: {s}")))
    });
    let count: usize = args.get(2).map_or(256, |s| {
        s.parse()
            .unwrap_or_else(|_| fail(format!("COUNT: not an integer: {s}")))
    });
    let end: f64 = args.get(3).map_or(3.0, |s| {
        s.parse()
            .ok()
            .filter(|e: &f64| e.is_finite() && *e > 0.0)
            .unwrap_or_else(|| fail(format!("END: not a positive number of seconds: {s}")))
    });
    let box_cells = match (args.get(4), args.get(5)) {
        (None, None) => [cells(count); 2],
        (Some(x), Some(y)) => [x, y].map(|v| {
            v.parse()
                .ok()
                .filter(|&n: &usize| n >= 64 && n % 64 == 0)
                .unwrap_or_else(|| fail(format!("NX NY: multiples of 64 cells, got {v}")))
        }),
        _ => fail("give both NX and NY, or neither".into()),
    };
    let square = args.len() < 5;
    let size = box_cells.map(|n| round(n as f64 * H, 6));
    let bodies = place(seed, count, size).unwrap_or_else(|e| fail(e));
    let text = scene_text(seed, end, box_cells, square, &bodies);
    let scene = Scene::from_toml(&text, &out, &Limits::serial())
        .unwrap_or_else(|e| fail(format!("generated scene is invalid:\n{e}")));
    let gap = scene.min_gap().unwrap_or(f64::INFINITY);
    std::fs::write(&out, text).unwrap_or_else(|e| fail(format!("{out}: {e}")));
    println!(
        "{out}: {} particles in a {:.1} x {:.1} µm box of {} x {} cells, closest surface gap {:.3} µm ({:.2} cells)",
        bodies.len(),
        scene.grid.width * 1e6,
        scene.grid.height * 1e6,
        box_cells[0],
        box_cells[1],
        gap * 1e6,
        gap / scene.grid.h
    );
}

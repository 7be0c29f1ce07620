//! Writes the scene of a random suspension: circles of mixed sizes, all less conductive than
//! the fluid (electrically similar, so they assemble into chains along the field), placed at
//! random without overlap in the paper's 150 µm box at 256² cells.
//!
//! `random_suspension [OUT] [SEED] [COUNT]` (defaults `inputs/examples/random_suspension.toml`,
//! 1, 30). Placement is rejection sampling driven by a 64-bit linear congruential generator
//! (Knuth's MMIX constants; the top 53 bits give a uniform number in [0, 1)), so a seed always
//! gives the same file. Each circle has radius 3, 4.5 or 6 µm (5.1 to 10.2 cells); its surface
//! keeps at least 4 cells (2.34 µm, the default repulsion range) from every other and 10 µm
//! from the walls and electrodes. Centres are written to 1e-3 µm and the gaps are checked
//! again after rounding; the text is validated as a scene before it is written.

use depsim::scene::{Limits, Scene};

const WIDTH: f64 = 150.0;
const CELLS: usize = 256;
const RADII: [f64; 3] = [3.0, 4.5, 6.0];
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

fn round3(x: f64) -> f64 {
    (x * 1e3).round() / 1e3
}

/// Circles (x, y, r) in µm, `count` of them, or an error if the box fills first.
fn place(seed: u64, count: usize) -> Result<Vec<[f64; 3]>, String> {
    let mut rng = Lcg(seed);
    let min_gap = GAP_CELLS * WIDTH / CELLS as f64;
    let mut circles: Vec<[f64; 3]> = Vec::new();
    let mut tries = 0;
    while circles.len() < count {
        tries += 1;
        if tries > 100_000 {
            return Err(format!(
                "placed only {} of {count} circles in 100000 tries",
                circles.len()
            ));
        }
        let r = RADII[((rng.next() * RADII.len() as f64) as usize).min(RADII.len() - 1)];
        let span = WIDTH - 2.0 * (WALL_CLEARANCE + r);
        let x = round3(WALL_CLEARANCE + r + span * rng.next());
        let y = round3(WALL_CLEARANCE + r + span * rng.next());
        let clear = circles
            .iter()
            .all(|c| (x - c[0]).hypot(y - c[1]) - r - c[2] >= min_gap);
        if clear {
            circles.push([x, y, r]);
        }
    }
    Ok(circles)
}

fn scene_text(seed: u64, circles: &[[f64; 3]]) -> String {
    let mut s = format!(
        "# A random suspension of {n} circles (radius 3, 4.5 or 6 µm, all 1e-5 S/m in 1e-4 S/m\n\
         # fluid: electrically similar), written by `cargo run --release --example\n\
         # random_suspension -- inputs/examples/random_suspension.toml {seed} {n}`; do not edit by\n\
         # hand. Surface gaps at least 4 cells, walls at least 10 µm away.\n\
         #\n\
         # What to expect: neighbours attract along the field and repel across it, so the circles\n\
         # assemble into chains parallel to the field (x), short ones first.\n\
         [domain]\nwidth = {WIDTH}\nheight = {WIDTH}\ncells = [{CELLS}, {CELLS}]\n\n\
         [electric]\nleft_potential = -0.5\nright_potential = 0.5\n\n\
         [fluid]\nconductivity = 1e-4\n",
        n = circles.len()
    );
    for [x, y, r] in circles {
        s.push_str(&format!(
            "\n[[particles]]\nshape = \"circle\"\nradius = {r}\ncenter = [{x:.3}, {y:.3}]\nconductivity = 1e-5\n"
        ));
    }
    s.push_str(
        "\n[time]\nend = 10.0\nmax_step = 0.05\n\n\
         [output]\ndirectory = \"out/random_suspension\"\nevery = 0.25\ncheckpoint_every = 1.0\n",
    );
    s
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let out = args
        .first()
        .cloned()
        .unwrap_or_else(|| "inputs/examples/random_suspension.toml".into());
    let seed: u64 = args
        .get(1)
        .map_or(1, |s| s.parse().expect("SEED: an integer"));
    let count: usize = args
        .get(2)
        .map_or(30, |s| s.parse().expect("COUNT: an integer"));
    let circles = place(seed, count).unwrap_or_else(|e| {
        eprintln!("random_suspension: {e}");
        std::process::exit(1)
    });
    let text = scene_text(seed, &circles);
    let scene = Scene::from_toml(&text, &out, &Limits::serial()).unwrap_or_else(|e| {
        eprintln!("random_suspension: generated scene is invalid:\n{e}");
        std::process::exit(1)
    });
    let gap = scene.min_gap().unwrap_or(f64::INFINITY);
    std::fs::write(&out, text).unwrap_or_else(|e| {
        eprintln!("random_suspension: {out}: {e}");
        std::process::exit(1)
    });
    println!(
        "{out}: {} circles, closest surface gap {:.3} µm ({:.2} cells)",
        circles.len(),
        gap * 1e6,
        gap / scene.grid.h
    );
}

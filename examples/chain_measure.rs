//! How far a suspension has assembled into chains, from a run's `trajectories.csv`.
//!
//! `chain_measure SCENE TRAJECTORIES [EVERY]` prints a markdown table with one row per output
//! time (every `EVERY`-th, default 1, the last always). Particles i and j are *bonded along θ₀*
//! when the line of centres is within ±15° of θ₀ and their centres are within 1.2 contact
//! distances of the separation the repulsion holds them at,
//! `|c_j − c_i| ≤ 1.2 (e_i + e_j) + range`, with `e_k` the extent of particle k along the line
//! of centres (its support function: the radius for a circle, between the semi-axes for an
//! ellipse; `e_i + e_j` is the centre distance at which the two would touch if they slid
//! together along that line, exact for circles) and `range` the scene's repulsion range
//! (4 cells by default): DEP attraction is about 1e-3 of the repulsion strength, so the
//! repulsion `strength (1 − gap/range)²` stops touching neighbours at a gap just below `range`.
//! Columns:
//!
//! - `chained ∥`: fraction of particles with at least one bond along the field (θ₀ = 0);
//! - `chained ⊥`: the same across the field (θ₀ = 90°), the control: an isotropic suspension
//!   has about as many of one as of the other, chains along the field have far more ∥;
//! - `longest ∥`: particles in the largest connected cluster of bonds along the field;
//! - `mean ∥`: the mean chain length, particles per connected cluster of bonds along the field
//!   (clusters of at least two), the chained particles over the number of chains;
//! - `bonds ∥`, `bonds ⊥`: bond counts.

use depsim::dynamics::stepper::BodyState;
use depsim::geometry::Vec2;
use depsim::io::trajectory;
use depsim::scene::{Limits, Scene};

const REACH: f64 = 1.2;
const CONE_DEG: f64 = 15.0;

/// Bonds (i < j) along the direction `theta0` (radians).
fn bonds(scene: &Scene, states: &[BodyState], theta0: f64) -> Vec<(usize, usize)> {
    let extent = |k: usize, dir: Vec2| {
        let s = &states[k];
        // Body frame of particle k: rotate the world direction by −angle.
        let (c, sn) = (s.angle.cos(), s.angle.sin());
        let body = [c * dir[0] + sn * dir[1], -sn * dir[0] + c * dir[1]];
        scene.particles[k].body.shape.extent(body)
    };
    let reach = scene
        .particles
        .iter()
        .map(|p| p.body.shape.bounding_radius())
        .fold(0.0, f64::max);
    let range = scene.repulsion.range;
    let mut out = Vec::new();
    for i in 0..states.len() {
        for j in i + 1..states.len() {
            let (a, b) = (states[i].center, states[j].center);
            let d = [b[0] - a[0], b[1] - a[1]];
            let r = d[0].hypot(d[1]);
            if r > 2.0 * REACH * reach + range || r == 0.0 {
                continue;
            }
            let u = [d[0] / r, d[1] / r];
            let contact = extent(i, u) + extent(j, [-u[0], -u[1]]);
            let off = (d[1].atan2(d[0]) - theta0).rem_euclid(std::f64::consts::PI);
            let off = off.min(std::f64::consts::PI - off).to_degrees();
            if r <= REACH * contact + range && off <= CONE_DEG {
                out.push((i, j));
            }
        }
    }
    out
}

fn find(parent: &mut [usize], mut k: usize) -> usize {
    while parent[k] != k {
        parent[k] = parent[parent[k]];
        k = parent[k];
    }
    k
}

/// Particles with a bond, the size of the largest bonded cluster, and the number of clusters
/// (of at least two particles).
fn cover(n: usize, bonds: &[(usize, usize)]) -> (usize, usize, usize) {
    let mut parent: Vec<usize> = (0..n).collect();
    let mut has = vec![false; n];
    for &(i, j) in bonds {
        has[i] = true;
        has[j] = true;
        let (a, b) = (find(&mut parent, i), find(&mut parent, j));
        parent[a.max(b)] = a.min(b);
    }
    let mut size = vec![0usize; n];
    for k in 0..n {
        let r = find(&mut parent, k);
        size[r] += 1;
    }
    let clusters = size.iter().filter(|&&s| s >= 2).count();
    let largest = if bonds.is_empty() {
        0
    } else {
        size.into_iter().max().unwrap_or(0)
    };
    (has.iter().filter(|&&b| b).count(), largest, clusters)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let fail = |msg: String| -> ! {
        eprintln!("chain_measure: {msg}");
        std::process::exit(1)
    };
    let (Some(scene_path), Some(traj)) = (args.first(), args.get(1)) else {
        fail("usage: chain_measure SCENE TRAJECTORIES [EVERY]".into())
    };
    let every: usize = args.get(2).map_or(1, |s| {
        s.parse()
            .ok()
            .filter(|&e| e > 0)
            .unwrap_or_else(|| fail(format!("EVERY: not a positive integer: {s}")))
    });
    let scene = Scene::load(std::path::Path::new(scene_path), &Limits::serial())
        .unwrap_or_else(|e| fail(format!("{e}")));
    let history = trajectory::read(std::path::Path::new(traj)).unwrap_or_else(|e| fail(e));
    if history
        .first()
        .is_some_and(|(_, s, _)| s.len() != scene.particles.len())
    {
        fail(format!(
            "{traj}: rows for {} particles, the scene has {}",
            history[0].1.len(),
            scene.particles.len()
        ));
    }
    println!("| t (s) | chained ∥ | chained ⊥ | longest ∥ | mean ∥ | bonds ∥ | bonds ⊥ |");
    println!("|---|---|---|---|---|---|---|");
    let last = history.len().saturating_sub(1);
    for (k, (t, states, _)) in history.iter().enumerate() {
        if k % every != 0 && k != last {
            continue;
        }
        let n = states.len();
        let par = bonds(&scene, states, 0.0);
        let per = bonds(&scene, states, std::f64::consts::FRAC_PI_2);
        let (cp, longest, chains) = cover(n, &par);
        let (cq, _, _) = cover(n, &per);
        let mean = if chains == 0 {
            0.0
        } else {
            cp as f64 / chains as f64
        };
        println!(
            "| {t} | {:.3} | {:.3} | {longest} | {mean:.2} | {} | {} |",
            cp as f64 / n as f64,
            cq as f64 / n as f64,
            par.len(),
            per.len()
        );
    }
}

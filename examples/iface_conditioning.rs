//! Conditioning of the interface coupling's constraint system (docs/hydrodynamics.md §11).
//!
//! `cargo run --release --example iface_conditioning -- lone NX R_CELLS [KEY=VALUE ...]`:
//! one circle of R_CELLS cells radius in an NX² box (h = 1 µm); the dense control mobility
//! `M` (2n x 2n, one Fourier solve per column), its singular values, and the singular values
//! of the right-preconditioned saddle operator `A P⁻¹`.
//!
//! `... lattice NX COUNT R_UM [KEY=VALUE ...]`: COUNT circles of R_UM µm on the lattice of
//! `scripts/performance.sh`'s far scene (300 µm box), a unit force along x on each; the
//! constraint solve's iterations, residual and seconds.
//!
//! Keys: `spacing` (control spacing, cells), `min` (least control count), `blob` (the
//! preconditioner blob per control spacing), `cutoff`, `rtol`, `iters`.

use decomposition::Environment;
use depsim::geometry::{Circle, Pose};
use depsim::grid::{Grid, SlabGrid};
use depsim::physics::hydrodynamics::sharp::{SharpFlow, SharpGeometry};
use depsim::physics::Particle;
use depsim::solvers::krylov::KrylovParams;
use depsim::solvers::rigid::{self, BlobModel, RigidPreconditioner};
use depsim::solvers::stokes::StokesSolver;
use nalgebra::DMatrix;
use std::collections::HashMap;
use std::sync::Arc;
use std::time::Instant;

const UM: f64 = 1e-6;

fn fmt(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.3e}"))
        .collect::<Vec<_>>()
        .join(" ")
}

fn main() {
    let env = Environment::init().expect("MPI");
    let comm = env.comm();
    let args: Vec<String> = std::env::args().collect();
    let mode = args[1].as_str();
    let nx: usize = args[2].parse().unwrap();
    let tail = if mode == "lone" { 4 } else { 5 };
    let kv: HashMap<String, f64> = args[tail..]
        .iter()
        .map(|a| {
            let (k, v) = a.split_once('=').unwrap();
            (k.to_string(), v.parse().unwrap())
        })
        .collect();
    let opt = |k: &str, d: f64| kv.get(k).copied().unwrap_or(d);
    let spacing = opt("spacing", 2.0);
    let min = opt(
        "min",
        depsim::physics::hydrodynamics::sharp::MIN_CONTROLS as f64,
    ) as usize;
    let (width, particles) = if mode == "lone" {
        let r: f64 = args[3].parse().unwrap();
        let w = nx as f64 * UM;
        let c = [0.5 * w + 0.37 * UM, 0.5 * w + 0.21 * UM];
        let p = Particle::new(Arc::new(Circle::new(r * UM)), Pose::new(c, 0.0), 1e-5);
        (w, vec![p])
    } else {
        let count: usize = args[3].parse().unwrap();
        let r: f64 = args[4].parse().unwrap();
        let k = ((count as f64).sqrt() + 0.5) as usize;
        let sp = 300.0 / (k + 1) as f64;
        let mut ps = vec![];
        for i in 1..=k {
            for j in 1..=k {
                let x = sp * i as f64;
                let y = sp * j as f64 + 0.37 * (x % 7.0);
                ps.push(Particle::new(
                    Arc::new(Circle::new(r * UM)),
                    Pose::new([x * UM, y * UM], 0.0),
                    1e-5,
                ));
            }
        }
        (300.0 * UM, ps)
    };
    let grid = Grid::new(width, width, nx, nx);
    let slab = SlabGrid::new(grid, comm, 2).expect("slab");
    let h = slab.grid.h;
    let geo = SharpGeometry::with_min_count(comm, &slab, &particles, spacing, min).unwrap();
    let nc = geo.len();
    let blob = BlobModel {
        epsilon: opt("blob", 0.25) * spacing,
        cutoff: opt("cutoff", 16.0),
    };
    let pre = RigidPreconditioner::new(geo.bodies(), blob).unwrap();
    let mut stokes = StokesSolver::new(&slab, depsim::physics::NetFlux::Free).unwrap();
    let mut flow = SharpFlow::new(&geo, &mut stokes);
    let per = particles[0].body.shape.perimeter() / h;
    println!(
        "bodies {} controls {} (body 0: {}, spacing {:.3} cells, radius {:.3} cells)",
        particles.len(),
        nc,
        geo.offsets[1],
        per / geo.offsets[1] as f64,
        per / std::f64::consts::TAU
    );
    if mode == "lone" {
        let n2 = 2 * nc;
        let mut m = DMatrix::<f64>::zeros(n2, n2);
        for j in 0..n2 {
            let mut e = vec![0.0; n2];
            e[j] = 1.0;
            let v = flow.constraint_response_global(comm, &e);
            for i in 0..n2 {
                m[(i, j)] = v[i];
            }
        }
        let sv = m.clone().svd(true, true);
        let mut s: Vec<f64> = sv.singular_values.iter().copied().collect();
        s.sort_by(|a, b| b.partial_cmp(a).unwrap());
        println!("M singular values: {}", fmt(&s));
        let sym = (&m - m.transpose()).norm() / m.norm();
        println!("M asymmetry |M - Mᵀ|/|M| = {sym:.3e}");
        // The smallest singular vector's Fourier content in normal and tangential parts.
        let imin = (0..n2)
            .min_by(|&a, &b| {
                sv.singular_values[a]
                    .partial_cmp(&sv.singular_values[b])
                    .unwrap()
            })
            .unwrap();
        let vt = sv.v_t.as_ref().unwrap();
        let c = geo.control(0).expect("one rank reads every body");
        let (mut fnv, mut ftv) = (vec![], vec![]);
        for (a, nrm) in c.normal.iter().enumerate() {
            let (x, y) = (vt[(imin, 2 * a)], vt[(imin, 2 * a + 1)]);
            fnv.push(x * nrm[0] + y * nrm[1]);
            ftv.push(-x * nrm[1] + y * nrm[0]);
        }
        println!("smallest mode: F_n {:.3?}", fnv);
        println!("               F_t {:.3?}", ftv);
        // Saddle operator and preconditioner, dense.
        let nt = n2 + 3;
        let bodies = pre.bodies().to_vec();
        let mut a = DMatrix::<f64>::zeros(nt, nt);
        let mut p = DMatrix::<f64>::zeros(nt, nt);
        for j in 0..nt {
            let mut e = vec![0.0; nt];
            e[j] = 1.0;
            let mut z = vec![0.0; nt];
            pre.apply(&e, &mut z);
            for i in 0..nt {
                p[(i, j)] = z[i];
            }
        }
        for j in 0..nt {
            for i in 0..n2 {
                a[(i, j)] = if j < n2 { m[(i, j)] } else { 0.0 };
            }
        }
        let kr = |r: [f64; 2]| [[1.0, 0.0, -r[1]], [0.0, 1.0, r[0]]];
        for (q, rr) in bodies[0].rel.iter().enumerate() {
            let k = kr(*rr);
            for cc in 0..2 {
                for jj in 0..3 {
                    a[(2 * q + cc, n2 + jj)] = -k[cc][jj];
                    a[(n2 + jj, 2 * q + cc)] = -k[cc][jj];
                }
            }
        }
        let ap = &a * &p;
        let mut s: Vec<f64> = ap
            .clone()
            .svd(false, false)
            .singular_values
            .iter()
            .copied()
            .collect();
        s.sort_by(|a, b| b.partial_cmp(a).unwrap());
        println!("A P⁻¹ singular values: {}", fmt(&s));
        let ev = ap.complex_eigenvalues();
        let mut ev: Vec<(f64, f64)> = ev.iter().map(|z| (z.re, z.im)).collect();
        ev.sort_by(|a, b| {
            (a.0 * a.0 + a.1 * a.1)
                .partial_cmp(&(b.0 * b.0 + b.1 * b.1))
                .unwrap()
        });
        println!("A P⁻¹ eigenvalues (smallest 8): {:.3?}", &ev[..8]);
        println!("A P⁻¹ eigenvalues (largest 4): {:.3?}", &ev[ev.len() - 4..]);
    } else {
        let loads: Vec<[f64; 3]> = vec![[1.0, 0.0, 0.0]; particles.len()];
        let params = KrylovParams {
            rtol: opt("rtol", 1e-8),
            atol: 0.0,
            max_iters: opt("iters", 500.0) as usize,
            restart: 200,
        };
        let mut x = vec![];
        let mut solves = 0;
        let mut t_solve = 0.0;
        let t0 = Instant::now();
        let rep = rigid::solve(
            &pre,
            |lam, _| {
                solves += 1;
                let t = Instant::now();
                let v = flow.constraint_response_global(comm, lam);
                t_solve += t.elapsed().as_secs_f64();
                v
            },
            &[],
            &loads,
            &mut x,
            &params,
            (0.0, 0.0),
        );
        println!(
            "iterations {} residual {:.3e} converged {} products {} seconds {:.2} (products {:.2})",
            rep.iterations,
            rep.residual / rep.rhs_norm,
            rep.converged,
            solves,
            t0.elapsed().as_secs_f64(),
            t_solve
        );
    }
}

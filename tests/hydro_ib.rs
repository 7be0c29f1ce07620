//! Immersed-boundary transfer: spreading is the transpose of interpolation (walls and the
//! periodic seam included), interpolation is exact for fields linear in x, and the spread
//! force sums to the marker force.

use decomposition::{Environment, Field, Stagger};
use depsim::grid::{Grid, SlabGrid};
use depsim::operators::ib::MarkerCloud;
use depsim::solvers::stokes::GHOST;

#[test]
fn spreading_is_the_adjoint_of_interpolation() {
    let env = Environment::init().unwrap();
    let comm = env.comm();
    let grid = Grid::new(32e-6, 16e-6, 32, 16);
    let h = grid.h;
    let slab = SlabGrid::new(grid, comm, GHOST).unwrap();
    let lu = slab.layout(Stagger::FaceX, GHOST, true).unwrap();
    let lv = slab.layout(Stagger::FaceY, GHOST, true).unwrap();
    // Markers near both walls (within the kernel's reach), across the seam, and inside.
    let pos: Vec<[f64; 2]> = (0..40)
        .map(|m| {
            let t = m as f64;
            [((t * 7.31) % 32.0 - 1.5) * h, (0.2 + (t * 3.77) % 15.6) * h]
        })
        .collect();
    // Each rank holds the markers it owns.
    let (cloud, owned) = MarkerCloud::owned_of(&slab, &pos);
    let forces: Vec<[f64; 2]> = (0..40)
        .map(|m| [((m * 13) % 7) as f64 - 3.0, ((m * 5) % 11) as f64 - 5.0])
        .collect();
    let local_forces: Vec<[f64; 2]> = owned.iter().map(|&m| forces[m]).collect();
    let mut u = Field::from_fn(lu.clone(), |i, j| ((i * 3 + j * 7) % 13) as f64 - 6.0);
    let mut v = Field::from_fn(lv.clone(), |i, j| {
        if j == 0 || j == 16 {
            0.0
        } else {
            ((i * 5 + j * 11) % 17) as f64 - 8.0
        }
    });
    let (u0, v0) = (u.clone(), v.clone());
    let vel = cloud.interpolate(comm, &mut u, &mut v);
    let (mut fu, mut fv) = (Field::zeros(lu), Field::zeros(lv));
    cloud.spread(comm, &local_forces, &mut fu, &mut fv);
    let products: Vec<f64> = vel
        .iter()
        .zip(&local_forces)
        .map(|(a, f)| a[0] * f[0] + a[1] * f[1])
        .collect();
    let lhs = comm.exact_sum(&products);
    let dot = |a: &Field, b: &Field| {
        let parts = a.column_sums(|x, i, j| x * b[(i as isize, j as isize)]);
        comm.ordered_sum(&parts)
    };
    let rhs = dot(&u0, &fu) + dot(&v0, &fv);
    // Exact up to the fixed-point rounding of spreading: each of the 16 contributions per
    // marker and component moves by at most q/2, q = 2^(⌈log2 B⌉ + 1 − 50), B = Σ|F|, and
    // |u| ≤ 8.
    let b = forces
        .iter()
        .map(|f| f[0].abs())
        .sum::<f64>()
        .max(forces.iter().map(|f| f[1].abs()).sum::<f64>());
    let q = 2f64.powi(b.log2().ceil() as i32 + 1 - 50);
    let bound = 40.0 * 16.0 * 2.0 * 0.5 * q * 8.0;
    println!("<J u, F> = {lhs}, <u, S F> = {rhs}, rounding bound {bound:.1e}");
    assert!((lhs - rhs).abs() <= bound, "{lhs} vs {rhs}");

    // Away from the walls the spread force sums to the marker force.
    let (inner, held) = MarkerCloud::owned_of(&slab, &[[10.3 * h, 7.6 * h]]);
    let one = vec![[1.5, -0.5]; held.len()];
    inner.spread(comm, &one, &mut fu, &mut fv);
    let total = [
        dot(&fu, &Field::from_fn(fu.layout().clone(), |_, _| 1.0)),
        dot(&fv, &Field::from_fn(fv.layout().clone(), |_, _| 1.0)),
    ];
    assert!(
        (total[0] - 1.5).abs() < 1e-14 && (total[1] + 0.5).abs() < 1e-14,
        "{total:?}"
    );

    // Interpolation reproduces a field linear in x exactly (the kernel's first moment).
    let mut lin = Field::from_fn(fu.layout().clone(), |i, _| 2.0 + 0.25 * i as f64);
    let mut zero = Field::zeros(fv.layout().clone());
    let (p, held) = MarkerCloud::owned_of(&slab, &[[12.37 * h, 8.1 * h]]);
    let got = p.interpolate(comm, &mut lin, &mut zero);
    assert_eq!(got.len(), held.len());
    for g in got {
        assert!((g[0] - (2.0 + 0.25 * 12.37)).abs() < 1e-13, "{g:?}");
    }
}

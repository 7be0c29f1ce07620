//! DEP forces: a single particle in a uniform field feels none; far-apart circles follow the
//! induced-dipole law (DESIGN §6); symmetric scenes give symmetric forces; circles feel no
//! torque; surface and contour integrals agree; bad input is rejected with a clear error.

mod electric_common;

use decomposition::{Comm, Environment};
use depsim::geometry::{Circle, Ellipse};
use depsim::grid::{Grid, SlabGrid};
use depsim::physics::electrostatics::{
    solve_forces, ElectricOptions, ElectricSolution, ElectricSolver,
};
use depsim::physics::multipole::{Cylinder, MultipoleSolution};
use depsim::physics::{FluidParams, Particle};
use electric_common::*;
use std::f64::consts::PI;
use std::sync::Arc;

fn solve_uniform(
    comm: &Comm,
    n: usize,
    fl: &FluidParams,
    ps: &[Particle],
    e0: f64,
) -> ElectricSolution {
    solve_with_data(comm, n, fl, ps, Arc::new(move |x: [f64; 2]| -e0 * x[0]))
}

fn solve_with_data(
    comm: &Comm,
    n: usize,
    fl: &FluidParams,
    ps: &[Particle],
    data: depsim::physics::electrostatics::BoundaryFunction,
) -> ElectricSolution {
    let grid = Grid::new(1.0, 1.0, n, n);
    let slab = SlabGrid::new(grid, comm, 5).unwrap();
    let opts = ElectricOptions {
        exact_boundary: Some(data),
        ..Default::default()
    };
    solve_forces(&slab, comm, &electrodes(0.0, 0.0), fl, ps, opts).unwrap()
}

fn norm(v: [f64; 2]) -> f64 {
    v[0].hypot(v[1])
}

fn single_particle_feels_no_force(comm: &Comm) {
    let fl = fluid(1.0, 1.0);
    let a = 0.1;
    let mut prev = f64::INFINITY;
    let mut last = (0.0, 0.0);
    for n in [64, 128, 256] {
        // Off-centre and off-grid, with the exact unbounded solution on the box sides.
        let ex = ExactCircle {
            c: [0.4731, 0.5212],
            a,
            k: (0.1 - 1.0) / (0.1 + 1.0),
            e0: 1.0,
        };
        let c = ex.c;
        let sol = solve_with_data(
            comm,
            n,
            &fl,
            &[circle(c, a, 0.1)],
            Arc::new(move |x| ex.phi(x)),
        );
        let scale = fl.permittivity() * a;
        let f = &sol.forces[0];
        let (rs, rc) = (norm(f.force) / scale, norm(f.contour_force) / scale);
        println!("single particle n = {n}: |F|/(eps E0^2 a) surface {rs:.2e} contour {rc:.2e}, torque {:.2e}", f.torque / (scale * a));
        // Measured: surface 1.0e-2, 7.2e-4, 1.6e-4; contour 2.8e-3, 3.7e-4, 2.5e-5.
        assert!(rs < 2e-2 && rc < 5e-3, "n = {n}: {rs} {rc}");
        assert!(rs < prev, "net force does not decrease with refinement");
        assert!((f.torque / (scale * a)).abs() < 1e-3);
        prev = rs;
        last = (rs, rc);
    }
    assert!(last.0 < 5e-4 && last.1 < 1e-4, "finest grid: {last:?}");
}

/// DESIGN §6 on particle 2 (r̂ from 1 to 2 at θ from the field).
#[allow(clippy::too_many_arguments)]
fn dipole_force(
    eps: f64,
    k1: f64,
    k2: f64,
    a1: f64,
    a2: f64,
    e0: f64,
    r: f64,
    th: f64,
) -> [f64; 2] {
    let s = -4.0 * PI * eps * k1 * k2 * a1 * a1 * a2 * a2 * e0 * e0 / r.powi(3);
    let (fr, ft) = (s * (2.0 * th).cos(), s * (2.0 * th).sin());
    [fr * th.cos() - ft * th.sin(), fr * th.sin() + ft * th.cos()]
}

fn far_pair_follows_dipole_law(comm: &Comm) {
    let fl = fluid(1.0, 1.0);
    let (a, r, sp) = (0.03, 0.2, 0.1);
    let k = (sp - 1.0) / (sp + 1.0);
    for th in [0.0, PI / 4.0, PI / 2.0] {
        let c = [0.5013, 0.4991];
        let p1 = [c[0] - 0.5 * r * th.cos(), c[1] - 0.5 * r * th.sin()];
        let p2 = [c[0] + 0.5 * r * th.cos(), c[1] + 0.5 * r * th.sin()];
        let sol = solve_uniform(comm, 256, &fl, &[circle(p1, a, sp), circle(p2, a, sp)], 1.0);
        let d = dipole_force(fl.permittivity(), k, k, a, a, 1.0, r, th);
        let f = sol.forces[1].contour_force;
        let fs = sol.forces[1].force;
        let err = norm([f[0] - d[0], f[1] - d[1]]) / norm(d);
        let errs = norm([fs[0] - d[0], fs[1] - d[1]]) / norm(d);
        println!("dipole theta = {th:.3}: contour {f:?} surface {fs:?} dipole {d:?} rel err contour {err:.3} surface {errs:.3}");
        // Dipole law neglects O((a/r)^2) multipoles (~2–5% here) and images in the box.
        assert!(err < 0.1, "theta {th}: contour force {f:?} vs dipole {d:?}");
        // The surface integral resolves a ≈ 7.7 h only: its net force is a small
        // difference of large tractions (see docs/electric.md).
        assert!(
            errs < 0.35,
            "theta {th}: surface force {fs:?} vs dipole {d:?}"
        );
        // Particle 1 feels the opposite dipole force (the exact data make the box neutral),
        // to the same tolerance as particle 2.
        let f1 = sol.forces[0].contour_force;
        assert!(
            norm([f1[0] + d[0], f1[1] + d[1]]) < 0.1 * norm(d),
            "theta {th}: reaction {f1:?} vs dipole {d:?}"
        );
    }
}

fn paper_scene(comm: &Comm, n: usize, ps: &[Particle]) -> ElectricSolution {
    let w = 150e-6;
    let slab = SlabGrid::new(Grid::new(w, w, n, n), comm, 5).unwrap();
    solve_forces(
        &slab,
        comm,
        &electrodes(-0.5, 0.5),
        &fluid(1e-4, 80.0),
        ps,
        ElectricOptions::default(),
    )
    .unwrap()
}

fn symmetric_scenes_give_symmetric_forces(comm: &Comm) {
    let um = 1e-6;
    let w = 150.0 * um;
    // The discretisation is symmetric; differences come from the solver tolerance
    // (relative residual 1e-7).
    // Mirror in y = H/2: two equal circles above and below the mid-line.
    let ps = vec![
        circle([0.47 * w, 0.5 * w - 12.0 * um], 6.0 * um, 1e-5),
        circle([0.47 * w, 0.5 * w + 12.0 * um], 6.0 * um, 1e-5),
    ];
    let s = paper_scene(comm, 128, &ps);
    let (f0, f1) = (s.forces[0].force, s.forces[1].force);
    let sc = norm(f0);
    println!("mirror: {f0:?} {f1:?}");
    assert!((f0[0] - f1[0]).abs() < 1e-6 * sc && (f0[1] + f1[1]).abs() < 1e-6 * sc);
    assert!(
        f0[1] < 0.0,
        "perpendicular to the field, similar particles repel"
    );
    // 180° rotation about the box centre: two equal tilted ellipses.
    let e = Arc::new(Ellipse::new(9.0 * um, 4.5 * um));
    let c = 0.5 * w;
    let v = [9.0 * um, 7.0 * um];
    let ps = vec![
        particle(e.clone(), [c - v[0], c - v[1]], 0.4, 1e-5),
        particle(e, [c + v[0], c + v[1]], 0.4 + PI, 1e-5),
    ];
    let s = paper_scene(comm, 128, &ps);
    let (a, b) = (&s.forces[0], &s.forces[1]);
    println!(
        "rotation: {:?} {:?} torques {:e} {:e}",
        a.force, b.force, a.torque, b.torque
    );
    let sc = norm(a.force);
    assert!(norm([a.force[0] + b.force[0], a.force[1] + b.force[1]]) < 1e-6 * sc);
    assert!((a.torque - b.torque).abs() < 1e-6 * a.torque.abs());
    assert!(a.torque.abs() > 0.0);
}

fn paper_pair_surface_and_contour_agree(comm: &Comm) {
    let um = 1e-6;
    let (w, d, th) = (150.0 * um, 21.25 * um, PI / 4.0);
    let c = 0.5 * w;
    let ps = vec![
        circle(
            [c - 0.5 * d * th.cos(), c - 0.5 * d * th.sin()],
            9.0 * um,
            1e-5,
        ),
        circle(
            [c + 0.5 * d * th.cos(), c + 0.5 * d * th.sin()],
            4.5 * um,
            1e-5,
        ),
    ];
    let s = paper_scene(comm, 256, &ps);
    let eps = fluid(1e-4, 80.0).permittivity();
    let e0: f64 = 1.0 / w;
    for (k, f) in s.forces.iter().enumerate() {
        let rel = norm([
            f.force[0] - f.contour_force[0],
            f.force[1] - f.contour_force[1],
        ]) / norm(f.contour_force);
        let a = if k == 0 { 9.0 * um } else { 4.5 * um };
        let tscale = eps * e0 * e0 * a * a;
        println!(
            "2c particle {k}: surface {:?} contour {:?} rel diff {rel:.3}, torque/scale {:.1e}",
            f.force,
            f.contour_force,
            f.torque / tscale
        );
        assert!(
            rel < 0.06,
            "particle {k}: surface and contour forces differ by {rel}"
        );
        assert!((f.torque / tscale).abs() < 1e-3, "circle torque");
        assert!(
            (f.contour_torque / tscale).abs() < 1e-2,
            "circle contour torque"
        );
    }
    // Similar particles at 45°: the pair turns towards the field (clockwise): on the small
    // particle the force has a component along −θ̂ = (sin θ, −cos θ).
    let f = s.forces[1].contour_force;
    assert!(f[0] * th.sin() - f[1] * th.cos() > 0.0);
}

fn bad_input_is_rejected(comm: &Comm) {
    let w = 150e-6;
    let slab = SlabGrid::new(Grid::new(w, w, 64, 64), comm, 5).unwrap();
    let run = |ps: Vec<Particle>, fl: FluidParams| {
        solve_forces(
            &slab,
            comm,
            &electrodes(-0.5, 0.5),
            &fl,
            &ps,
            ElectricOptions::default(),
        )
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default()
    };
    let fl = fluid(1e-4, 80.0);
    let m = run(vec![circle([75e-6, 75e-6], 9e-6, -1.0)], fl);
    assert!(
        m.contains("particle 0") && m.contains("conductivity"),
        "{m}"
    );
    let m = run(vec![circle([75e-6, 75e-6], 9e-6, 0.0)], fl);
    assert!(m.contains("conductivity"), "{m}");
    let m = run(vec![circle([75e-6, 75e-6], 9e-6, 1e-5)], fluid(0.0, 80.0));
    assert!(m.contains("fluid conductivity"), "{m}");
    let m = run(
        vec![particle(
            Arc::new(Ellipse::new(9e-6, 0.0)),
            [75e-6, 75e-6],
            0.0,
            1e-5,
        )],
        fl,
    );
    assert!(m.contains("half-width"), "{m}");
    let m = run(
        vec![
            circle([70e-6, 75e-6], 9e-6, 1e-5),
            circle([88e-6, 75e-6], 9e-6, 1e-5),
        ],
        fl,
    );
    assert!(
        m.contains("particles 0 and 1") && m.contains("closer"),
        "{m}"
    );
    let m = run(
        vec![particle(
            Arc::new(Circle::new(9e-6)),
            [5e-6, 75e-6],
            0.0,
            1e-5,
        )],
        fl,
    );
    assert!(m.contains("walls"), "{m}");
}

/// An ellipse turns its long axis towards the field; the torque matches the induced-dipole
/// value `τ = −2π ε E0² sin β cos β (α_a − α_b)`, `α_a = (a+b) a b (σ_p−σ_f)/(2(a σ_f + b σ_p))`
/// (α_b with a and b swapped in the denominator), β the long axis from the field.
fn ellipse_torque_matches_polarisability(comm: &Comm) {
    let (a, b, beta) = (0.05, 0.025, 0.5);
    let fl = fluid(1.0, 1.0);
    for sp in [0.1, 10.0] {
        let ps = vec![particle(
            Arc::new(Ellipse::new(a, b)),
            [0.5013, 0.4987],
            beta,
            sp,
        )];
        let sol = solve_uniform(comm, 256, &fl, &ps, 1.0);
        let aa = (a + b) * a * b * (sp - 1.0) / (2.0 * (a + b * sp));
        let ab = (a + b) * a * b * (sp - 1.0) / (2.0 * (b + a * sp));
        let tau = -2.0 * PI * fl.permittivity() * beta.sin() * beta.cos() * (aa - ab);
        let f = &sol.forces[0];
        println!(
            "ellipse sigma_p {sp}: torque surface {:e} contour {:e} dipole {tau:e}",
            f.torque, f.contour_torque
        );
        assert!(
            f.torque < 0.0 && f.contour_torque < 0.0,
            "long axis must turn towards the field"
        );
        assert!(
            (f.torque / tau - 1.0).abs() < 0.03,
            "surface torque {} vs {tau}",
            f.torque
        );
        assert!(
            (f.contour_torque / tau - 1.0).abs() < 0.03,
            "contour torque {} vs {tau}",
            f.contour_torque
        );
    }
}

/// A solver restored from a saved warm state repeats the next solve bit for bit, in DC
/// (`frequency` 0) and in AC (the state then holds both parts of the amplitude).
fn warm_state_round_trip(comm: &Comm, frequency: f64) {
    let w = 150e-6;
    let slab = SlabGrid::new(Grid::new(w, w, 96, 96), comm, 5).unwrap();
    let fl = fluid(1e-4, 80.0);
    let el = electrodes(-0.5, 0.5).at_frequency(frequency);
    let a = vec![
        circle([70e-6, 72e-6], 9e-6, 1e-5).with_permittivity(2.5),
        circle([86e-6, 84e-6], 4.5e-6, 1e-3).with_permittivity(2.5),
    ];
    let mut b = a.clone();
    b[1].body.pose.center[0] += 0.3e-6;
    let mut s1 = ElectricSolver::new(&slab, comm, &el, &fl, ElectricOptions::default()).unwrap();
    s1.solve(comm, &fl, &el, &a).unwrap();
    let w = s1.warm_state().unwrap();
    // One rank owns every control point, in global order.
    assert!(w.ids.iter().enumerate().all(|(i, &id)| id == i as u64));
    assert_eq!(w.parts, if frequency > 0.0 { 2 } else { 1 });
    assert_eq!(w.q.len(), w.parts * w.ids.len());
    let (c, q) = (w.counts.to_vec(), w.q.to_vec());
    // Only the owned points travel (a checkpoint holds no ghosts).
    let u_owned: Vec<_> = w
        .potentials
        .iter()
        .map(|u| {
            let mut o = decomposition::Field::zeros(u.layout().clone());
            o.set_owned_values(&u.owned_values());
            o
        })
        .collect();
    let next = s1.solve(comm, &fl, &el, &b).unwrap();
    let mut s2 = ElectricSolver::new(&slab, comm, &el, &fl, ElectricOptions::default()).unwrap();
    s2.restore_warm_state(comm, c, q, u_owned).unwrap();
    let again = s2.solve(comm, &fl, &el, &b).unwrap();
    for (x, y) in next.forces.iter().zip(&again.forces) {
        assert_eq!(x.force, y.force);
        assert_eq!(x.torque, y.torque);
    }
    // Warm is cheaper than cold for the same move.
    let mut s3 = ElectricSolver::new(&slab, comm, &el, &fl, ElectricOptions::default()).unwrap();
    let cold = s3.solve(comm, &fl, &el, &b).unwrap();
    println!(
        "warm {} vs cold {} multigrid iterations",
        next.poisson_iterations, cold.poisson_iterations
    );
    assert!(next.poisson_iterations < cold.poisson_iterations);
}

#[test]
fn dep_forces() {
    let env = Environment::init().unwrap();
    let comm = env.comm();
    bad_input_is_rejected(comm);
    warm_state_round_trip(comm, 0.0);
    warm_state_round_trip(comm, 2e5);
    ellipse_torque_matches_polarisability(comm);
    single_particle_feels_no_force(comm);
    far_pair_follows_dipole_law(comm);
    symmetric_scenes_give_symmetric_forces(comm);
    paper_pair_surface_and_contour_agree(comm);
    pair_forces_match_the_multipole_reference(comm);
}

/// Two unequal circles (the 2c geometry, in units of 10 µm, in a 15 x 15 box) in a uniform
/// field with the unbounded multipole solution imposed on the box sides, so that it is the
/// exact solution in the box: the IIM forces converge to the multipole forces (an
/// independent method).
fn pair_forces_match_the_multipole_reference(comm: &Comm) {
    let (w, d, th) = (1.0, 2.125 / 15.0, PI / 4.0);
    let c = [0.5013 * w, 0.4987 * w];
    let centres = [
        [c[0] - 0.5 * d * th.cos(), c[1] - 0.5 * d * th.sin()],
        [c[0] + 0.5 * d * th.cos(), c[1] + 0.5 * d * th.sin()],
    ];
    let radii = [0.9 / 15.0, 0.45 / 15.0];
    let (sf, sp) = (1.0, 0.1);
    let cylinders: Vec<Cylinder> = (0..2)
        .map(|i| Cylinder {
            center: centres[i],
            radius: radii[i],
            conductivity: sp,
        })
        .collect();
    let mp = Arc::new(MultipoleSolution::solve(&cylinders, sf, [1.0, 0.0], 30));
    let fl = fluid(sf, 1.0);
    let eps = fl.permittivity();
    let reference = [
        mp.force_torque(0, eps, 512).0,
        mp.force_torque(1, eps, 512).0,
    ];
    let ps = vec![
        circle(centres[0], radii[0], sp),
        circle(centres[1], radii[1], sp),
    ];
    let mut errs = vec![];
    for n in [128, 256] {
        let m2 = mp.clone();
        let sol = solve_with_data(comm, n, &fl, &ps, Arc::new(move |x| m2.potential(x)));
        let mut e = [0.0f64; 2];
        for (k, &r) in reference.iter().enumerate() {
            let (fs, fc) = (sol.forces[k].force, sol.forces[k].contour_force);
            let es = norm([fs[0] - r[0], fs[1] - r[1]]) / norm(r);
            let ec = norm([fc[0] - r[0], fc[1] - r[1]]) / norm(r);
            println!("multipole n = {n} particle {k}: reference {r:?} surface {fs:?} ({es:.2e}) contour {fc:?} ({ec:.2e})");
            e[0] = e[0].max(es);
            e[1] = e[1].max(ec);
        }
        errs.push(e);
    }
    // Measured at 256: see docs/electric.md.
    assert!(errs[1][1] < 0.01, "contour forces vs multipole: {errs:?}");
    assert!(errs[1][0] < 0.02, "surface forces vs multipole: {errs:?}");
    assert!(
        errs[1][1] < errs[0][1],
        "contour error does not decrease: {errs:?}"
    );
}

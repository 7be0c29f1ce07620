//! The run loop, stepper, repulsion, trajectories and restart, driven by the multipole
//! reference forces (circles in an unbounded uniform field) and a local drag law
//! `U = F/ξ`, `Ω = τ/(ξ a²)` with `ξ = 4πμ` — a cheap stand-in for the Stokes solver that
//! keeps the qualitative physics: similar pairs chain along the field, turning clockwise from
//! θ = 45°; dissimilar pairs end across it, turning counter-clockwise (DESIGN §5).

use decomposition::{Comm, Environment};
use depsim::dynamics::coupled::{CoupledModel, ForceSolver, MobilitySolver};
use depsim::dynamics::stepper::{Scheme, StepControl, Stepper};
use depsim::dynamics::time_loop::{march, RunConfig, RunSummary};
use depsim::dynamics::SolverError;
use depsim::geometry::Vec2;
use depsim::io::checkpoint::{self, Checkpoint, CheckpointFile};
use depsim::physics::multipole::{Cylinder, MultipoleSolution};
use depsim::physics::repulsion::Repulsion;
use depsim::physics::{Particle, EPSILON_0};

const SIGMA_F: f64 = 1e-4;
const E0: f64 = 1.0 / 150e-6;

struct Multipole;
impl ForceSolver for Multipole {
    fn forces(&mut self, ps: &[Particle]) -> Result<Vec<(Vec2, f64)>, SolverError> {
        let cyl: Vec<Cylinder> = ps
            .iter()
            .map(|p| Cylinder {
                center: p.body.pose.center,
                radius: p.body.shape.bounding_radius(),
                conductivity: p.conductivity,
            })
            .collect();
        let sol = MultipoleSolution::solve(&cyl, SIGMA_F, [E0, 0.0], 12);
        Ok((0..ps.len())
            .map(|k| sol.force_torque(k, 80.0 * EPSILON_0, 128))
            .collect())
    }
}

struct LocalDrag;
impl MobilitySolver for LocalDrag {
    fn velocities(
        &mut self,
        _time: f64,
        ps: &[Particle],
        loads: &[(Vec2, f64)],
    ) -> Result<Vec<(Vec2, f64)>, SolverError> {
        let xi = 4.0 * std::f64::consts::PI * 1e-3;
        Ok(ps
            .iter()
            .zip(loads)
            .map(|(p, (f, t))| {
                (
                    [f[0] / xi, f[1] / xi],
                    t / (xi * p.body.shape.bounding_radius().powi(2)),
                )
            })
            .collect())
    }
}

fn pair(s1: f64, s2: f64) -> Vec<Particle> {
    let (c, d, th) = ([75e-6, 75e-6], 21.25e-6, 45f64.to_radians());
    let p = |r: f64, x: Vec2, s: f64| Particle::circle(r, x, s);
    let (dx, dy) = (0.5 * d * th.cos(), 0.5 * d * th.sin());
    vec![
        p(9e-6, [c[0] - dx, c[1] - dy], s1),
        p(4.5e-6, [c[0] + dx, c[1] + dy], s2),
    ]
}

fn simulate(
    comm: &Comm,
    ps: Vec<Particle>,
    dir: &std::path::Path,
    end: f64,
    restart: Option<&Checkpoint>,
    scheme: Scheme,
) -> RunSummary {
    std::fs::create_dir_all(dir).unwrap();
    let rep = Repulsion {
        strength: 3e-5,
        range: 1.5e-6,
    };
    let mut model = CoupledModel::new(ps, Multipole, LocalDrag, Some(rep), 150e-6, 150e-6);
    let control = StepControl {
        max_step: 0.05,
        min_step: 1e-9,
        max_displacement: 0.2e-6,
        max_rotation: 0.05,
        tolerance: 1e-9,
    };
    let mut stepper = Stepper::new(scheme, control);
    let cfg = RunConfig {
        end,
        output_every: 0.1,
        checkpoint_every: Some(0.5),
        dir: dir.to_path_buf(),
        scene_text: "multipole pair".into(),
        land_on_outputs: true,
        stop: None,
    };
    march(
        comm,
        &mut model,
        &mut stepper,
        &cfg,
        restart,
        |_, _, _, _| Ok(()),
        |_| {},
    )
    .unwrap()
}

fn pair_angle(s: &RunSummary, i: usize) -> f64 {
    let b = &s.history[i].1;
    (b[1].center[1] - b[0].center[1])
        .atan2(b[1].center[0] - b[0].center[0])
        .to_degrees()
}

fn scratch(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("depsim-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// MPI is initialised once per process, so the cases share one test.
#[test]
fn run_loop_with_multipole_forces() {
    let env = Environment::init().unwrap();
    similar_pairs_chain_along_the_field_and_dissimilar_ones_across_it(env.comm());
    for scheme in [Scheme::Adams, Scheme::Heun, Scheme::BogackiShampine] {
        restart_from_a_checkpoint_repeats_the_run_byte_for_byte(env.comm(), scheme);
    }
}

fn similar_pairs_chain_along_the_field_and_dissimilar_ones_across_it(comm: &Comm) {
    for (s1, s2, target, sense) in [
        (1e-5, 1e-5, 0.0, -1.0),
        (1e-3, 1e-3, 0.0, -1.0),
        (1e-3, 1e-5, 90.0, 1.0),
    ] {
        let dir = scratch("chain");
        let s = simulate(comm, pair(s1, s2), &dir, 5.0, None, Scheme::Adams);
        let first = pair_angle(&s, 1) - 45.0;
        let last = pair_angle(&s, s.history.len() - 1);
        assert!(first * sense > 0.0, "σ = ({s1}, {s2}): first turn {first}°");
        assert!(
            (last - target).abs() < 5.0,
            "σ = ({s1}, {s2}): final angle {last}°"
        );
        // The repulsion holds the pair apart: never overlapping.
        for (_, b, _) in &s.history {
            let d = (b[1].center[0] - b[0].center[0]).hypot(b[1].center[1] - b[0].center[1]);
            assert!(d > 13.5e-6, "overlap: distance {d:e}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

fn restart_from_a_checkpoint_repeats_the_run_byte_for_byte(comm: &Comm, scheme: Scheme) {
    let full = scratch("full");
    let uninterrupted = simulate(comm, pair(1e-5, 1e-5), &full, 2.0, None, scheme);
    let cut = scratch("cut");
    simulate(comm, pair(1e-5, 1e-5), &cut, 1.2, None, scheme);
    // A run killed at t = 1.2 before its final checkpoint: it left the one at t = 1.0 and
    // trajectory rows past it. Resume from the newest checkpoint to the full end time.
    let newest = checkpoint::list(&cut).unwrap();
    std::fs::remove_file(&newest[0]).unwrap();
    // The stand-in solvers keep no grid state: any split of the columns reads it.
    let cells = decomposition::Partition::new(comm.size(), comm.size(), 1).unwrap();
    let ck = CheckpointFile::open(comm, &newest[1])
        .and_then(|f| f.load(comm, &cells))
        .unwrap();
    assert_eq!(ck.header.scene, "multipole pair");
    assert_eq!(ck.header.time, 1.0);
    let resumed = simulate(comm, pair(1e-5, 1e-5), &cut, 2.0, Some(&ck), scheme);
    // The summary of the resumed run covers the whole run, rebuilt from the trajectory rows.
    assert_eq!(resumed.history.len(), 21, "outputs at 0, 0.1, …, 2 s");
    assert!(
        resumed.history == uninterrupted.history,
        "{scheme:?}: history after restart differs from the uninterrupted run's"
    );
    let a = std::fs::read(full.join("trajectories.csv")).unwrap();
    let b = std::fs::read(cut.join("trajectories.csv")).unwrap();
    assert!(
        a.len() > 1000 && a == b,
        "{scheme:?}: trajectories differ after restart"
    );
    std::fs::remove_dir_all(&full).unwrap();
    std::fs::remove_dir_all(&cut).unwrap();
}

//! Peak memory per rank of a command on a scene, estimated before anything is allocated,
//! and the memory this rank may use (the machine's or the cgroup's, shared among the
//! ranks on the node, or `--max-memory`).
//!
//! The estimate follows the program's structure, one term per thing that holds memory, so
//! that a change to a solver changes one term (each term's comment names the code it
//! follows). A command is a sequence of phases; what a phase holds is the memory that
//! persists into it plus what it allocates itself, and the estimate is the largest phase:
//!
//! ```text
//!   peak = base + max over phases of Σ (terms alive in the phase)   (base: [`base`])
//!
//!   forces      electric set-up → electric solve → outputs
//!   velocities  solver set-up → electric solve → rigid-body solve
//!   run         as velocities, then at every evaluation the electric and rigid-body solves
//!               with the previous solutions alive, and outputs and checkpoints
//! ```
//!
//! Memory is counted when it is written: glibc keeps freed memory for reuse, so the peak
//! resident set is the peak of the memory written and alive, while buffers allocated as
//! zeros and never written cost address space only. (The Stokes solver's line multigrids,
//! which only its iterative method uses, are built at that method's first solve; smaller
//! than glibc's mmap threshold on several ranks, they came from the written heap.)
//!
//! Units: bytes. `E` is one field of the electric solver on this rank (ghost width 5), `S`
//! one field of the Stokes solver (ghost width 2). Counts of Krylov vectors follow the
//! solver options and the solves' iterations, as the bases grow one vector an iteration: the
//! restart lengths of the scene, and, for the multigrid-preconditioned Poisson solves and the
//! interface solve of circles (whose iteration counts do not depend on the grid), the
//! iterations their contraction needs to reach the tolerance, when fewer. Checked against the measured peak resident set
//! size in `tests/memory_estimate.rs` and docs/robustness.md ("Memory per rank").

use crate::dynamics::stepper::{BodyState, Evaluation};
use crate::geometry::symmetric_count;
use crate::operators::iim_stokes::controls::SAMPLES as ARC_SAMPLES;
use crate::operators::iim_stokes::NQ;
use crate::physics::electrostatics::geometry::READ_MARGIN;
use crate::physics::electrostatics::mst::MarkerRecord;
use crate::physics::electrostatics::GHOST as ELECTRIC_GHOST;
use crate::physics::hydrodynamics::sharp::{control_count, MIN_CONTROLS};
use crate::physics::hydrodynamics::{HydroMethod, HydroOptions};
use crate::physics::FluidModel;
use crate::scene::{Scene, ShapeKind, MIN_COLUMNS_PER_RANK};
use crate::solvers::multigrid::coarsest;
use crate::solvers::stokes::GHOST as STOKES_GHOST;
use decomposition::Partition;
use std::fmt;

const F64: f64 = 8.0;
const MIB: f64 = 1024.0 * 1024.0;

/// What a process holds before any scene-sized allocation: the binary, the Rust and C
/// runtimes, Open MPI and HDF5 with their buffers. Measured as the peak resident set of
/// `depsim check` at 256²: 20–23 MiB on 1, 2 and 3 ranks.
pub const BASE: f64 = 23.0 * MIB;

/// What Open MPI adds to each process's base from three ranks on (one node): `depsim check`
/// on inputs/examples/chains_256.toml peaks at 22.8 MB on 1 rank, 21.2–23.0 MB on 2, and
/// 24.4–26.4 MB on 3, 4 and 8 ranks (2026-12-22, `/usr/bin/time -f %M` per rank).
pub const MPI_PEERS: f64 = 2.5 * MIB;

/// The process base on `ranks` ranks: [`BASE`], and [`MPI_PEERS`] from three ranks on.
pub fn base(ranks: usize) -> f64 {
    if ranks >= 3 {
        BASE + MPI_PEERS
    } else {
        BASE
    }
}

/// Contraction of one multigrid-preconditioned FGMRES iteration of the Poisson solve: 7
/// iterations reach a relative residual of 1e-9 on every grid (`depsim bench electric`,
/// "plain Poisson its"), 0.052 per iteration.
const POISSON_CONTRACTION: f64 = 0.052;

/// Contraction of one interface GMRES iteration when every particle is a circle: a
/// circle's adjoint double-layer operator maps onto constants, so the iterations resolve the
/// particles' interaction only, and more of them the more particles interact. Cold solves to
/// 1e-5 take 4 iterations for the two-circle test scene, 7 for case 9d (four circles) and 8
/// for inputs/examples/chains_256.toml: 0.24 per iteration covers them all
/// (docs/robustness.md, "Memory per rank"). Other shapes (an ellipse's operator has a spread spectrum: 25–32 iterations for
/// a 10:1 ellipse) are counted at the full restart length.
const CIRCLE_CONTRACTION: f64 = 0.24;

/// Contraction of one iteration of the interface coupling's constraint FGMRES (the body-block
/// preconditioned control-force system): cold solves to the default fluid tolerance 1e-6
/// take 9 iterations for the paper's two circles (inputs/default.toml) and 15 for the 256
/// circles and ellipses of inputs/examples/chains_256.toml (`depsim velocities --json`,
/// `constraint_iterations`): 0.4 per iteration covers both. The multiblob coupling is
/// counted at the full restart length.
const CONSTRAINT_CONTRACTION: f64 = 0.4;

/// Bytes of an owned control point's velocity fit (`iim_stokes::fit::VelocityFit`): two
/// component fits of about 20 faces within 2.6 cells, 24 bytes each (cell and weight), and
/// their `NQ` jump coefficients.
const VELOCITY_FIT_BYTES: f64 = 2.0 * (20.0 * 24.0 + NQ as f64 * F64) + 48.0;

/// Bytes per owned control point of the interface geometry's other tables
/// (`sharp::geometry`): each body's flux balances (the corrected cells of every column it
/// crosses, by row kind), the ring plans and rings of interface quantities, and the layout's
/// index vectors. Measured as 1.2 kB per control point with heaptrack on
/// inputs/examples/chains_256.toml (4.9 MB for 4128 control points on one rank).
const SHARP_TABLE_BYTES: f64 = 1200.0;

/// Loosest relative tolerance of an inner Poisson solve
/// (`ElectricSolver::inner_tolerance`).
const LOOSEST_POISSON_RTOL: f64 = 1e-3;

/// Fields a multigrid-preconditioned Poisson FGMRES of `k` iterations holds at once,
/// beyond the solution it writes (`krylov::fgmres_core`, which grows its basis one vector
/// an iteration): in its last iteration the residual, `k` Arnoldi and `k − 1`
/// preconditioned vectors, the `k`-th preconditioned vector, and either a V-cycle's
/// scratch (`Multigrid::cycle`: each level's residual and the next level's right-hand side
/// and correction, (1 + 1/2)(1 + 1/4 + …) = 2 fine fields) or the product's output and the
/// copy `Multigrid::apply` makes (2). After the loop the `k + 1` Arnoldi vectors and `k`
/// preconditioned ones are added into the solution: one field fewer.
fn poisson_fields(k: f64) -> f64 {
    1.0 + k + (k - 1.0) + 1.0 + 2.0
}

/// Iterations of a Poisson solve to the relative residual `rtol`.
fn poisson_iterations(rtol: f64) -> f64 {
    (rtol.ln() / POISSON_CONTRACTION.ln()).ceil().max(1.0)
}

/// Bytes of a control point's curve data (`ControlPoints`: parameter, position, normal,
/// weight, speed, curvature), held on the ranks that read its particle.
const CONTROL_CURVE_BYTES: f64 = 8.0 * F64;

/// Bytes of an owned control point's interface data, beyond its Krylov entries
/// (`physics::electrostatics::geometry`): the least-squares fit of radius 2.6 cells (about
/// 30 `FitPoint`s of 56 bytes), the grid-line crossings near it (about 2.5 per cell of
/// boundary, 120 bytes each), and its Maxwell-stress marker record.
fn control_point_bytes() -> f64 {
    let fit = 30.0 * 56.0 + 48.0;
    let crossings = 2.5 * 120.0;
    fit + crossings + std::mem::size_of::<MarkerRecord>() as f64
}

/// Which command the estimate is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    /// `depsim forces`: electrostatics only.
    Forces,
    /// `depsim velocities`: one coupled evaluation.
    Velocities,
    /// `depsim run`: the coupled dynamics with outputs and checkpoints.
    Run,
}

impl Command {
    pub fn name(self) -> &'static str {
        match self {
            Self::Forces => "forces",
            Self::Velocities => "velocities",
            Self::Run => "run",
        }
    }
}

/// One thing that holds memory in a phase.
#[derive(Debug, Clone, PartialEq)]
pub struct Term {
    pub what: String,
    pub bytes: f64,
}

/// A stage of a command with the terms alive during it.
#[derive(Debug, Clone, PartialEq)]
pub struct Phase {
    pub name: &'static str,
    pub terms: Vec<Term>,
}

impl Phase {
    pub fn bytes(&self) -> f64 {
        self.terms.iter().map(|t| t.bytes).sum()
    }
}

/// The estimate for one command on the rank that needs the most.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    pub command: Command,
    pub ranks: usize,
    pub phases: Vec<Phase>,
}

impl Estimate {
    /// The phase with the largest footprint.
    pub fn peak_phase(&self) -> &Phase {
        self.phases
            .iter()
            .max_by(|a, b| a.bytes().total_cmp(&b.bytes()))
            .expect("every command has phases")
    }

    /// Peak resident memory per rank, bytes (the base included).
    pub fn peak(&self) -> f64 {
        base(self.ranks) + self.peak_phase().bytes()
    }
}

/// Sizes that the terms are built from, for the rank with the most grid columns.
struct Sizes {
    /// Global cells.
    nx: usize,
    ny: usize,
    /// Largest slab (columns), row block and wavenumber block of any rank.
    columns: usize,
    rows: usize,
    modes: usize,
    /// One electric and one Stokes field on that rank, bytes.
    e: f64,
    s: f64,
    /// That slab's share of the columns: of the multiblob markers and bodies and of the
    /// electric control points, which live with the slab that holds them (taken as evenly
    /// spread).
    slab_share: f64,
}

impl Sizes {
    fn new(scene: &Scene, ranks: usize) -> Self {
        let (nx, ny) = (scene.grid.nx, scene.grid.ny);
        let ranks = ranks.max(1);
        let columns = Partition::new(nx, ranks, MIN_COLUMNS_PER_RANK)
            .map(|p| (0..ranks).map(|r| p.range(r).len()).max().unwrap_or(nx))
            .unwrap_or(nx.div_ceil(ranks));
        let share = |n: usize| n.div_ceil(ranks);
        let (ge, gs) = (2 * ELECTRIC_GHOST, 2 * STOKES_GHOST);
        Self {
            nx,
            ny,
            columns,
            rows: share(ny),
            modes: share(nx / 2 + 1),
            e: ((columns + ge) * (ny + ge)) as f64 * F64,
            s: ((columns + gs) * (ny + 1 + gs)) as f64 * F64,
            slab_share: columns as f64 / nx as f64,
        }
    }
}

fn term(what: impl Into<String>, bytes: f64) -> Term {
    Term {
        what: what.into(),
        bytes,
    }
}

fn fields(n: f64, of: f64, what: &str) -> Term {
    let plural = if n == 1.0 { "" } else { "s" };
    term(format!("{what} ({n} field{plural})"), n * of)
}

/// Terms of the electric solver (`physics::electrostatics`).
struct Electric {
    /// The electrode solution, kept from the set-up on.
    boundary: Term,
    /// The previous solve's potential, kept from the first solve on to warm-start the next
    /// (its `u`, moved into the next solve's initial guess: not a copy).
    warm: Term,
    /// One solution (φ, E_x, E_y, |E| and the marker records), kept for the outputs.
    solution: Vec<Term>,
    /// What a solve allocates at its peak.
    solve: Vec<Term>,
    /// The coarsest level's dense LU (kept) and, while it is factorised, its dense operator.
    coarse: Term,
    /// The electrode solve of the set-up: its right-hand side, solution and Poisson FGMRES.
    electrode: Term,
}

impl Electric {
    fn new(scene: &Scene, z: &Sizes) -> Self {
        let h = scene.grid.h;
        // Control points, one per cell of boundary (`control_spacing` 1), and this slab's
        // share of them: their fits, crossings, jumps and marker records live with the slab
        // that holds them (taken as evenly spread). A particle's curve data is on the ranks
        // that read it: those its bounding box widened by `READ_MARGIN` cells reaches
        // (`electrostatics::geometry`), for a particle placed at random the share
        // (columns + 2 (R/h + margin)) / nx of the slabs, at most 1.
        let (mut controls, mut curves) = (0.0, 0.0);
        for p in &scene.particles {
            let n = symmetric_count(p.body.shape.perimeter() / h, 16) as f64;
            let reach = z.columns as f64 + 2.0 * (p.body.shape.bounding_radius() / h + READ_MARGIN);
            controls += n;
            curves += n * (reach / z.nx as f64).min(1.0);
        }
        // The coarsest multigrid level is factorised densely on rank 0 (the agglomeration
        // rank, `Multigrid`); the estimate is the largest rank's, so it counts it beside the
        // largest slab, whichever rank holds that.
        // faer's partial-pivoting LU keeps L and U apart: two n x n matrices.
        let (cx, cy) = coarsest(z.nx, z.ny);
        let coarse = 2.0 * ((cx * cy) as f64).powi(2) * F64;
        let rtol = scene.solver.electric_tolerance * 1e-2;
        let tight = poisson_iterations(rtol);
        let loose = poisson_iterations(LOOSEST_POISSON_RTOL.max(rtol));
        let mut restart = scene
            .solver
            .electric_restart
            .min(scene.solver.max_iterations) as f64;
        // The basis grows one potential an iteration (`fgmres_core`): at most the
        // iterations a solve of circles needs.
        if scene.info.iter().all(|p| p.kind == ShapeKind::Circle) {
            let rtol = scene.solver.electric_tolerance;
            let needed = (rtol.ln() / CIRCLE_CONTRACTION.ln()).ceil().max(1.0);
            restart = restart.min(needed);
        }
        // During the interface GMRES (`solve_potential`, `fgmres_inexact`): the preconditioned
        // vectors already made (a potential each; the Arnoldi vectors hold jumps only), and
        // in the preconditioner the correction right-hand side, the potential being solved
        // for and the Poisson FGMRES; the largest of the first iteration (tightest Poisson
        // solve, no basis yet) and the last of a full cycle (`restart − 1` potentials before
        // it, loosest Poisson solve).
        // In AC each vector carries two potentials (Re, Im), made one after the other: the
        // second part's Poisson solve runs beside the first part's finished potential.
        let parts = if scene.electric.is_ac() { 2.0 } else { 1.0 };
        let first = (parts - 1.0) + 2.0 + poisson_fields(tight);
        let last = parts * (restart - 1.0) + (parts - 1.0) + 2.0 + poisson_fields(loose);
        let solve = if first >= last {
            vec![fields(
                first,
                z.e,
                &format!(
                    "electric solve: correction, potential and a {tight}-iteration Poisson FGMRES"
                ),
            )]
        } else {
            vec![fields(
                last,
                z.e,
                &format!(
                    "electric solve: interface GMRES basis of {restart} ({} potentials in its \
                     last iteration), a {loose}-iteration Poisson FGMRES",
                    parts * (restart - 1.0)
                ),
            )]
        };
        let mut solve = solve;
        // Region labels (u32 per cell of the slab and its ghosts) and the interface data.
        solve.push(term(
            "interface geometry: region labels",
            ((z.columns + 2 * ELECTRIC_GHOST) * z.ny) as f64 * 4.0,
        ));
        let owned = controls * z.slab_share;
        solve.push(term(
            format!(
                "interface geometry: {owned:.0} of {controls} control points, the curves of \
                 {curves:.0}"
            ),
            owned * control_point_bytes() + curves * CONTROL_CURVE_BYTES,
        ));
        // Interface GMRES: Arnoldi vectors of this slab's jumps and the Hessenberg.
        solve.push(term(
            "interface GMRES: jump vectors and Hessenberg matrix",
            parts * (2.0 * restart + 3.0) * owned * F64 + (restart + 1.0) * restart * F64,
        ));
        Self {
            boundary: fields(1.0, z.e, "electric: electrode solution"),
            warm: fields(parts, z.e, "electric: warm-start potential"),
            solution: vec![
                fields(
                    4.0 + 3.0 * (parts - 1.0),
                    z.e,
                    if parts > 1.0 {
                        "electric solution: φ, E_x, E_y, |E| and Im φ, Im E_x, Im E_y"
                    } else {
                        "electric solution: φ, E_x, E_y, |E|"
                    },
                ),
                term(
                    "electric solution: this slab's marker records",
                    owned * std::mem::size_of::<MarkerRecord>() as f64,
                ),
            ],
            solve,
            coarse: term(
                format!("multigrid: coarsest level ({cx} x {cy} cells) dense LU"),
                coarse,
            ),
            electrode: fields(
                2.0 + poisson_fields(tight),
                z.e,
                "electric set-up: electrode solve",
            ),
        }
    }

    fn coarse(&self) -> Term {
        self.coarse.clone()
    }
}

/// Terms of the rigid-body Stokes solver (`physics::hydrodynamics`, `solvers::stokes`).
struct Hydro {
    /// The Fourier factorisations: one block LDLᵀ per wavenumber of this rank.
    factors: Term,
    /// The Fourier solve's transpose buffers and row tile (kept from the first solve on),
    /// and the multiblob's flow and spread-force work fields.
    kept: Vec<Term>,
    /// One solution's u, v, p.
    solution: Term,
    /// What a constraint solve allocates: the preconditioner, the GMRES basis, markers.
    solve: Vec<Term>,
    /// Navier–Stokes: the flow history and drive (added when the scene asks for it).
    inertial: Vec<Term>,
}

impl Hydro {
    fn new(scene: &Scene, z: &Sizes) -> Self {
        let (nx, ny) = (z.nx as f64, z.ny as f64);
        // `fourier::ModeSystem`: one symmetric 3 × 3 inverse (6 values) per cell row.
        let per_mode = ny * 6.0 * F64;
        let factors = term(
            format!("Stokes: Fourier factorisations ({} wavenumbers)", z.modes),
            z.modes as f64 * per_mode,
        );
        // `fourier::Scratch`: send and receive buffers as large as the largest of the four
        // transposes (with the mass source: three fields), a tile of 8 rows of three real
        // fields, one wavenumber's right-hand side and the mean mode's six columns (complex)
        // with its real work column.
        let interface = scene.coupling == HydroMethod::Interface;
        let (cols, rows, modes) = (z.columns as f64, z.rows as f64, z.modes as f64);
        let transpose = (3.0 * cols * ny)
            .max(6.0 * rows * (nx / 2.0 + 1.0))
            .max(6.0 * modes * ny)
            .max(3.0 * rows * nx);
        let mut kept = vec![
            term("Stokes: Fourier transpose buffers", 2.0 * transpose * F64),
            term(
                "Stokes: Fourier row tile and wavenumber vectors",
                (3.0 * 8.0 * nx + (6.0 + 12.0 + 1.0) * ny) * F64,
            ),
        ];
        // The flow and right-hand-side fields: the multiblob's stay with the solver from
        // solve to solve (`HydroSolver::work`), the interface coupling's live in one solve
        // (`SharpFlow`: the flow, f_u, f_v, g and two velocity fields with the fits' ghosts).
        let work = fields(5.0, z.s, "rigid solve: flow and spread-force work");
        let mut during = Vec::new();
        if interface {
            during.push(work);
        } else {
            kept.push(work);
        }
        let h = scene.grid.h;
        let opts = HydroOptions::default();
        // Markers (multiblob) or control points (interface) of every body.
        let markers: Vec<f64> = scene
            .particles
            .iter()
            .map(|p| {
                let per = p.body.shape.perimeter() / h;
                if interface {
                    control_count(per, opts.control_spacing, MIN_CONTROLS) as f64
                } else {
                    symmetric_count(per / opts.marker_spacing, 16) as f64
                }
            })
            .collect();
        let total: f64 = markers.iter().sum();
        let unknowns = 2.0 * total + 3.0 * markers.len() as f64;
        let mut restart = scene.solver.fluid_restart.min(scene.solver.max_iterations) as f64;
        // The basis grows one vector an iteration (`fgmres_core`): with the interface
        // coupling, at most the iterations its contraction needs.
        if interface {
            let rtol = scene.solver.fluid_tolerance;
            let needed = (rtol.ln() / CONSTRAINT_CONTRACTION.ln()).ceil().max(1.0);
            restart = restart.min(needed);
        }
        // `RigidPreconditioner`: each body's 2n x 2n Cholesky factor and 2n x 3 block on its
        // owner, and, while a body's block is built, its sampled mobility beside its factor.
        // Both couplings distribute the bodies, the basis and the markers by slab.
        let share = z.slab_share;
        let kind = "distributed";
        let blocks: f64 = share
            * markers
                .iter()
                .map(|n| (4.0 * n * n + 6.0 * n) * F64)
                .sum::<f64>();
        let building = markers.iter().fold(0.0f64, |m, n| m.max(4.0 * n * n * F64));
        let mut solve = during;
        solve.extend([
            term(
                format!(
                    "rigid preconditioner: {} bodies, {total} markers",
                    markers.len()
                ),
                blocks + building,
            ),
            term(
                format!("constraint GMRES: basis of {restart} ({kind})"),
                ((2.0 * restart + 5.0) * unknowns * share + (restart + 1.0) * restart) * F64,
            ),
            // Marker positions, rings and interpolated velocities, a few dozen bytes each.
            term("IB markers", total * share * 8.0 * F64),
            // Interface coupling: about 10 crossed row terms per cell of boundary (u-, v-momentum
            // and continuity rows, each crossed segment in two rows), each 13 words: its row,
            // cell, body, angle on the ring (cosine and sine), 6 coefficients and its slot.
            term(
                "interface coupling: crossed row terms",
                if interface {
                    share
                        * scene
                            .particles
                            .iter()
                            .map(|p| 10.0 * p.body.shape.perimeter() / h * 13.0 * F64)
                            .sum::<f64>()
                } else {
                    0.0
                },
            ),
            // Interface coupling: each owned control point's velocity fit and the geometry's
            // tables, and the arc-length series (`ArcLength`: `SAMPLES / 2` coefficient pairs)
            // of every body this rank reads, for a body placed at random the share
            // (columns + 2 (R/h + margin)) / nx of the slabs, as the electric curves.
            term(
                "interface coupling: velocity fits, balances and rings",
                if interface {
                    total * share * (VELOCITY_FIT_BYTES + SHARP_TABLE_BYTES)
                } else {
                    0.0
                },
            ),
            term(
                "interface coupling: arc-length series of the bodies read",
                if interface {
                    scene
                        .particles
                        .iter()
                        .map(|p| {
                            let reach = z.columns as f64
                                + 2.0 * (p.body.shape.bounding_radius() / h + READ_MARGIN);
                            (reach / nx).min(1.0) * (ARC_SAMPLES / 2) as f64 * 2.0 * F64
                        })
                        .sum::<f64>()
                } else {
                    0.0
                },
            ),
            fields(3.0, z.s, "rigid solve: the new flow"),
        ]);
        let inertial = vec![
            fields(
                8.0,
                z.s,
                "Navier–Stokes: committed, previous and pending flows and the drive",
            ),
            term(
                "Navier–Stokes: refactorised Fourier systems (a new shift each step)",
                factors.bytes,
            ),
        ];
        Self {
            factors,
            kept,
            solution: fields(3.0, z.s, "rigid solution: u, v, p"),
            solve,
            inertial,
        }
    }
}

/// The outputs of `run` and `forces` (`io`): the picture's pixels (RGB, resampled by slab,
/// gathered on rank 0) and its bitmap, HDF5's copy of a field and MPI-IO's collective
/// buffer.
fn output_terms(scene: &Scene, z: &Sizes) -> Vec<Term> {
    // `io::figure`: a 640-pixel-high map, its width in the domain's proportion, margins
    // and the colour bar; 3 bytes a pixel.
    let g = &scene.grid;
    let map_w = (640.0 * g.width / g.height).round().max(100.0);
    vec![
        term("picture: the map's pixels on rank 0", map_w * 640.0 * 3.0),
        term("picture: pixels", (280.0 + map_w) * 760.0 * 3.0),
        term(
            "HDF5: a field's owned values and MPI-IO's 16 MiB collective buffer",
            (z.columns * z.ny) as f64 * F64 + 16.0 * MIB,
        ),
    ]
}

/// A checkpoint (`io::checkpoint`, `dynamics::time_loop`): the owned values of every grid
/// array copied for the write, and one array's bytes encoded at a time.
fn checkpoint_terms(z: &Sizes, inertial: bool) -> Vec<Term> {
    let arrays = if inertial { 5.0 } else { 1.0 };
    vec![term(
        format!("checkpoint: {arrays} slab(s) copied, and one encoded"),
        (arrays + 1.0) * (z.columns * z.ny) as f64 * F64,
    )]
}

/// Estimates the peak memory per rank of `command` on `scene` over `ranks` ranks.
pub fn estimate(scene: &Scene, command: Command, ranks: usize) -> Estimate {
    let z = Sizes::new(scene, ranks);
    let el = Electric::new(scene, &z);
    let with = |parts: &[&[Term]]| -> Vec<Term> { parts.concat() };
    let coarse = [el.coarse()];
    // Before the first solve only the electrode solution is kept; from it on, the warm start.
    let cold = [el.boundary.clone()];
    let kept = [el.boundary.clone(), el.warm.clone()];
    let mut operator = el.coarse();
    operator.what = "multigrid: the coarsest level's dense operator, factorised".into();
    let mut phases = vec![
        Phase {
            name: "multigrid set-up",
            terms: vec![el.coarse(), operator],
        },
        Phase {
            name: "electric set-up",
            terms: vec![el.coarse(), el.electrode.clone()],
        },
    ];
    if command == Command::Forces {
        phases.push(Phase {
            name: "electric solve",
            terms: with(&[&coarse, &cold, &el.solve]),
        });
        phases.push(Phase {
            name: "outputs",
            terms: with(&[&coarse, &kept, &el.solution, &output_terms(scene, &z)]),
        });
        return Estimate {
            command,
            ranks,
            phases,
        };
    }
    let hy = Hydro::new(scene, &z);
    let factors = [hy.factors.clone()];
    // Navier–Stokes only when the scene asks for it (`auto` starts as Stokes and turns to
    // Navier–Stokes only at a particle Reynolds number above 1e-2).
    let inertial = command == Command::Run && scene.fluid.model == FluidModel::NavierStokes;
    let ns: &[Term] = if inertial { &hy.inertial } else { &[] };
    // The first evaluation: the Stokes factorisations exist before the first electric solve.
    phases.push(Phase {
        name: "first electric solve",
        terms: with(&[&coarse, &factors, &cold, &el.solve]),
    });
    phases.push(Phase {
        name: "first rigid-body solve",
        terms: with(&[&coarse, &factors, &kept, &el.solution, &hy.kept, &hy.solve]),
    });
    if command == Command::Run {
        let solution = [hy.solution.clone()];
        // Between evaluations: the solvers' state and the previous solutions, which stay
        // alive until the new ones replace them.
        let between = with(&[
            &coarse,
            &factors,
            &kept,
            &el.solution,
            &hy.kept,
            &solution,
            ns,
        ]);
        phases.push(Phase {
            name: "electric solve of a step",
            terms: with(&[&between, &el.solve]),
        });
        phases.push(Phase {
            name: "rigid-body solve of a step",
            terms: with(&[&between, &hy.solve]),
        });
        let n = scene.particles.len() as f64;
        let outputs = (scene.time.end / scene.output.every).floor() + 1.0;
        let history = term(
            format!("run history: {outputs} outputs of {n} particles"),
            outputs
                * n
                * (std::mem::size_of::<BodyState>() + std::mem::size_of::<Evaluation>()) as f64,
        );
        let kept_all = with(&[&between, &[history]]);
        phases.push(Phase {
            name: "outputs",
            terms: with(&[&kept_all, &output_terms(scene, &z)]),
        });
        if scene.output.checkpoint_every.is_some() {
            phases.push(Phase {
                name: "checkpoint",
                terms: with(&[&kept_all, &checkpoint_terms(&z, inertial)]),
            });
        }
    }
    Estimate {
        command,
        ranks,
        phases,
    }
}

/// Bytes as MiB with one decimal (GiB from 10 GiB on).
pub struct Bytes(pub f64);

impl fmt::Display for Bytes {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mib = self.0 / MIB;
        if mib >= 10240.0 {
            write!(f, "{:.1} GiB", mib / 1024.0)
        } else {
            write!(f, "{mib:.1} MiB")
        }
    }
}

impl fmt::Display for Estimate {
    /// One line: the peak, its phase, and its largest terms.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let phase = self.peak_phase();
        let mut terms: Vec<&Term> = phase.terms.iter().collect();
        terms.sort_by(|a, b| b.bytes.total_cmp(&a.bytes));
        let s = if self.ranks == 1 { "" } else { "s" };
        write!(
            f,
            "{}: {} per rank on {} rank{s} (peak in the {}: base {}",
            self.command.name(),
            Bytes(self.peak()),
            self.ranks,
            phase.name,
            Bytes(base(self.ranks))
        )?;
        for t in terms.iter().take(3) {
            write!(f, ", {} {}", t.what, Bytes(t.bytes))?;
        }
        write!(f, ")")
    }
}

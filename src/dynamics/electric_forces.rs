//! The electric solver as the time stepper's [`ForceSolver`]: one warm-started IIM solve
//! per evaluation, the DEP force from the fluid-contour Maxwell-stress integral and the torque
//! from the surface integral (the more accurate of each, `docs/electric.md`). The last
//! solution is kept for the field outputs.

use super::coupled::{ForceSolver, SavedArray};
use super::error::SolverError;
use crate::geometry::Vec2;
use crate::grid::SlabGrid;
use crate::io::checkpoint::{PointValues, Saved, Scope};
use crate::physics::electrostatics::{
    ElectricError, ElectricOptions, ElectricSolution, ElectricSolver,
};
use crate::physics::{ElectricParams, FluidParams, Particle};
use decomposition::Comm;

pub struct ElectricForces<'c> {
    comm: &'c Comm,
    solver: ElectricSolver,
    electric: ElectricParams,
    fluid: FluidParams,
    /// The most recent solution (fields, markers, iterations).
    pub last: Option<ElectricSolution>,
    /// Cost of every solve so far (the run log's per-phase lines).
    pub cost: SolveCost,
}

/// Accumulated cost of a solver's calls: wall seconds, calls, outer and inner iterations.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SolveCost {
    pub seconds: f64,
    pub solves: usize,
    pub iterations: usize,
    pub inner_iterations: usize,
}

impl SolveCost {
    /// `self − earlier`, the cost of an interval.
    pub fn since(&self, earlier: &SolveCost) -> SolveCost {
        SolveCost {
            seconds: self.seconds - earlier.seconds,
            solves: self.solves - earlier.solves,
            iterations: self.iterations - earlier.iterations,
            inner_iterations: self.inner_iterations - earlier.inner_iterations,
        }
    }

    /// Mean outer iterations per solve (0 without solves).
    pub fn mean_iterations(&self) -> f64 {
        self.iterations as f64 / self.solves.max(1) as f64
    }
}

impl<'c> ElectricForces<'c> {
    pub fn new(
        comm: &'c Comm,
        slab: &SlabGrid,
        electric: ElectricParams,
        fluid: FluidParams,
        opts: ElectricOptions,
    ) -> Result<Self, ElectricError> {
        let solver = ElectricSolver::new(slab, comm, &electric, &fluid, opts)?;
        Ok(Self {
            comm,
            solver,
            electric,
            fluid,
            last: None,
            cost: SolveCost::default(),
        })
    }

    /// Solves with the particles where they are and keeps the solution.
    pub fn solve(&mut self, particles: &[Particle]) -> Result<&ElectricSolution, ElectricError> {
        let sol = self
            .solver
            .solve(self.comm, &self.fluid, &self.electric, particles)?;
        self.cost.seconds += sol.wall_time;
        self.cost.solves += 1;
        self.cost.iterations += sol.iterations;
        self.cost.inner_iterations += sol.poisson_iterations;
        Ok(self.last.insert(sol))
    }
}

/// This rank's jumps, `components` numbers per point, as runs of consecutive global indices
/// (`ids` ascending).
fn owned_points(count: usize, ids: &[u64], q: &[f64], components: usize) -> PointValues {
    let mut runs: Vec<(usize, Vec<f64>)> = Vec::new();
    for (&id, v) in ids.iter().zip(q.chunks_exact(components)) {
        match runs.last_mut() {
            Some((start, vals)) if *start + vals.len() / components == id as usize => {
                vals.extend_from_slice(v)
            }
            _ => runs.push((id as usize, v.to_vec())),
        }
    }
    PointValues {
        count,
        components,
        runs,
    }
}

impl ForceSolver for ElectricForces<'_> {
    fn forces(&mut self, particles: &[Particle]) -> Result<Vec<(Vec2, f64)>, SolverError> {
        let sol = self.solve(particles)?;
        Ok(sol
            .forces
            .iter()
            .map(|f| (f.dep_force(), f.torque))
            .collect())
    }

    /// `counts` (control points per particle, in the header), `q` (the jump at each control
    /// point, by global index; Re and Im in AC) and `phi` (the particle-induced potential, by
    /// slab; in AC its real part, and `phi_im` its imaginary part).
    fn save(&self) -> Vec<SavedArray<'_>> {
        match self.solver.warm_state() {
            Some(w) => {
                let count = w.counts.iter().sum();
                let mut out = vec![
                    (
                        "counts".into(),
                        Saved::Replicated(w.counts.iter().map(|&c| c as f64).collect()),
                    ),
                    (
                        "q".into(),
                        Saved::Points(owned_points(count, w.ids, w.q, w.parts)),
                    ),
                ];
                for (u, name) in w.potentials.iter().zip(["phi", "phi_im"]) {
                    out.push((name.into(), Saved::Grid(u)));
                }
                out
            }
            None => Vec::new(),
        }
    }

    fn restore(&mut self, saved: &Scope) -> Result<(), SolverError> {
        let incomplete =
            || SolverError::WarmState("checkpoint holds an incomplete electric warm state".into());
        let parts = self.solver.parts();
        match (
            saved.replicated("counts"),
            saved.points("q"),
            saved.grid("phi"),
        ) {
            (Some(c), Some((components, q)), Some(phi)) if components == parts => {
                if !c.iter().all(|&v| v >= 0.0 && v.fract() == 0.0 && v < 1e15) {
                    return Err(SolverError::WarmState(
                        "checkpoint's electric control-point counts are not whole numbers".into(),
                    ));
                }
                let mut fields = vec![phi
                    .to_field("force.phi", self.solver.layout.clone())
                    .map_err(SolverError::WarmState)?];
                if parts == 2 {
                    let im = saved.grid("phi_im").ok_or_else(incomplete)?;
                    fields.push(
                        im.to_field("force.phi_im", self.solver.layout.clone())
                            .map_err(SolverError::WarmState)?,
                    );
                }
                self.solver
                    .restore_warm_state(
                        self.comm,
                        c.iter().map(|&v| v as usize).collect(),
                        q.to_vec(),
                        fields,
                    )
                    .map_err(SolverError::from)
            }
            (None, None, None) => {
                self.solver.reset();
                Ok(())
            }
            _ => Err(incomplete()),
        }
    }
}

//! depsim: 2D DC dielectrophoretic particle interaction and assembly.
//!
//! Layers, each depending only on those above it:
//! geometry (shapes, markers) → grid (fields on slabs) → operators (stencils, IIM
//! corrections, delta kernels) → solvers (multigrid, Krylov, Stokes, rigid constraint) →
//! physics (electrostatics, Maxwell stress, hydrodynamics, particles) → simulation (scene,
//! time stepping, outputs). MPI stays inside the `decomposition` crate.

pub mod cli;
pub mod geometry;
pub mod grid;
pub mod operators;
pub mod physics;
pub mod simulation;
pub mod solvers;

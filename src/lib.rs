//! depsim: 2D DC dielectrophoretic particle interaction and assembly.
//!
//! Layers, each depending only on those before it (docs/architecture.md; `tests/layering.rs`
//! fails on an import against the arrows):
//! geometry (shapes, markers) → grid (fields on slabs) → operators (stencils, IIM
//! corrections, delta kernels) → solvers (multigrid, Krylov, Stokes, rigid constraint) →
//! physics (electrostatics, Maxwell stress, hydrodynamics, particles) → scene (input files)
//! and io (output and checkpoint files) → dynamics (the coupled model in time) → app (the
//! command line and its commands). MPI stays inside the `decomposition` crate.

pub mod app;
pub mod dynamics;
pub mod geometry;
pub mod grid;
pub mod io;
pub mod operators;
pub mod physics;
pub mod scene;
pub mod solvers;

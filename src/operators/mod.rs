//! Discrete operators: stencils, immersed-interface corrections, delta kernels and the
//! immersed-boundary transfer between markers and the MAC grid.

pub mod delta;
pub mod ib;
pub mod iim;
pub mod iim_stokes;

//! Discrete operators: stencils, immersed-interface corrections, delta kernels.

pub mod iim;

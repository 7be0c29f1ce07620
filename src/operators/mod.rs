//! Discrete operators: delta kernels and immersed-boundary transfer between markers and the
//! MAC grid.

pub mod delta;
pub mod ib;

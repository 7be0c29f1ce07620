//! The application: the command line and what each command does, the benchmarks, the run
//! log, the watchdog, the end-of-run summary and the per-phase cost lines; the top layer.
//!
//! [`cli`] parses the arguments and prints; [`commands`] holds what `depsim run`, `forces` and
//! `velocities` compute from a validated [`crate::scene::Scene`], on top of
//! [`crate::dynamics`] (time stepping) and [`crate::io`] (files); [`mod@bench`] the solver
//! benchmarks of `depsim bench`. Only this layer talks to the user.

pub mod available_memory;
pub mod bench;
pub mod cli;
pub mod commands;
pub mod log;
pub mod memory;
pub mod phases;
pub mod summary;
pub mod watchdog;

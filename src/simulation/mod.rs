//! Simulation: scene files, logging, and (later) time stepping and outputs.
//!
//! The top layer: it turns a scene file into validated physics inputs ([`scene::Scene`]) and
//! talks to the user ([`log`]); the numerics below it never see TOML or a terminal.

pub mod log;
pub mod scene;

pub use scene::{Limits, Scene, SceneError, SceneErrors};

//! Serialisable summary of a rigid-body velocity solve, SI units, keys spelled out.

use super::RigidSolution;
use crate::geometry::Vec2;
use serde::Serialize;

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ParticleVelocityReport {
    /// Applied force, N/m.
    pub force: Vec2,
    /// Applied torque, N m/m.
    pub torque: f64,
    /// m/s.
    pub velocity: Vec2,
    /// rad/s, counter-clockwise positive.
    pub angular_velocity: f64,
}

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct RigidReport {
    pub particles: Vec<ParticleVelocityReport>,
    pub constraint_iterations: usize,
    pub stokes_iterations: usize,
    pub relative_residual: f64,
    pub converged: bool,
    pub rigidity_error: f64,
    pub mean_pressure_gradient: f64,
    pub markers: usize,
    pub wall_time_seconds: f64,
}

impl RigidReport {
    pub fn new(sol: &RigidSolution, loads: &[(Vec2, f64)]) -> Self {
        let particles = loads
            .iter()
            .enumerate()
            .map(|(k, (f, t))| ParticleVelocityReport {
                force: *f,
                torque: *t,
                velocity: sol.velocities[k],
                angular_velocity: sol.angular_velocities[k],
            })
            .collect();
        Self {
            particles,
            constraint_iterations: sol.iterations,
            stokes_iterations: sol.stokes_iterations,
            relative_residual: sol.residual,
            converged: sol.converged,
            rigidity_error: sol.rigidity_error,
            mean_pressure_gradient: sol.mean_pressure_gradient,
            markers: sol.markers,
            wall_time_seconds: sol.wall_time,
        }
    }
}

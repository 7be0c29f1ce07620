//! Heun's method (explicit trapezoid, second order) with the embedded Euler step as error
//! estimate, two evaluations per step:
//!
//! ```text
//!   k1 = f(y_n),  k2 = f(y_n + dt k1),  y_{n+1} = y_n + dt (k1 + k2)/2,
//!   err = dt/2 |k2 - k1|           (positions, and angles times the particle's reach)
//! ```
//!
//! A step is accepted when `err ≤ tol`; the next `dt = 0.9 dt sqrt(tol/err)` (order-1 estimate
//! of an order-2 method), limited to a factor 0.2..2 per step. `k1` of the next step is the
//! evaluation at `y_{n+1}`, made when it is first needed. This was depsim's only scheme before
//! [`super::Adams`]; it is kept as `[time] scheme = "heun"` for comparison.

use super::{
    advance, cached, error_norm, first_trial, one_step_state, restore_one_step, BodyState,
    Evaluation, RateModel, StateArray, Step, StepControl, StepError, Trials,
};

/// Heun integrator state: the evaluation at the current state and the proposed next dt.
#[derive(Debug, Clone)]
pub struct Heun {
    pub control: StepControl,
    /// The next step's proposed size.
    dt: f64,
    /// f(y_n), reused as the first stage.
    current: Option<Vec<Evaluation>>,
}

impl Heun {
    pub fn new(control: StepControl) -> Self {
        Self {
            control,
            dt: control.max_step,
            current: None,
        }
    }

    pub fn next_step(&self) -> f64 {
        self.dt
    }

    /// `current` (the next step's first stage) and `stepper.steps` (next step, 0).
    pub fn state(&self) -> Vec<StateArray> {
        one_step_state(&self.current, self.dt)
    }

    pub fn restore(&mut self, arrays: &[StateArray]) -> Result<(), String> {
        let (current, next) = restore_one_step(arrays)?;
        self.current = Some(current);
        self.dt = next;
        Ok(())
    }

    /// Evaluation at the current state (computed once and cached).
    pub fn current<M: RateModel>(
        &mut self,
        model: &mut M,
        time: f64,
        states: &[BodyState],
    ) -> Result<&[Evaluation], M::Error> {
        cached(&mut self.current, model, time, states)
    }

    /// Takes one accepted step of at most `limit` (e.g. up to the next output time).
    pub fn step<M: RateModel>(
        &mut self,
        model: &mut M,
        time: f64,
        states: &mut Vec<BodyState>,
        limit: f64,
    ) -> Result<Step, StepError<M::Error>> {
        let k1 = self
            .current(model, time, states)
            .map_err(StepError::Model)?
            .to_vec();
        let mut dt = first_trial(&self.control, self.dt, model, &k1, time, limit, false)?;
        let mut trials = Trials::new();
        loop {
            if dt < self.control.min_step && dt < limit {
                // Shortened below the minimum by refusals: the model's reason is the cause.
                return Err(trials.too_small(time, dt));
            }
            let trial = advance(states, &k1, dt);
            let k2 = match model.evaluate(time + dt, &trial) {
                Ok(k2) => k2,
                // The predictor of a step that is far too long can reach a state the model
                // refuses (particles overlapping, say): reject and shorten like any bad step;
                // after MAX_FAILED_TRIALS in a row the model's error stands.
                Err(e) => {
                    trials.refused(e, &mut dt)?;
                    continue;
                }
            };
            trials.evaluated();
            let diff = k1.iter().zip(&k2).map(|(a, b)| {
                (
                    [b.velocity[0] - a.velocity[0], b.velocity[1] - a.velocity[1]],
                    b.angular_velocity - a.angular_velocity,
                )
            });
            let err = error_norm(model, diff, 0.5 * dt).ok_or(StepError::NonFinite { time })?;
            let factor = if err > 0.0 {
                (0.9 * (self.control.tolerance / err).sqrt()).clamp(0.2, 2.0)
            } else {
                2.0
            };
            if err <= self.control.tolerance {
                let avg: Vec<Evaluation> = k1
                    .iter()
                    .zip(&k2)
                    .map(|(a, b)| Evaluation {
                        velocity: [
                            0.5 * (a.velocity[0] + b.velocity[0]),
                            0.5 * (a.velocity[1] + b.velocity[1]),
                        ],
                        angular_velocity: 0.5 * (a.angular_velocity + b.angular_velocity),
                        ..*a
                    })
                    .collect();
                *states = advance(states, &avg, dt);
                // Keep the proposal of the error controller unless this step was cut short by
                // `limit` only.
                self.dt = if dt < limit || factor < 1.0 {
                    (dt * factor).min(self.control.max_step)
                } else {
                    self.dt
                };
                self.current = None;
                return Ok(Step {
                    dt,
                    error: err,
                    rejected: trials.rejected,
                });
            }
            trials.rejected += 1;
            dt *= factor;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_models::*;
    use super::super::{Scheme, Stepper};

    #[test]
    fn fixed_steps_converge_at_second_order() {
        let error = |dt: f64| {
            let mut h = Stepper::new(Scheme::Heun, fixed(dt));
            orbit_error(&run(&mut h, &mut Orbit, 1.0).0, 1.0)
        };
        let (e1, e2) = (error(0.02), error(0.01));
        let ratio = e1 / e2;
        assert!(
            (3.6..4.4).contains(&ratio),
            "ratio {ratio}, errors {e1} {e2}"
        );
    }
}

//! The Bogacki–Shampine 3(2) pair (Bogacki & Shampine, Appl. Math. Lett. 2, 1989) with
//! "first same as last": three new evaluations per step, the last at the accepted state.
//!
//! ```text
//!   k1 = f(y_n)                        (the previous step's k4)
//!   k2 = f(y_n + dt/2 k1)              at t_n + dt/2
//!   k3 = f(y_n + 3dt/4 k2)             at t_n + 3dt/4
//!   y_{n+1} = y_n + dt (2/9 k1 + 1/3 k2 + 4/9 k3),   k4 = f(y_{n+1})
//!   err = dt |−5/72 k1 + 1/12 k2 + 1/9 k3 − 1/8 k4|   (third order minus the embedded second)
//! ```
//!
//! The next step is `0.9 dt (tol/err)^{1/3}`, limited to ×0.2…×2. The displacement and
//! rotation bounds are checked on `y_{n+1}` before `k4` is evaluated. In Navier–Stokes mode each
//! stage is one flow step from the committed flow to its stage time, and `k4`, the last
//! evaluation of an accepted step, is the one committed. Kept as `[time] scheme =
//! "bogacki-shampine"`, measured against the others in docs/dynamics.md.

use super::{
    advance, cached, error_norm, first_trial, one_step_state, overshoot, restore_one_step,
    BodyState, Evaluation, RateModel, StateArray, Step, StepControl, StepError, Trials,
};

#[derive(Debug, Clone)]
pub struct BogackiShampine {
    pub control: StepControl,
    dt: f64,
    /// f(y_n): the next step's k1.
    current: Option<Vec<Evaluation>>,
}

/// Rates `Σ c_i k_i` (loads taken from the first).
fn combine(ks: &[&[Evaluation]], c: &[f64]) -> Vec<Evaluation> {
    (0..ks[0].len())
        .map(|p| {
            let mut e = Evaluation {
                velocity: [0.0; 2],
                angular_velocity: 0.0,
                ..ks[0][p]
            };
            for (k, &w) in ks.iter().zip(c) {
                e.velocity[0] += w * k[p].velocity[0];
                e.velocity[1] += w * k[p].velocity[1];
                e.angular_velocity += w * k[p].angular_velocity;
            }
            e
        })
        .collect()
}

/// A step's stages: the new state and k2, k3, k4, or how far the new state goes beyond the
/// displacement and rotation bounds (then k4 is not evaluated).
enum Stages {
    Done(Vec<BodyState>, [Vec<Evaluation>; 3]),
    Beyond(f64),
}

const B: [f64; 3] = [2.0 / 9.0, 1.0 / 3.0, 4.0 / 9.0];
const E: [f64; 4] = [-5.0 / 72.0, 1.0 / 12.0, 1.0 / 9.0, -1.0 / 8.0];

impl BogackiShampine {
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

    pub fn state(&self) -> Vec<StateArray> {
        one_step_state(&self.current, self.dt)
    }

    pub fn restore(&mut self, arrays: &[StateArray]) -> Result<(), String> {
        let (current, next) = restore_one_step(arrays)?;
        self.current = Some(current);
        self.dt = next;
        Ok(())
    }

    pub fn current<M: RateModel>(
        &mut self,
        model: &mut M,
        time: f64,
        states: &[BodyState],
    ) -> Result<&[Evaluation], M::Error> {
        cached(&mut self.current, model, time, states)
    }

    /// The stages of a step of `dt`.
    fn stages<M: RateModel>(
        &self,
        model: &mut M,
        time: f64,
        states: &[BodyState],
        k1: &[Evaluation],
        dt: f64,
    ) -> Result<Stages, M::Error> {
        let k2 = model.evaluate(time + 0.5 * dt, &advance(states, k1, 0.5 * dt))?;
        let k3 = model.evaluate(time + 0.75 * dt, &advance(states, &k2, 0.75 * dt))?;
        let y1 = advance(states, &combine(&[k1, &k2, &k3], &B), dt);
        let over = overshoot(&self.control, model, states, &y1);
        if over > 1.0 {
            return Ok(Stages::Beyond(over));
        }
        let k4 = model.evaluate(time + dt, &y1)?;
        Ok(Stages::Done(y1, [k2, k3, k4]))
    }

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
                return Err(trials.too_small(time, dt));
            }
            let (y1, [k2, k3, k4]) = match self.stages(model, time, states, &k1, dt) {
                Ok(Stages::Done(y1, ks)) => (y1, ks),
                Ok(Stages::Beyond(over)) => {
                    trials.rejected += 1;
                    dt *= 0.999 / over;
                    continue;
                }
                Err(e) => {
                    trials.refused(e, &mut dt)?;
                    continue;
                }
            };
            trials.evaluated();
            let d = combine(&[&k1, &k2, &k3, &k4], &E);
            let err = error_norm(
                model,
                d.iter().map(|e| (e.velocity, e.angular_velocity)),
                dt,
            )
            .ok_or(StepError::NonFinite { time })?;
            let factor = if err > 0.0 {
                (0.9 * (self.control.tolerance / err).cbrt()).clamp(0.2, 2.0)
            } else {
                2.0
            };
            if err <= self.control.tolerance {
                model.settle(time + dt);
                *states = y1;
                self.current = Some(k4);
                self.dt = if dt < limit || factor < 1.0 {
                    (dt * factor).min(self.control.max_step)
                } else {
                    self.dt
                };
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

    /// Halving a fixed step divides the error by 8 (third order).
    #[test]
    fn fixed_steps_converge_at_third_order() {
        let e: Vec<f64> = [0.1, 0.05, 0.025]
            .iter()
            .map(|&dt| {
                let mut h = Stepper::new(Scheme::BogackiShampine, fixed(dt));
                orbit_error(&run(&mut h, &mut Orbit, 1.0).0, 1.0)
            })
            .collect();
        for w in e.windows(2) {
            let ratio = w[0] / w[1];
            assert!((7.2..8.8).contains(&ratio), "errors {e:?}, ratio {ratio}");
        }
    }
}

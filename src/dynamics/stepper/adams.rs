//! Variable-step second-order Adams–Bashforth with one coupled evaluation per step, its local
//! error estimated from the evaluation at the new state:
//!
//! ```text
//!   ω = dt/dt₋,   y_{n+1} = y_n + dt [(1 + ω/2) f_n − (ω/2) f_{n−1}],   f_{n+1} = f(y_{n+1})
//!   local error  (2ω + 3)/(12ω) dt³ y'''   with   y''' ≈ 2 f[t_{n+1}, t_n, t_{n−1}]
//! ```
//!
//! (`f[…]` the second divided difference of the rates; for `ω = 1` the error is
//! `5/12 dt³ y'''`). The step is explicit in the history, so the evaluation at the new state is
//! the step's only one: it serves as the error estimate, as the next step's `f_n`, and as the
//! outputs' rates. The first step (no `f_{n−1}`) is Heun's, two evaluations, with the
//! Heun–Euler estimate `dt/2 |f_1 − f_0|`. A step is accepted when the estimate is within the tolerance; the next
//! step is `0.9 dt (tol/err)^{1/3}` (`^{1/2}` after the first step), limited to ×0.2…×2, which
//! also bounds the step ratio ω that the coefficients amplify noise by. A rejected step costs
//! its one evaluation and is retried shorter from the same history.
//!
//! The displacement and rotation bounds are checked on the predicted state itself, before it
//! is evaluated, so they hold exactly for every accepted step. The evaluation at an accepted
//! state is the last the model made (nothing is evaluated between it and the next step), so a
//! solver with memory (the Navier–Stokes flow) commits exactly the accepted states, one flow
//! step per particle step.
//!
//! Why this scheme (docs/dynamics.md): the displacement bound of half a cell sets most steps
//! of a DEP run, and at that step the local error is far below any tolerance that the sub-cell
//! noise of the velocities lets an estimator resolve, so evaluations per step decide the cost:
//! one here, two for Heun, three for Bogacki–Shampine 3(2) with FSAL.

use super::{
    advance, array, cached, error_norm, evaluations, first_trial, flatten_evaluations, overshoot,
    steps, BodyState, Evaluation, RateModel, StateArray, Step, StepControl, StepError, Trials,
};

#[derive(Debug, Clone)]
pub struct Adams {
    pub control: StepControl,
    /// The next step's proposed size.
    dt: f64,
    /// f(y_n).
    current: Option<Vec<Evaluation>>,
    /// f(y_{n−1}) and t_n − t_{n−1}; `None` before the first step.
    previous: Option<(Vec<Evaluation>, f64)>,
    /// err/tol of the last accepted step (0 before the first): the controller's memory.
    last_ratio: f64,
}

/// Rates `a + c (a − b)`: the Adams–Bashforth combination with `c = ω/2`.
fn extrapolate(a: &[Evaluation], b: &[Evaluation], c: f64) -> Vec<Evaluation> {
    a.iter()
        .zip(b)
        .map(|(a, b)| Evaluation {
            velocity: [
                a.velocity[0] + c * (a.velocity[0] - b.velocity[0]),
                a.velocity[1] + c * (a.velocity[1] - b.velocity[1]),
            ],
            angular_velocity: a.angular_velocity + c * (a.angular_velocity - b.angular_velocity),
            ..*a
        })
        .collect()
}

/// Attempts to shrink a step onto the displacement and rotation bounds before it is
/// evaluated (each shrink is a fraction of a percent beyond the so a few suffice).
const BOUND_SHRINKS: usize = 8;

impl Adams {
    pub fn new(control: StepControl) -> Self {
        Self {
            control,
            dt: control.max_step,
            current: None,
            previous: None,
            last_ratio: 0.0,
        }
    }

    pub fn next_step(&self) -> f64 {
        self.dt
    }

    /// `current` (f_n), `stepper.previous` (f_{n−1}, empty before the first step) and
    /// `stepper.steps` (the proposed next step, t_n − t_{n−1}).
    pub fn state(&self) -> Vec<StateArray> {
        let (previous, last) = match &self.previous {
            Some((e, dt)) => (flatten_evaluations(e), *dt),
            None => (Vec::new(), 0.0),
        };
        vec![
            (
                "current".into(),
                flatten_evaluations(self.current.as_deref().unwrap_or_default()),
            ),
            ("stepper.previous".into(), previous),
            ("stepper.steps".into(), vec![self.dt, last]),
            ("stepper.error".into(), vec![self.last_ratio]),
        ]
    }

    pub fn restore(&mut self, arrays: &[StateArray]) -> Result<(), String> {
        let current = evaluations(arrays, "current")?;
        let previous = evaluations(arrays, "stepper.previous")?;
        let (next, last) = steps(arrays)?;
        self.previous = match (previous.len(), last > 0.0) {
            (0, false) => None,
            (n, true) if n == current.len() => Some((previous, last)),
            (n, _) => {
                return Err(format!(
                    "checkpoint array `stepper.previous` holds {n} evaluations and the last step is {last} s; \
                     {} evaluations and a positive step, or none and 0, were expected",
                    current.len()
                ))
            }
        };
        self.last_ratio = match array(arrays, "stepper.error")? {
            [r] if r.is_finite() && *r >= 0.0 => *r,
            other => {
                return Err(format!(
                    "checkpoint array `stepper.error` must hold one error ratio ≥ 0, got {other:?}"
                ))
            }
        };
        self.current = Some(current);
        self.dt = next;
        Ok(())
    }

    /// Evaluation at the current state (computed once, at the start of the run; afterwards
    /// the accepted step's own).
    pub fn current<M: RateModel>(
        &mut self,
        model: &mut M,
        time: f64,
        states: &[BodyState],
    ) -> Result<&[Evaluation], M::Error> {
        cached(&mut self.current, model, time, states)
    }

    /// The predicted state after `dt`, from the history.
    fn predict(&self, states: &[BodyState], f0: &[Evaluation], dt: f64) -> Vec<BodyState> {
        match &self.previous {
            None => advance(states, f0, dt),
            Some((fm, last)) => advance(states, &extrapolate(f0, fm, 0.5 * dt / last), dt),
        }
    }

    /// The local error estimate of a step of `dt` from the new evaluation `f1`, and the
    /// exponent of the step-size update (1 / (order + 1)).
    fn estimate<M: RateModel>(
        &self,
        model: &M,
        f0: &[Evaluation],
        f1: &[Evaluation],
        dt: f64,
    ) -> (Option<f64>, f64) {
        let rates = |e: &Evaluation| (e.velocity, e.angular_velocity);
        match &self.previous {
            None => {
                let d = f0.iter().zip(f1).map(|(a, b)| {
                    let ((va, wa), (vb, wb)) = (rates(a), rates(b));
                    ([vb[0] - va[0], vb[1] - va[1]], wb - wa)
                });
                (error_norm(model, d, 0.5 * dt), 0.5)
            }
            Some((fm, last)) => {
                let w = dt / last;
                // Second divided difference f[t_{n+1}, t_n, t_{n−1}], component by component.
                let dd =
                    |x1: f64, x0: f64, xm: f64| ((x1 - x0) / dt - (x0 - xm) / last) / (dt + last);
                let d = f1.iter().zip(f0).zip(fm).map(|((b, a), m)| {
                    (
                        [
                            dd(b.velocity[0], a.velocity[0], m.velocity[0]),
                            dd(b.velocity[1], a.velocity[1], m.velocity[1]),
                        ],
                        dd(b.angular_velocity, a.angular_velocity, m.angular_velocity),
                    )
                });
                let scale = (2.0 * w + 3.0) / (6.0 * w) * dt * dt * dt;
                (error_norm(model, d, scale), 1.0 / 3.0)
            }
        }
    }

    /// Takes one accepted step of at most `limit` (e.g. up to the next output time).
    pub fn step<M: RateModel>(
        &mut self,
        model: &mut M,
        time: f64,
        states: &mut Vec<BodyState>,
        limit: f64,
    ) -> Result<Step, StepError<M::Error>> {
        let f0 = self
            .current(model, time, states)
            .map_err(StepError::Model)?
            .to_vec();
        let mut dt = first_trial(&self.control, self.dt, model, &f0, time, limit, true)?;
        let mut trials = Trials::new();
        loop {
            if dt < self.control.min_step && dt < limit {
                return Err(trials.too_small(time, dt));
            }
            let mut trial = self.predict(states, &f0, dt);
            for _ in 0..BOUND_SHRINKS {
                let over = overshoot(&self.control, model, states, &trial);
                if over <= 1.0 {
                    break;
                }
                dt *= 0.999 / over;
                trial = self.predict(states, &f0, dt);
            }
            let f1 = match model.evaluate(time + dt, &trial) {
                Ok(f1) => f1,
                // A prediction far too long can reach a state the model refuses (particles
                // overlapping): reject and shorten; after MAX_FAILED_TRIALS the error stands.
                Err(e) => {
                    trials.refused(e, &mut dt)?;
                    continue;
                }
            };
            trials.evaluated();
            let (err, exponent) = self.estimate(model, &f0, &f1, dt);
            let err = err.ok_or(StepError::NonFinite { time })?;
            // The first step is Heun's: the Euler trial and its rates give the error estimate
            // and the trapezoid's corrector, evaluated once more as the history's f_1. An
            // Euler first step would keep its O(dt²) error, at the tolerance, for the whole
            // run (measured: 0.025 µm from the reference at t = 0.1 s on the default scene).
            let (trial, f1) = if self.previous.is_none() && err <= self.control.tolerance {
                let mean = extrapolate(&f0, &f1, -0.5);
                let corrected = advance(states, &mean, dt);
                let over = overshoot(&self.control, model, states, &corrected);
                if over > 1.0 {
                    dt *= 0.999 / over;
                    trials.rejected += 1;
                    continue;
                }
                match model.evaluate(time + dt, &corrected) {
                    Ok(f) => (corrected, f),
                    Err(e) => {
                        trials.refused(e, &mut dt)?;
                        continue;
                    }
                }
            } else {
                (trial, f1)
            };
            let ratio = err / self.control.tolerance;
            let factor = if err > 0.0 {
                (0.9 * ratio.powf(-exponent)).clamp(0.2, 2.0)
            } else {
                2.0
            };
            if err <= self.control.tolerance {
                // PI control after an AB2 step (Gustafsson; Hairer & Wanner II, §IV.2): the
                // last ratio damps the step-size oscillation that the elementary controller
                // keeps up where the stability not accuracy, sets the step (a pair
                // pressed together by the repulsion).
                let factor = if self.previous.is_some() && self.last_ratio > 0.0 && err > 0.0 {
                    (0.9 * ratio.powf(-0.7 * exponent) * self.last_ratio.powf(0.4 * exponent))
                        .clamp(0.2, 2.0)
                } else {
                    factor
                };
                self.last_ratio = ratio;
                model.settle(time + dt);
                *states = trial;
                self.previous = Some((f0, dt));
                self.current = Some(f1);
                // Keep the controller's proposal when only `limit` cut this step short.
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
    use super::super::{Scheme, StepControl, Stepper};

    fn error_at(dt: f64, model: &str) -> f64 {
        let mut h = Stepper::new(Scheme::Adams, fixed(dt));
        match model {
            "orbit" => orbit_error(&run(&mut h, &mut Orbit, 1.0).0, 1.0),
            _ => {
                let s = run(&mut h, &mut Polynomial, 1.0).0;
                // x = 2 + sin t, y = t², angle = t + t³.
                let (t, b) = (1.0f64, s[0]);
                (b.center[0] - 2.0 - t.sin())
                    .abs()
                    .max((b.center[1] - t * t).abs())
                    .max((b.angle - t - t * t * t).abs())
            }
        }
    }

    /// Halving a fixed step divides the global error by 4 (second order): on the orbit and on
    /// rates that depend on time only.
    #[test]
    fn fixed_steps_converge_at_second_order() {
        for model in ["orbit", "polynomial"] {
            let e: Vec<f64> = [0.04, 0.02, 0.01]
                .iter()
                .map(|&dt| error_at(dt, model))
                .collect();
            for w in e.windows(2) {
                let ratio = w[0] / w[1];
                assert!(
                    (3.6..4.5).contains(&ratio),
                    "{model}: errors {e:?}, ratio {ratio}"
                );
            }
        }
    }

    /// The estimate is the step's local error: on `y' = 3t²` (y''' = 6) one AB2 step of `dt`
    /// after one of `dt₋` errs by exactly `(2ω+3)/(12ω) dt³ · 6`, and the estimate says so.
    #[test]
    fn the_estimate_is_the_local_error_of_a_cubic() {
        struct Cubic;
        impl super::RateModel for Cubic {
            type Error = ();
            fn evaluate(
                &mut self,
                t: f64,
                s: &[super::BodyState],
            ) -> Result<Vec<super::Evaluation>, ()> {
                Ok(s.iter()
                    .map(|_| super::Evaluation {
                        velocity: [3.0 * t * t, 0.0],
                        ..Default::default()
                    })
                    .collect())
            }
            fn lever(&self, _k: usize) -> Option<f64> {
                None
            }
        }
        let control = StepControl {
            tolerance: 1e9,
            ..fixed(0.1)
        };
        let mut a = super::Adams::new(control);
        let mut s = vec![super::BodyState {
            center: [0.0, 0.0],
            angle: 0.0,
        }];
        // Heun to 0.1, then AB2 steps of 0.1 (ω = 1) and of 0.05 (ω = 1/2).
        let first = a.step(&mut Cubic, 0.0, &mut s, 0.1).unwrap();
        let y1 = s[0].center[0];
        let second = a.step(&mut Cubic, 0.1, &mut s, 0.1).unwrap();
        let exact_from = |y0: f64, t0: f64, t1: f64| y0 + t1 * t1 * t1 - t0 * t0 * t0;
        let local = exact_from(y1, 0.1, 0.2) - s[0].center[0];
        assert!((local - 5.0 / 12.0 * 1e-3 * 6.0).abs() < 1e-15, "{local}");
        assert!(
            (second.error - local.abs()).abs() < 1e-15,
            "{second:?} {local}"
        );
        let y2 = s[0].center[0];
        let mut a2 = a.clone();
        a2.dt = 0.05;
        let third = a2.step(&mut Cubic, 0.2, &mut s, 0.05).unwrap();
        let local = exact_from(y2, 0.2, 0.25) - s[0].center[0];
        let w: f64 = 0.5;
        let expect = (2.0 * w + 3.0) / (12.0 * w) * 0.05f64.powi(3) * 6.0;
        assert!((local - expect).abs() < 1e-15, "{local} {expect}");
        assert!((third.error - local.abs()).abs() < 1e-15, "{third:?}");
        // The first step's estimate is the Euler trial's error, dt/2 |f1 − f0| = 0.0015; the
        // step taken is Heun's trapezoid, 0.1/2 · (0 + 0.03) = 0.0015 (exact 0.001; Euler
        // would stay at 0).
        assert!((first.error - 0.0015).abs() < 1e-15, "{first:?}");
        assert!((y1 - 0.0015).abs() < 1e-15, "{y1}");
    }
}

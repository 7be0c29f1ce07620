//! Adaptive second-order time stepping of the rigid particles' positions and orientations.
//!
//! The particle ODE `dc_k/dt = U_k(state)`, `dα_k/dt = Ω_k(state)` (velocities from the coupled
//! electric + Stokes evaluation, quasi-static) is advanced by Heun's method (explicit
//! trapezoid), with the embedded Euler step as error estimate:
//!
//! ```text
//!   k1 = f(y_n),  k2 = f(y_n + dt k1),  y_{n+1} = y_n + dt (k1 + k2)/2,
//!   err = dt/2 |k2 - k1|           (positions, and angles times the particle's reach)
//! ```
//!
//! A step is accepted when `err ≤ tol`; the next `dt = 0.9 dt sqrt(tol/err)` (order-1 estimate
//! of an order-2 method), limited to a factor 0.2..2 per step, and always capped by
//! `max_step`, the displacement bound (`|U| dt ≤ max_displacement`, a fraction of a cell, which
//! also bounds marker migration to the neighbouring slab) and the rotation bound
//! (`|Ω| dt ≤ max_rotation`, skipped for rotation-invariant shapes). Rejected steps are retried
//! with the smaller `dt`; so is a step whose predicted state the model refuses to evaluate
//! (particles pushed into each other by a far too long step), up to [`MAX_FAILED_TRIALS`] times
//! in a row. A step below `min_step` is an error, not a silent clamp.

pub use crate::physics::motion::{BodyState, Evaluation};

/// Consecutive trial evaluations that may fail (each shortens the step fivefold) before the
/// model's error stops the run: 5 failures shorten the step by 3125.
pub const MAX_FAILED_TRIALS: usize = 5;

/// The coupled problem as the stepper sees it.
pub trait RateModel {
    type Error;
    fn evaluate(&mut self, time: f64, states: &[BodyState])
        -> Result<Vec<Evaluation>, Self::Error>;
    /// Length that turns an angle error into a position error for particle `k` (its reach);
    /// `None` for rotation-invariant particles, whose angle does not matter.
    fn lever(&self, k: usize) -> Option<f64>;
    /// The state just evaluated at `time` is accepted: the base of the next step's trials.
    fn settle(&mut self, _time: f64) {}
    /// Largest next step the model allows (e.g. a CFL bound), s.
    fn step_limit(&self) -> f64 {
        f64::INFINITY
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepControl {
    pub max_step: f64,
    pub min_step: f64,
    /// Metres per step.
    pub max_displacement: f64,
    /// Radians per step.
    pub max_rotation: f64,
    /// Local error tolerance, metres.
    pub tolerance: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub enum StepError<E> {
    Model(E),
    StepTooSmall {
        time: f64,
        dt: f64,
    },
    /// The error estimate is not finite (the rates blew up between the two stages).
    NonFinite {
        time: f64,
    },
}

/// An accepted step.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    pub dt: f64,
    pub error: f64,
    pub rejected: usize,
}

/// Heun integrator state: the evaluation at the current state and the proposed next dt.
#[derive(Debug, Clone)]
pub struct Heun {
    pub control: StepControl,
    /// The next step's proposed size.
    dt: f64,
    /// f(y_n), reused as the first stage.
    current: Option<Vec<Evaluation>>,
}

fn advance(states: &[BodyState], rates: &[Evaluation], dt: f64) -> Vec<BodyState> {
    states
        .iter()
        .zip(rates)
        .map(|(s, r)| BodyState {
            center: [
                s.center[0] + dt * r.velocity[0],
                s.center[1] + dt * r.velocity[1],
            ],
            angle: s.angle + dt * r.angular_velocity,
        })
        .collect()
}

impl Heun {
    pub fn new(control: StepControl) -> Self {
        assert!(
            control.min_step > 0.0,
            "a zero minimum step lets rejections stall the run"
        );
        Self {
            control,
            dt: control.max_step,
            current: None,
        }
    }

    /// The size proposed for the next step, s (a checkpoint keeps it).
    pub fn next_step(&self) -> f64 {
        self.dt
    }

    /// Continues from a checkpoint: `current` is the evaluation at the checkpoint's state
    /// (the next step's first stage, not recomputed) and `next_step` the proposed step, so
    /// the steps repeat those of the run that wrote it bit for bit.
    pub fn resume(&mut self, current: Vec<Evaluation>, next_step: f64) {
        self.current = Some(current);
        self.dt = next_step;
    }

    /// Largest dt the displacement and rotation bounds allow for `rates`.
    fn bound(&self, model: &impl RateModel, rates: &[Evaluation]) -> f64 {
        let mut dt = self.control.max_step;
        for (k, r) in rates.iter().enumerate() {
            let speed = r.velocity[0].hypot(r.velocity[1]);
            if speed > 0.0 {
                dt = dt.min(self.control.max_displacement / speed);
            }
            if model.lever(k).is_some() && r.angular_velocity != 0.0 {
                dt = dt.min(self.control.max_rotation / r.angular_velocity.abs());
            }
        }
        dt
    }

    /// Evaluation at the current state (computed once and cached).
    pub fn current<M: RateModel>(
        &mut self,
        model: &mut M,
        time: f64,
        states: &[BodyState],
    ) -> Result<&[Evaluation], M::Error> {
        if self.current.is_none() {
            self.current = Some(model.evaluate(time, states)?);
            model.settle(time);
        }
        Ok(self.current.as_deref().unwrap())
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
        if limit.is_nan() || limit <= 0.0 {
            return Err(StepError::StepTooSmall { time, dt: limit });
        }
        let mut dt = self.dt.min(self.bound(model, &k1)).min(model.step_limit());
        // Take the whole remaining interval when the step falls just short of it, rather than
        // leave a sliver of a step (round-off in `t + dt`) that costs two full evaluations.
        if dt >= 0.99 * limit {
            dt = limit;
        }
        let mut rejected = 0;
        let mut failed = 0;
        let mut refused = None;
        loop {
            if dt < self.control.min_step && dt < limit {
                // Shortened below the minimum by refusals: the model's reason is the cause.
                return Err(refused.map_or(StepError::StepTooSmall { time, dt }, StepError::Model));
            }
            let trial = advance(states, &k1, dt);
            let k2 = match model.evaluate(time + dt, &trial) {
                Ok(k2) => k2,
                // The predictor of a step that is far too long can reach a state the model
                // refuses (particles overlapping, say): reject and shorten like any bad step;
                // after MAX_FAILED_TRIALS in a row the model's error stands.
                Err(e) if failed < MAX_FAILED_TRIALS => {
                    failed += 1;
                    rejected += 1;
                    dt *= 0.2;
                    refused = Some(e);
                    continue;
                }
                Err(e) => return Err(StepError::Model(e)),
            };
            refused = None;
            let mut err: f64 = 0.0;
            for (k, (a, b)) in k1.iter().zip(&k2).enumerate() {
                let dx =
                    0.5 * dt * (b.velocity[0] - a.velocity[0]).hypot(b.velocity[1] - a.velocity[1]);
                let da = model.lever(k).map_or(0.0, |l| {
                    0.5 * dt * (b.angular_velocity - a.angular_velocity).abs() * l
                });
                err = err.max(dx).max(da);
                if !(dx.is_finite() && da.is_finite()) {
                    return Err(StepError::NonFinite { time });
                }
            }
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
                    rejected,
                });
            }
            rejected += 1;
            dt *= factor;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Particles on circular orbits about (1, 0) at unit angular speed, spinning at rate 2:
    /// exact solution known in closed form.
    struct Orbit;
    impl RateModel for Orbit {
        type Error = ();
        fn evaluate(&mut self, _t: f64, s: &[BodyState]) -> Result<Vec<Evaluation>, ()> {
            Ok(s.iter()
                .map(|b| Evaluation {
                    velocity: [-b.center[1], b.center[0] - 1.0],
                    angular_velocity: 2.0,
                    ..Default::default()
                })
                .collect())
        }
        fn lever(&self, _k: usize) -> Option<f64> {
            Some(1.0)
        }
    }

    fn run(control: StepControl, t_end: f64) -> (Vec<BodyState>, usize) {
        let mut states = vec![BodyState {
            center: [2.0, 0.0],
            angle: 0.0,
        }];
        let mut h = Heun::new(control);
        let (mut t, mut n) = (0.0, 0);
        while t < t_end {
            let s = h.step(&mut Orbit, t, &mut states, t_end - t).unwrap();
            t += s.dt;
            n += 1;
        }
        (states, n)
    }

    fn error(s: &[BodyState], t: f64) -> f64 {
        (s[0].center[0] - 1.0 - t.cos()).hypot(s[0].center[1] - t.sin())
    }

    /// Uniform motion at unit speed toward x = 1, where the model refuses to evaluate (as
    /// the electric solver refuses overlapping particles).
    struct Drift;
    impl RateModel for Drift {
        type Error = String;
        fn evaluate(&mut self, _t: f64, s: &[BodyState]) -> Result<Vec<Evaluation>, String> {
            if s[0].center[0] >= 1.0 {
                return Err(format!("x = {} is beyond the wall", s[0].center[0]));
            }
            Ok(vec![Evaluation {
                velocity: [1.0, 0.0],
                ..Default::default()
            }])
        }
        fn lever(&self, _k: usize) -> Option<f64> {
            None
        }
    }

    #[test]
    fn a_trial_state_the_model_refuses_shortens_the_step() {
        let control = StepControl {
            max_step: 10.0,
            min_step: 1e-9,
            max_displacement: 1e9,
            max_rotation: 1e9,
            tolerance: 1e9,
        };
        let mut h = Heun::new(control);
        let mut states = vec![BodyState {
            center: [0.0, 0.0],
            angle: 0.0,
        }];
        // dt = 10 → 2 → 0.4: two refused trials, then a step that stays short of the wall.
        let s = h.step(&mut Drift, 0.0, &mut states, 10.0).unwrap();
        assert_eq!(s.rejected, 2);
        assert!((s.dt - 0.4).abs() < 1e-12 && (states[0].center[0] - 0.4).abs() < 1e-12);
        // A state beyond reach of MAX_FAILED_TRIALS shortenings: the model's error stands.
        let mut states = vec![BodyState {
            center: [1.0 - 1e-6, 0.0],
            angle: 0.0,
        }];
        let mut h = Heun::new(control);
        match h.step(&mut Drift, 0.0, &mut states, 10.0) {
            Err(StepError::Model(m)) => assert!(m.contains("beyond the wall"), "{m}"),
            other => panic!("expected the model's error, got {other:?}"),
        }
        // Refusals that shorten the step below the minimum: the model's error, not "step too
        // small" (a pair held at the electric solver's least gap ended that way, unexplained).
        let mut states = vec![BodyState {
            center: [1.0 - 1e-6, 0.0],
            angle: 0.0,
        }];
        let mut h = Heun::new(StepControl {
            min_step: 0.01,
            ..control
        });
        match h.step(&mut Drift, 0.0, &mut states, 10.0) {
            Err(StepError::Model(m)) => assert!(m.contains("beyond the wall"), "{m}"),
            other => panic!("expected the model's error, got {other:?}"),
        }
    }

    #[test]
    fn fixed_steps_converge_at_second_order() {
        let fixed = |dt: f64| StepControl {
            max_step: dt,
            min_step: 1e-12,
            max_displacement: 1e9,
            max_rotation: 1e9,
            tolerance: 1e9,
        };
        let e1 = error(&run(fixed(0.02), 1.0).0, 1.0);
        let e2 = error(&run(fixed(0.01), 1.0).0, 1.0);
        let ratio = e1 / e2;
        assert!(
            (3.6..4.4).contains(&ratio),
            "ratio {ratio}, errors {e1} {e2}"
        );
    }

    #[test]
    fn adaptive_steps_meet_the_tolerance_and_the_displacement_bound() {
        let c = StepControl {
            max_step: 1.0,
            min_step: 1e-9,
            max_displacement: 1.0,
            max_rotation: 0.1,
            tolerance: 1e-6,
        };
        let (s, n) = run(c, 2.0);
        // Global error ~ steps x local tolerance at most.
        assert!(
            error(&s, 2.0) < n as f64 * 1e-6,
            "error {} after {n} steps",
            error(&s, 2.0)
        );
        // Rotation bound 0.1 rad at Ω = 2: at least 40 steps over 2 s.
        assert!(n >= 40, "{n}");
        assert!((s[0].angle - 4.0).abs() < 1e-12);
    }

    #[test]
    fn a_step_below_the_minimum_is_an_error() {
        struct Blowup;
        impl RateModel for Blowup {
            type Error = ();
            fn evaluate(&mut self, t: f64, s: &[BodyState]) -> Result<Vec<Evaluation>, ()> {
                Ok(s.iter()
                    .map(|_| Evaluation {
                        velocity: [1e6 * t * t, 0.0],
                        ..Default::default()
                    })
                    .collect())
            }
            fn lever(&self, _k: usize) -> Option<f64> {
                None
            }
        }
        let c = StepControl {
            max_step: 1.0,
            min_step: 1e-3,
            max_displacement: 1e9,
            max_rotation: 1.0,
            tolerance: 1e-12,
        };
        let mut h = Heun::new(c);
        let mut s = vec![BodyState {
            center: [0.0, 0.0],
            angle: 0.0,
        }];
        assert!(matches!(
            h.step(&mut Blowup, 0.0, &mut s, 1.0),
            Err(StepError::StepTooSmall { .. })
        ));
        assert_eq!(
            s[0].center,
            [0.0, 0.0],
            "state unchanged after a failed step"
        );
    }
}

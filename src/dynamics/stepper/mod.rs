//! Adaptive time stepping of the rigid particles' positions and orientations.
//!
//! The particle ODE `dc_k/dt = U_k(state)`, `dα_k/dt = Ω_k(state)` (velocities from the coupled
//! electric + Stokes evaluation, quasi-static) is smooth and each evaluation is costly, so the
//! schemes here are judged by evaluations per unit of accuracy:
//!
//! - [`Adams`] (the default): variable-step second-order Adams–Bashforth with an error estimate
//!   from the new evaluation, **one evaluation per step** (docs/dynamics.md measures it against
//!   Heun and Bogacki–Shampine);
//! - [`Heun`]: Heun's method with its embedded Euler estimate, two evaluations per step;
//! - [`BogackiShampine`]: the Bogacki–Shampine 3(2) pair with FSAL, three per step.
//!
//! Every scheme keeps the evaluation at its accepted state (the base of the next step and of
//! the outputs), measures its local error in metres (`max_k` of the position error and of the
//! angle error times the particle's reach, rotation-invariant shapes' angles not controlled),
//! accepts a step when `err ≤ tolerance`, and caps each step by `max_step`, by the
//! displacement bound (`|Δc| ≤ max_displacement`, a fraction of a cell by default; markers and
//! warm starts reach their new owners for any displacement), by the rotation bound
//! (`|Δα| ≤ max_rotation`) and by the model's own limit (the Navier–Stokes CFL bound). A trial
//! state that the model refuses (particles pushed into each other by a far too long step) is a
//! rejected step, up to [`MAX_FAILED_TRIALS`] times in a row; a step below `min_step` is an
//! error, not a silent clamp. [`hermite`] interpolates between accepted steps (the outputs at
//! times that no step lands on). A scheme's whole state is a few named arrays
//! ([`Stepper::state`], [`Stepper::restore`]), so a checkpoint restarts it bit for bit.

pub mod adams;
pub mod bogacki_shampine;
pub mod hermite;
pub mod heun;

pub use crate::physics::motion::{BodyState, Evaluation};
pub use adams::Adams;
pub use bogacki_shampine::BogackiShampine;
pub use heun::Heun;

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
    /// The user's cap, s (infinite when the scene sets none).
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

/// A named array of a scheme's state, as a checkpoint keeps it.
pub type StateArray = (String, Vec<f64>);

/// The time-stepping scheme of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scheme {
    Adams,
    Heun,
    BogackiShampine,
}

/// One of the schemes, behind one interface for the run loop.
#[derive(Debug, Clone)]
pub enum Stepper {
    Adams(Adams),
    Heun(Heun),
    BogackiShampine(BogackiShampine),
}

macro_rules! each {
    ($self:expr, $s:ident => $e:expr) => {
        match $self {
            Stepper::Adams($s) => $e,
            Stepper::Heun($s) => $e,
            Stepper::BogackiShampine($s) => $e,
        }
    };
}

impl Stepper {
    pub fn new(scheme: Scheme, control: StepControl) -> Self {
        assert!(
            control.min_step > 0.0,
            "a zero minimum step lets rejections stall the run"
        );
        match scheme {
            Scheme::Adams => Self::Adams(Adams::new(control)),
            Scheme::Heun => Self::Heun(Heun::new(control)),
            Scheme::BogackiShampine => Self::BogackiShampine(BogackiShampine::new(control)),
        }
    }

    pub fn scheme(&self) -> Scheme {
        match self {
            Self::Adams(_) => Scheme::Adams,
            Self::Heun(_) => Scheme::Heun,
            Self::BogackiShampine(_) => Scheme::BogackiShampine,
        }
    }

    /// The size proposed for the next step, s.
    pub fn next_step(&self) -> f64 {
        each!(self, s => s.next_step())
    }

    /// Evaluation at the current state (computed once and cached: the accepted step's own,
    /// or the first evaluation of the run).
    pub fn current<M: RateModel>(
        &mut self,
        model: &mut M,
        time: f64,
        states: &[BodyState],
    ) -> Result<&[Evaluation], M::Error> {
        each!(self, s => s.current(model, time, states))
    }

    /// Takes one accepted step of at most `limit` (e.g. up to the next output time).
    pub fn step<M: RateModel>(
        &mut self,
        model: &mut M,
        time: f64,
        states: &mut Vec<BodyState>,
        limit: f64,
    ) -> Result<Step, StepError<M::Error>> {
        each!(self, s => s.step(model, time, states, limit))
    }

    /// Everything the next steps depend on, as named arrays (the evaluation at the current
    /// state is `current`, six values per particle; the rest is `stepper.*`).
    pub fn state(&self) -> Vec<StateArray> {
        let mut arrays = each!(self, s => s.state());
        for (name, values) in &mut arrays {
            if name == STEPS {
                for v in values.iter_mut().filter(|v| **v == f64::INFINITY) {
                    *v = UNBOUNDED_STEP;
                }
            }
        }
        arrays
    }

    /// Continues from [`Stepper::state`]'s arrays, so that the steps repeat those of the run
    /// that saved them bit for bit; a missing or malformed array is named.
    pub fn restore(&mut self, arrays: &[StateArray]) -> Result<(), String> {
        each!(self, s => s.restore(arrays))
    }
}

/// The bookkeeping of one step's trials: rejections, and the model's refusals in a row.
struct Trials<E> {
    rejected: usize,
    failed: usize,
    refused: Option<E>,
}

impl<E> Trials<E> {
    fn new() -> Self {
        Self {
            rejected: 0,
            failed: 0,
            refused: None,
        }
    }

    /// A trial state the model refused (the predictor of a far too long step can push
    /// particles into each other): reject and shorten fivefold like any bad step; after
    /// [`MAX_FAILED_TRIALS`] in a row the model's error stands.
    fn refused(&mut self, e: E, dt: &mut f64) -> Result<(), StepError<E>> {
        if self.failed >= MAX_FAILED_TRIALS {
            return Err(StepError::Model(e));
        }
        self.failed += 1;
        self.rejected += 1;
        *dt *= 0.2;
        self.refused = Some(e);
        Ok(())
    }

    /// The model evaluated the trial: refusals no longer in a row.
    fn evaluated(&mut self) {
        self.refused = None;
    }

    /// Why a step shortened below the minimum fails: the model's last refusal, if any.
    fn too_small(&mut self, time: f64, dt: f64) -> StepError<E> {
        self.refused
            .take()
            .map_or(StepError::StepTooSmall { time, dt }, StepError::Model)
    }
}

/// The first trial step of a step from rates `f0`: the scheme's proposal `proposed` within
/// the displacement and rotation bounds and the model's limit, then fitted to the stop
/// `limit` away ([`toward`]); an empty or non-number `limit` is an error.
fn first_trial<M: RateModel>(
    control: &StepControl,
    proposed: f64,
    model: &M,
    f0: &[Evaluation],
    time: f64,
    limit: f64,
    split: bool,
) -> Result<f64, StepError<M::Error>> {
    if limit.is_nan() || limit <= 0.0 {
        return Err(StepError::StepTooSmall { time, dt: limit });
    }
    let dt = proposed
        .min(bound(control, model, f0))
        .min(model.step_limit());
    Ok(toward(dt, limit, split))
}

/// The evaluation at the current state from `cache`, made (and settled) once if absent: the
/// accepted step's own, or the first evaluation of the run.
fn cached<'a, M: RateModel>(
    cache: &'a mut Option<Vec<Evaluation>>,
    model: &mut M,
    time: f64,
    states: &[BodyState],
) -> Result<&'a [Evaluation], M::Error> {
    if cache.is_none() {
        *cache = Some(model.evaluate(time, states)?);
        model.settle(time);
    }
    Ok(cache.as_deref().unwrap())
}

/// The state of a one-step scheme (Heun, Bogacki–Shampine): `current` and `stepper.steps`
/// (the proposed next step, 0).
fn one_step_state(current: &Option<Vec<Evaluation>>, dt: f64) -> Vec<StateArray> {
    vec![
        (
            "current".into(),
            flatten_evaluations(current.as_deref().unwrap_or_default()),
        ),
        ("stepper.steps".into(), vec![dt, 0.0]),
    ]
}

/// The inverse of [`one_step_state`]: the current evaluation and the proposed next step.
fn restore_one_step(arrays: &[StateArray]) -> Result<(Vec<Evaluation>, f64), String> {
    let current = evaluations(arrays, "current")?;
    let (next, _) = steps(arrays)?;
    Ok((current, next))
}

/// `states` advanced by `dt` at the constant `rates`.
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

/// Largest dt the displacement and rotation bounds allow at constant `rates`, capped by
/// `max_step`.
fn bound(control: &StepControl, model: &impl RateModel, rates: &[Evaluation]) -> f64 {
    let mut dt = control.max_step;
    for (k, r) in rates.iter().enumerate() {
        let speed = r.velocity[0].hypot(r.velocity[1]);
        if speed > 0.0 {
            dt = dt.min(control.max_displacement / speed);
        }
        if model.lever(k).is_some() && r.angular_velocity != 0.0 {
            dt = dt.min(control.max_rotation / r.angular_velocity.abs());
        }
    }
    dt
}

/// How far the move `from → to` goes beyond the displacement and rotation bounds: the largest
/// ratio of a particle's displacement (rotation) to its bound; ≤ 1 within them.
fn overshoot(
    control: &StepControl,
    model: &impl RateModel,
    from: &[BodyState],
    to: &[BodyState],
) -> f64 {
    let mut worst: f64 = 0.0;
    for (k, (a, b)) in from.iter().zip(to).enumerate() {
        let moved = (b.center[0] - a.center[0]).hypot(b.center[1] - a.center[1]);
        worst = worst.max(moved / control.max_displacement);
        if model.lever(k).is_some() {
            worst = worst.max((b.angle - a.angle).abs() / control.max_rotation);
        }
    }
    worst
}

/// The error norm of a difference of rates `d` times `scale` (s): `max_k` of the position
/// error and the angle error times the reach; `None` when not finite.
fn error_norm(
    model: &impl RateModel,
    d: impl Iterator<Item = ([f64; 2], f64)>,
    scale: f64,
) -> Option<f64> {
    let mut err: f64 = 0.0;
    for (k, (v, w)) in d.enumerate() {
        let dx = scale * v[0].hypot(v[1]);
        let da = model.lever(k).map_or(0.0, |l| scale * w.abs() * l);
        if !(dx.is_finite() && da.is_finite()) {
            return None;
        }
        err = err.max(dx).max(da);
    }
    Some(err)
}

/// The step size taken toward a stop `limit` away when `dt` is proposed: the whole interval
/// when the step falls just short of it (rather than leave a sliver that costs a full
/// evaluation), half of it when two steps reach it (so no step is far shorter than its
/// neighbours, which a multistep scheme's coefficients would amplify).
fn toward(dt: f64, limit: f64, split: bool) -> f64 {
    if dt >= 0.99 * limit {
        limit
    } else if split && dt > 0.5 * limit {
        0.5 * limit
    } else {
        dt
    }
}

/// The evaluations `e` as the flat array of a checkpoint: six values per particle.
pub fn flatten_evaluations(e: &[Evaluation]) -> Vec<f64> {
    e.iter()
        .flat_map(|v| {
            [
                v.velocity[0],
                v.velocity[1],
                v.angular_velocity,
                v.force[0],
                v.force[1],
                v.torque,
            ]
        })
        .collect()
}

/// The inverse of [`flatten_evaluations`]; `None` unless the length is a multiple of six and
/// every value finite.
pub fn unflatten_evaluations(a: &[f64]) -> Option<Vec<Evaluation>> {
    if a.len() % 6 != 0 || !a.iter().all(|v| v.is_finite()) {
        return None;
    }
    Some(
        a.chunks_exact(6)
            .map(|c| Evaluation {
                velocity: [c[0], c[1]],
                angular_velocity: c[2],
                force: [c[3], c[4]],
                torque: c[5],
            })
            .collect(),
    )
}

/// The array called `name` of `arrays`.
fn array<'a>(arrays: &'a [StateArray], name: &str) -> Result<&'a [f64], String> {
    arrays
        .iter()
        .find(|(n, _)| n == name)
        .map(|(_, a)| a.as_slice())
        .ok_or_else(|| format!("the checkpoint has no array `{name}` (stepper state)"))
}

/// The evaluations stored as `name`.
fn evaluations(arrays: &[StateArray], name: &str) -> Result<Vec<Evaluation>, String> {
    unflatten_evaluations(array(arrays, name)?)
        .ok_or_else(|| format!("checkpoint array `{name}` is not six finite values per particle"))
}

/// Name of the proposed next step and the last step in [`Stepper::state`].
const STEPS: &str = "stepper.steps";

/// The proposed step is infinite while the scene sets no `max_step` and no step has been
/// shortened by the controller; a checkpoint holds finite values only, so [`Stepper::state`]
/// writes it as `f64::MAX` (no step is that long) and [`steps`] reads it back as infinity.
const UNBOUNDED_STEP: f64 = f64::MAX;

/// `stepper.steps`: the proposed next step and the last step, s.
fn steps(arrays: &[StateArray]) -> Result<(f64, f64), String> {
    match array(arrays, STEPS)? {
        [next, last] if next.is_finite() && *next > 0.0 && last.is_finite() && *last >= 0.0 => {
            let next = if *next == UNBOUNDED_STEP {
                f64::INFINITY
            } else {
                *next
            };
            Ok((next, *last))
        }
        other => Err(format!(
            "checkpoint array `stepper.steps` must hold a positive next step and a last step, got {other:?}"
        )),
    }
}

#[cfg(test)]
pub(crate) mod test_models {
    //! ODEs with closed-form solutions that the schemes' tests share.
    use super::*;

    /// Particles on circular orbits about (1, 0) at unit angular speed, spinning at rate 2.
    pub struct Orbit;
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

    /// Distance from the exact orbit at `t`, starting from (2, 0).
    pub fn orbit_error(s: &[BodyState], t: f64) -> f64 {
        (s[0].center[0] - 1.0 - t.cos()).hypot(s[0].center[1] - t.sin())
    }

    /// A particle whose angle turns at `ω(t) = 1 + 3t²` and which moves at `(cos t, 2t)`:
    /// rates that depend on time only, so each scheme's error is its quadrature error.
    pub struct Polynomial;
    impl RateModel for Polynomial {
        type Error = ();
        fn evaluate(&mut self, t: f64, s: &[BodyState]) -> Result<Vec<Evaluation>, ()> {
            Ok(s.iter()
                .map(|_| Evaluation {
                    velocity: [t.cos(), 2.0 * t],
                    angular_velocity: 1.0 + 3.0 * t * t,
                    ..Default::default()
                })
                .collect())
        }
        fn lever(&self, _k: usize) -> Option<f64> {
            Some(1.0)
        }
    }

    /// Uniform motion at unit speed toward x = 1, where the model refuses to evaluate (as
    /// the electric solver refuses overlapping particles).
    pub struct Drift;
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

    /// Step limits so loose that `max_step` (or the error) sets every step.
    pub fn fixed(dt: f64) -> StepControl {
        StepControl {
            max_step: dt,
            min_step: 1e-12,
            max_displacement: 1e9,
            max_rotation: 1e9,
            tolerance: 1e9,
        }
    }

    /// Runs `stepper` on `model` from (2, 0) to `t_end`; final states and step count.
    pub fn run<M: RateModel>(
        stepper: &mut Stepper,
        model: &mut M,
        t_end: f64,
    ) -> (Vec<BodyState>, usize) {
        let mut states = vec![BodyState {
            center: [2.0, 0.0],
            angle: 0.0,
        }];
        let (mut t, mut n) = (0.0, 0);
        while t < t_end {
            let s = match stepper.step(model, t, &mut states, t_end - t) {
                Ok(s) => s,
                Err(_) => panic!("step at t = {t} failed"),
            };
            t = if s.dt == t_end - t { t_end } else { t + s.dt };
            n += 1;
        }
        (states, n)
    }
}

#[cfg(test)]
mod tests {
    use super::test_models::*;
    use super::*;

    const SCHEMES: [Scheme; 3] = [Scheme::Adams, Scheme::Heun, Scheme::BogackiShampine];

    /// A trial state the model refuses shortens the step, for every scheme; beyond reach of
    /// MAX_FAILED_TRIALS shortenings (or below the minimum step) the model's error stands.
    #[test]
    fn a_trial_state_the_model_refuses_shortens_the_step() {
        let control = StepControl {
            max_step: 10.0,
            min_step: 1e-9,
            max_displacement: 1e9,
            max_rotation: 1e9,
            tolerance: 1e9,
        };
        for scheme in SCHEMES {
            let mut h = Stepper::new(scheme, control);
            let mut states = vec![BodyState {
                center: [0.0, 0.0],
                angle: 0.0,
            }];
            // dt = 10 → 2 → 0.4: two refused trials, then a step that stays short of the wall.
            let s = h.step(&mut Drift, 0.0, &mut states, 10.0).unwrap();
            assert!(s.rejected >= 2, "{scheme:?}: {s:?}");
            assert!(
                states[0].center[0] < 1.0 && s.dt <= 0.4 + 1e-12,
                "{scheme:?}: {s:?}"
            );
            for min_step in [1e-9, 0.01] {
                let mut states = vec![BodyState {
                    center: [1.0 - 1e-6, 0.0],
                    angle: 0.0,
                }];
                let mut h = Stepper::new(
                    scheme,
                    StepControl {
                        min_step,
                        ..control
                    },
                );
                match h.step(&mut Drift, 0.0, &mut states, 10.0) {
                    Err(StepError::Model(m)) => assert!(m.contains("beyond the wall"), "{m}"),
                    other => panic!("{scheme:?}: expected the model's error, got {other:?}"),
                }
            }
        }
    }

    #[test]
    fn a_step_below_the_minimum_is_an_error_and_leaves_the_state() {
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
        for scheme in SCHEMES {
            let mut h = Stepper::new(scheme, c);
            let mut s = vec![BodyState {
                center: [0.0, 0.0],
                angle: 0.0,
            }];
            assert!(
                matches!(
                    h.step(&mut Blowup, 0.0, &mut s, 1.0),
                    Err(StepError::StepTooSmall { .. })
                ),
                "{scheme:?}"
            );
            assert_eq!(
                s[0].center,
                [0.0, 0.0],
                "{scheme:?}: state changed by a failed step"
            );
        }
    }

    /// The displacement and rotation bounds hold for every step of every scheme, and the
    /// adaptive steps meet the tolerance: global error ~ steps × local tolerance at most.
    #[test]
    fn adaptive_steps_meet_the_tolerance_and_the_bounds() {
        let c = StepControl {
            max_step: f64::INFINITY,
            min_step: 1e-9,
            max_displacement: 0.3,
            max_rotation: 0.1,
            tolerance: 1e-6,
        };
        for scheme in SCHEMES {
            let mut h = Stepper::new(scheme, c);
            let mut states = vec![BodyState {
                center: [2.0, 0.0],
                angle: 0.0,
            }];
            let (mut t, mut n) = (0.0, 0);
            while t < 2.0 {
                let before = states.clone();
                let s = h.step(&mut Orbit, t, &mut states, 2.0 - t).unwrap();
                t = if s.dt == 2.0 - t { 2.0 } else { t + s.dt };
                n += 1;
                let moved = (states[0].center[0] - before[0].center[0])
                    .hypot(states[0].center[1] - before[0].center[1]);
                let turned = (states[0].angle - before[0].angle).abs();
                assert!(moved <= 0.3 * (1.0 + 1e-9), "{scheme:?}: moved {moved}");
                assert!(turned <= 0.1 * (1.0 + 1e-9), "{scheme:?}: turned {turned}");
            }
            let e = orbit_error(&states, 2.0);
            assert!(e < n as f64 * 1e-6, "{scheme:?}: error {e} after {n} steps");
            // Rotation bound 0.1 rad at Ω = 2: at least 40 steps over 2 s.
            assert!(n >= 40, "{scheme:?}: {n}");
            assert!((states[0].angle - 4.0).abs() < 1e-9, "{scheme:?}");
        }
    }

    /// No step cap, rotation up to 1 rad, tolerance 1e-5 (displacement as the test sets it).
    fn unbounded() -> StepControl {
        StepControl {
            max_step: f64::INFINITY,
            min_step: 1e-9,
            max_displacement: f64::INFINITY,
            max_rotation: 1.0,
            tolerance: 1e-5,
        }
    }

    /// One particle at (2, 0) on its orbit.
    fn orbit_start() -> Vec<BodyState> {
        vec![BodyState {
            center: [2.0, 0.0],
            angle: 0.0,
        }]
    }

    /// Without a `max_step` the proposed step is infinite until the controller shortens one:
    /// the state holds only finite values (a checkpoint refuses others), and a stepper
    /// restored from it proposes the same infinite step.
    #[test]
    fn an_unbounded_proposed_step_is_saved_finite_and_restored_infinite() {
        let c = StepControl {
            max_displacement: 0.5,
            ..unbounded()
        };
        for scheme in SCHEMES {
            let mut a = Stepper::new(scheme, c);
            a.current(&mut Orbit, 0.0, &orbit_start()).unwrap();
            assert_eq!(a.next_step(), f64::INFINITY, "{scheme:?}");
            let saved = a.state();
            assert!(
                saved.iter().all(|(_, v)| v.iter().all(|x| x.is_finite())),
                "{scheme:?}: {saved:?}"
            );
            let mut b = Stepper::new(scheme, c);
            b.restore(&saved).unwrap();
            assert_eq!(b.next_step(), f64::INFINITY, "{scheme:?}");
        }
    }

    /// Steps land on the stop they are given, and a restored stepper repeats the steps of
    /// the one whose state it took, bit for bit.
    #[test]
    fn a_restored_stepper_repeats_the_steps_bit_for_bit() {
        let c = StepControl {
            max_displacement: 0.5,
            ..unbounded()
        };
        for scheme in SCHEMES {
            let mut a = Stepper::new(scheme, c);
            let mut states = orbit_start();
            let mut t = 0.0;
            for _ in 0..5 {
                let s = a.step(&mut Orbit, t, &mut states, 10.0).unwrap();
                t += s.dt;
            }
            a.current(&mut Orbit, t, &states).unwrap();
            let saved = a.state();
            let mut b = Stepper::new(scheme, c);
            b.restore(&saved).unwrap();
            let (mut sa, mut sb) = (states.clone(), states.clone());
            let (mut ta, mut tb) = (t, t);
            for _ in 0..5 {
                ta += a.step(&mut Orbit, ta, &mut sa, 10.0).unwrap().dt;
                tb += b.step(&mut Orbit, tb, &mut sb, 10.0).unwrap().dt;
            }
            assert_eq!(ta.to_bits(), tb.to_bits(), "{scheme:?}");
            assert_eq!(sa, sb, "{scheme:?}");
            // A stop 0.7 proposed steps away is reached exactly.
            let stop = 0.7 * a.next_step();
            let s = a.step(&mut Orbit, ta, &mut sa, stop).unwrap();
            assert_eq!(s.dt, stop, "{scheme:?}");
            // A malformed state is named, not taken.
            let mut bad = saved.clone();
            for (n, v) in bad.iter_mut() {
                if n == "stepper.steps" {
                    v[0] = -1.0;
                }
            }
            let e = Stepper::new(scheme, c).restore(&bad).unwrap_err();
            assert!(e.contains("stepper.steps"), "{scheme:?}: {e}");
        }
    }
}

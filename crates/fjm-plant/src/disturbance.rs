//! Disturbances, uncertainties and actuator faults, per channel and per joint, composed from
//! typed [`Term`]s.
//!
//! The channels follow (3)–(4):
//!
//! | channel | symbol | side | enters as |
//! |---|---|---|---|
//! | [`Channel::LinkUncertainty`] | Δf(x, t) | link | `D⁻¹(d_s − Δf)` |
//! | [`Channel::LinkDisturbance`] | d_s(t) | link | `D⁻¹(d_s − Δf)` |
//! | [`Channel::MotorDisturbance`] | d_m(t) | motor | `J⁻¹(F_a f_a + d_m)` |
//! | [`Channel::ActuatorFault`] | f_a(t), F_a diagonal | motor | `J⁻¹(F_a f_a + d_m)` |
//!
//! The paper's example (58): `Δf = 0.5 sin(0.3 t) + 0.7 sign(x1) + 2‖x̂‖`, `d = 4` on
//! `4 ≤ t ≤ 9`:
//!
//! ```
//! use fjm_plant::{Channel, Disturbances, Term};
//! let df = Term::sine(0.5, 0.3, 0.0) + Term::SignOfLinkAngle { c: 0.7 } + Term::ErrorNorm { c: 2.0, scale_motor_by_reduction: false };
//! let d = Disturbances::none(1)
//!     .with(Channel::LinkUncertainty, 0, df)
//!     .with(Channel::ActuatorFault, 0, Term::step(4.0, 4.0, 9.0));
//! assert!(d.check(1).is_ok());
//! ```
//!
//! In a scenario file (TOML), per channel one term per joint:
//!
//! ```toml
//! [disturbances]
//! link_uncertainty = [{ kind = "sum", terms = [
//!     { kind = "sine", amplitude = 0.5, omega = 0.3 },
//!     { kind = "sign_of_link_angle", c = 0.7 },
//!     { kind = "error_norm", c = 2.0 } ] }]
//! actuator_fault = [{ kind = "step", value = 4.0, t0 = 4.0, t1 = 9.0 }]
//! ```

use serde::{Deserialize, Serialize};

use crate::error::PlantError;
use crate::state::{link_side_scale, StateRef};

fn infinity() -> f64 {
    f64::INFINITY
}

fn is_false(b: &bool) -> bool {
    !*b
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// One scalar disturbance term for joint `i`, a function of time and state.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Term {
    /// 0.
    #[default]
    Zero,
    /// `value`.
    Constant {
        /// The constant.
        value: f64,
    },
    /// `value` on the closed window `t0 ≤ t ≤ t1`, else 0 (`t1` defaults to +∞).
    Step {
        /// Height.
        value: f64,
        /// Start time \[s\].
        t0: f64,
        /// End time \[s\] (inclusive).
        #[serde(default = "infinity")]
        t1: f64,
    },
    /// `amplitude · sin(omega · t + phase)`.
    Sine {
        /// Amplitude.
        amplitude: f64,
        /// Angular frequency \[rad/s\].
        omega: f64,
        /// Phase \[rad\] (default 0).
        #[serde(default, skip_serializing_if = "is_zero")]
        phase: f64,
    },
    /// `c · sign(q_i)` of the joint's own link angle, with `sign(0) = 0`.
    SignOfLinkAngle {
        /// Gain.
        c: f64,
    },
    /// `c · ‖x̂‖₂` with `x̂ = x − x_des` (unbounded, state dependent). With
    /// `scale_motor_by_reduction`, the motor entries of `x̂` (θm and θ̇m) are multiplied by
    /// `r` first (docs/math.md §5: `‖T x̂‖`, link-side units).
    ErrorNorm {
        /// Gain.
        c: f64,
        /// Scale the motor entries of `x̂` by `r`.
        #[serde(default, skip_serializing_if = "is_false")]
        scale_motor_by_reduction: bool,
    },
    /// `c · sign(α_i)` of the joint's own spring deflection `α_i = q_i − r_i θm_i` (the
    /// paper's `sign(x1)` on its state (55), `x1 = α`), with `sign(0) = 0`.
    SignOfDeflection {
        /// Gain.
        c: f64,
    },
    /// `c · ‖P x̂‖₂`: the tracking error in the paper's coordinates (55),
    /// `[α̂, r θ̂m, α̂̇, r θ̂̇m]` with `α = q − r θm` (link-side units; for r = 1 exactly the
    /// paper's `‖x̂‖` on `[α, θm, α̇, θ̇m]`, docs/math.md §4).
    PaperErrorNorm {
        /// Gain.
        c: f64,
    },
    /// `c · ‖x‖₂`.
    StateNorm {
        /// Gain.
        c: f64,
    },
    /// The sum of the terms.
    Sum {
        /// Terms.
        terms: Vec<Term>,
    },
}

/// What a [`Term`] may depend on, for one evaluation of the right-hand side.
#[derive(Clone, Copy, Debug)]
pub struct EvalContext<'a> {
    /// Time \[s\].
    pub t: f64,
    /// Link angles `q` (n).
    pub q: &'a [f64],
    /// `‖x̂‖₂`.
    pub error_norm: f64,
    /// `‖T x̂‖₂` with the motor entries scaled by `r`.
    pub scaled_error_norm: f64,
    /// `‖P x̂‖₂`, the error in the paper's coordinates `[α̂, r θ̂m, α̂̇, r θ̂̇m]`.
    pub paper_error_norm: f64,
    /// `‖x‖₂`.
    pub state_norm: f64,
    /// Motor angles `θm` (n).
    pub theta_m: &'a [f64],
    /// Reductions `r` (n).
    pub reduction: &'a [f64],
}

impl<'a> EvalContext<'a> {
    /// Context from the state `x = [q, θm, q̇, θ̇m]` (4n), the tracking error `x̂` (4n; `None`:
    /// `x̂ = x`, i.e. `x_des = 0`) and the reductions `r` (n). Does not allocate.
    ///
    /// # Panics
    /// If `x` (or `x̂`) is not 4n long.
    pub fn new(t: f64, x: &'a [f64], x_hat: Option<&[f64]>, reduction: &'a [f64]) -> Self {
        let n = reduction.len();
        assert_eq!(x.len(), 4 * n, "state: expected nx = {}, got {}", 4 * n, x.len());
        let e = x_hat.unwrap_or(x);
        assert_eq!(e.len(), 4 * n, "x_hat: expected nx = {}, got {}", 4 * n, e.len());
        let (mut en, mut es, mut xn) = (0.0, 0.0, 0.0);
        for (k, (&ek, &xk)) in e.iter().zip(x).enumerate() {
            en += ek * ek;
            xn += xk * xk;
            // T = diag(I, r, I, r)
            let s = link_side_scale(reduction, k) * ek;
            es += s * s;
        }
        // P T x̂ = [ê_q − r ê_θ, r ê_θ, ê̇_q − r ê̇_θ, r ê̇_θ]
        let err = StateRef::split(e, n);
        let mut ep = 0.0;
        for (i, &r) in reduction.iter().enumerate() {
            for (link, motor) in [(err.q[i], err.theta[i]), (err.qd[i], err.thetad[i])] {
                let m = r * motor;
                let a = link - m;
                ep += a * a + m * m;
            }
        }
        let xs = StateRef::split(x, n);
        Self {
            t,
            q: xs.q,
            error_norm: en.sqrt(),
            scaled_error_norm: es.sqrt(),
            paper_error_norm: ep.sqrt(),
            state_norm: xn.sqrt(),
            theta_m: xs.theta,
            reduction,
        }
    }
}

fn sign(v: f64) -> f64 {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

impl Term {
    /// `Constant { value }`.
    pub fn constant(value: f64) -> Self {
        Term::Constant { value }
    }

    /// `Step { value, t0, t1 }`.
    pub fn step(value: f64, t0: f64, t1: f64) -> Self {
        Term::Step { value, t0, t1 }
    }

    /// `Sine { amplitude, omega, phase }`.
    pub fn sine(amplitude: f64, omega: f64, phase: f64) -> Self {
        Term::Sine { amplitude, omega, phase }
    }

    /// True if the term needs the tracking error `x̂` (an `error_norm`, alone or inside a
    /// sum), so a runner must sample the reference at the integrator's stage times.
    pub fn uses_tracking_error(&self) -> bool {
        match self {
            Term::ErrorNorm { .. } | Term::PaperErrorNorm { .. } => true,
            Term::Sum { terms } => terms.iter().any(Term::uses_tracking_error),
            _ => false,
        }
    }

    /// The term's value for joint `joint`. Does not allocate.
    pub fn eval(&self, ctx: &EvalContext<'_>, joint: usize) -> f64 {
        match self {
            Term::Zero => 0.0,
            Term::Constant { value } => *value,
            Term::Step { value, t0, t1 } => {
                if ctx.t >= *t0 && ctx.t <= *t1 {
                    *value
                } else {
                    0.0
                }
            }
            Term::Sine { amplitude, omega, phase } => amplitude * (omega * ctx.t + phase).sin(),
            Term::SignOfLinkAngle { c } => c * sign(ctx.q[joint]),
            Term::ErrorNorm { c, scale_motor_by_reduction } => {
                c * if *scale_motor_by_reduction { ctx.scaled_error_norm } else { ctx.error_norm }
            }
            Term::SignOfDeflection { c } => c * sign(ctx.q[joint] - ctx.reduction[joint] * ctx.theta_m[joint]),
            Term::PaperErrorNorm { c } => c * ctx.paper_error_norm,
            Term::StateNorm { c } => c * ctx.state_norm,
            Term::Sum { terms } => terms.iter().map(|t| t.eval(ctx, joint)).sum(),
        }
    }

    /// True for `Zero` and for sums of nothing but zeros.
    pub fn is_zero(&self) -> bool {
        match self {
            Term::Zero => true,
            Term::Sum { terms } => terms.iter().all(Term::is_zero),
            _ => false,
        }
    }

    /// Checks that every number is finite (`t1` may be +∞) and `t0 ≤ t1`.
    pub fn check(&self) -> Result<(), String> {
        let finite = |name: &str, v: f64| if v.is_finite() { Ok(()) } else { Err(format!("{name} must be finite, got {v}")) };
        match self {
            Term::Zero => Ok(()),
            Term::Constant { value } => finite("value", *value),
            Term::Step { value, t0, t1 } => {
                finite("value", *value)?;
                finite("t0", *t0)?;
                if t1.is_nan() || t1 < t0 {
                    return Err(format!("step window needs t0 ≤ t1, got t0 = {t0}, t1 = {t1}"));
                }
                Ok(())
            }
            Term::Sine { amplitude, omega, phase } => {
                finite("amplitude", *amplitude)?;
                finite("omega", *omega)?;
                finite("phase", *phase)
            }
            Term::SignOfLinkAngle { c }
            | Term::SignOfDeflection { c }
            | Term::ErrorNorm { c, .. }
            | Term::PaperErrorNorm { c }
            | Term::StateNorm { c } => finite("c", *c),
            Term::Sum { terms } => terms.iter().try_for_each(Term::check),
        }
    }
}

impl std::ops::Add for Term {
    type Output = Term;
    /// Composes into a (flat) [`Term::Sum`].
    fn add(self, rhs: Term) -> Term {
        let mut terms = match self {
            Term::Sum { terms } => terms,
            Term::Zero => Vec::new(),
            t => vec![t],
        };
        match rhs {
            Term::Sum { terms: more } => terms.extend(more),
            Term::Zero => {}
            t => terms.push(t),
        }
        Term::Sum { terms }
    }
}

/// A disturbance channel of (3)–(4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Channel {
    /// Δf(x, t), link side, subtracted: `D⁻¹(d_s − Δf)`.
    LinkUncertainty,
    /// d_s(t), link side.
    LinkDisturbance,
    /// d_m(t), motor side.
    MotorDisturbance,
    /// f_a(t), motor side, through the diagonal fault matrix F_a.
    ActuatorFault,
}

impl Channel {
    /// All four channels.
    pub const ALL: [Channel; 4] = [Channel::LinkUncertainty, Channel::LinkDisturbance, Channel::MotorDisturbance, Channel::ActuatorFault];

    /// The field name (`link_uncertainty`, …).
    pub fn as_str(self) -> &'static str {
        match self {
            Channel::LinkUncertainty => "link_uncertainty",
            Channel::LinkDisturbance => "link_disturbance",
            Channel::MotorDisturbance => "motor_disturbance",
            Channel::ActuatorFault => "actuator_fault",
        }
    }
}

/// Per-channel, per-joint disturbance terms. A channel is either empty (nothing) or has one
/// term per joint; `fault_matrix` is either empty (F_a = I) or the n diagonal entries of F_a.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Disturbances {
    /// Δf, per joint.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub link_uncertainty: Vec<Term>,
    /// d_s, per joint.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub link_disturbance: Vec<Term>,
    /// d_m, per joint.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub motor_disturbance: Vec<Term>,
    /// f_a, per joint.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub actuator_fault: Vec<Term>,
    /// diag(F_a), per joint (empty: identity).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub fault_matrix: Vec<f64>,
}

impl Disturbances {
    /// No disturbance on an `n`-joint robot (every channel `Zero`, `F_a = I`).
    pub fn none(n: usize) -> Self {
        let z = vec![Term::Zero; n];
        Self {
            link_uncertainty: z.clone(),
            link_disturbance: z.clone(),
            motor_disturbance: z.clone(),
            actuator_fault: z,
            fault_matrix: vec![1.0; n],
        }
    }

    /// The terms of a channel.
    pub fn channel(&self, c: Channel) -> &[Term] {
        match c {
            Channel::LinkUncertainty => &self.link_uncertainty,
            Channel::LinkDisturbance => &self.link_disturbance,
            Channel::MotorDisturbance => &self.motor_disturbance,
            Channel::ActuatorFault => &self.actuator_fault,
        }
    }

    fn channel_mut(&mut self, c: Channel) -> &mut Vec<Term> {
        match c {
            Channel::LinkUncertainty => &mut self.link_uncertainty,
            Channel::LinkDisturbance => &mut self.link_disturbance,
            Channel::MotorDisturbance => &mut self.motor_disturbance,
            Channel::ActuatorFault => &mut self.actuator_fault,
        }
    }

    /// Replaces the term of `joint` in channel `c` (the channel grows with `Zero` terms as
    /// needed).
    pub fn set(&mut self, c: Channel, joint: usize, term: Term) -> &mut Self {
        let ch = self.channel_mut(c);
        if ch.len() <= joint {
            ch.resize(joint + 1, Term::Zero);
        }
        ch[joint] = term;
        self
    }

    /// Adds `term` to the term of `joint` in channel `c` (composes a sum).
    pub fn add(&mut self, c: Channel, joint: usize, term: Term) -> &mut Self {
        let ch = self.channel_mut(c);
        if ch.len() <= joint {
            ch.resize(joint + 1, Term::Zero);
        }
        let old = std::mem::take(&mut ch[joint]);
        ch[joint] = if old.is_zero() { term } else { old + term };
        self
    }

    /// Builder form of [`Disturbances::add`].
    pub fn with(mut self, c: Channel, joint: usize, term: Term) -> Self {
        self.add(c, joint, term);
        self
    }

    /// Sets diag(F_a).
    pub fn with_fault_matrix(mut self, f: Vec<f64>) -> Self {
        self.fault_matrix = f;
        self
    }

    /// Checks the sizes against `n` joints (channels growing with `set`/`add` are padded
    /// with `Zero` only up to the highest joint used: call this once at setup) and the terms.
    ///
    /// # Errors
    /// [`PlantError::Disturbance`] naming the channel.
    pub fn check(&self, n: usize) -> Result<(), PlantError> {
        for c in Channel::ALL {
            let ch = self.channel(c);
            if !(ch.is_empty() || ch.len() == n) {
                return Err(PlantError::Disturbance {
                    channel: c.as_str().into(),
                    reason: format!("expected {n} terms (one per joint) or none, got {}", ch.len()),
                });
            }
            for (i, t) in ch.iter().enumerate() {
                t.check()
                    .map_err(|reason| PlantError::Disturbance { channel: c.as_str().into(), reason: format!("joint {i}: {reason}") })?;
            }
        }
        if !(self.fault_matrix.is_empty() || self.fault_matrix.len() == n) {
            return Err(PlantError::Disturbance {
                channel: "fault_matrix".into(),
                reason: format!("expected {n} diagonal entries or none, got {}", self.fault_matrix.len()),
            });
        }
        if let Some(v) = self.fault_matrix.iter().find(|v| !v.is_finite()) {
            return Err(PlantError::Disturbance { channel: "fault_matrix".into(), reason: format!("entries must be finite, got {v}") });
        }
        Ok(())
    }

    /// Pads every non-empty channel to `n` joints with `Zero` terms (after `set`/`add`).
    pub fn padded(mut self, n: usize) -> Self {
        for c in Channel::ALL {
            let ch = self.channel_mut(c);
            if !ch.is_empty() && ch.len() < n {
                ch.resize(n, Term::Zero);
            }
        }
        self
    }

    /// True if every term is zero.
    pub fn is_none(&self) -> bool {
        Channel::ALL.iter().all(|c| self.channel(*c).iter().all(Term::is_zero))
    }

    fn term(&self, c: Channel, i: usize) -> Option<&Term> {
        self.channel(c).get(i)
    }

    /// Values of one channel, per joint (the raw term values; F_a not applied). Does not
    /// allocate.
    pub fn channel_values(&self, c: Channel, ctx: &EvalContext<'_>, out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.term(c, i).map_or(0.0, |t| t.eval(ctx, i));
        }
    }

    /// The link-side generalized force `d_s − Δf` (n). Does not allocate.
    pub fn link_side(&self, ctx: &EvalContext<'_>, out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate() {
            let ds = self.term(Channel::LinkDisturbance, i).map_or(0.0, |t| t.eval(ctx, i));
            let df = self.term(Channel::LinkUncertainty, i).map_or(0.0, |t| t.eval(ctx, i));
            *o = ds - df;
        }
    }

    /// The motor-side torque `F_a f_a + d_m` (n). Does not allocate.
    pub fn motor_side(&self, ctx: &EvalContext<'_>, out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate() {
            let fa = self.term(Channel::ActuatorFault, i).map_or(0.0, |t| t.eval(ctx, i));
            let f = self.fault_matrix.get(i).copied().unwrap_or(1.0);
            let dm = self.term(Channel::MotorDisturbance, i).map_or(0.0, |t| t.eval(ctx, i));
            *o = f * fa + dm;
        }
    }
}

/// What the right-hand side needs besides `(t, x, U)`: the disturbances (if any) and the
/// tracking error `x̂ = x − x_des` for [`Term::ErrorNorm`] (`None`: `x̂ = x`).
#[derive(Clone, Copy, Debug, Default)]
pub struct DisturbanceInputs<'a> {
    /// The disturbances (`None`: nominal plant, `H = 0`).
    pub disturbances: Option<&'a Disturbances>,
    /// `x̂ = x − x_des` (4n), supplied by the runner.
    pub x_hat: Option<&'a [f64]>,
}

impl<'a> DisturbanceInputs<'a> {
    /// No disturbance.
    pub const NONE: DisturbanceInputs<'static> = DisturbanceInputs { disturbances: None, x_hat: None };

    /// Disturbances with the current tracking error.
    pub fn new(disturbances: &'a Disturbances, x_hat: Option<&'a [f64]>) -> Self {
        Self { disturbances: Some(disturbances), x_hat }
    }
}

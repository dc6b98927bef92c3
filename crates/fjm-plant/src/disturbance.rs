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

use std::sync::Arc;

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
///
/// In TOML a term is a table with `kind`: one of [`Term::BUILTIN_KINDS`], read strictly, or
/// any other name, kept as a [`Term::Custom`] table for the program that knows that kind to
/// read and build ([`CustomTerm`]; `fjm_sim::Registry::with_term`).
// The derived serde code is `Term::serialize`/`Term::deserialize` (`remote = "Self"`) for the
// built-in kinds; the trait impls below add `Custom`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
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
    /// A term written outside fjm ([`UserTerm`]), with the table it was read from.
    #[serde(skip)]
    Custom(Box<CustomTerm>),
}

/// A disturbance or fault term written outside fjm: its value for one joint, a function of
/// time and state ([`EvalContext`]), in the channel's unit (N·m on the link side, motor N·m
/// on the motor side).
///
/// `eval` runs inside the plant's right-hand side, at every integrator stage: it must not
/// allocate, lock or block, and should be cheap. Terms are `f64` only, like the built-in
/// ones: the right-hand side adds their value as a constant ([`crate::FjmModel::rhs_generic`]
/// takes the evaluated torques as `f64`), and linearization ([`crate::linearize`],
/// [`crate::linearize_exact`], the pre-run check) is of the **nominal plant without
/// disturbances** — no term, built-in or yours, enters a Jacobian.
///
/// ```
/// use fjm_plant::{EvalContext, StateRef, Term, UserTerm};
/// /// Viscous friction on the link, `c · q̇_i` (for the `link_uncertainty` channel, Δf).
/// #[derive(Debug)]
/// struct Viscous { c: f64 }
/// impl UserTerm for Viscous {
///     fn eval(&self, ctx: &EvalContext<'_>, joint: usize) -> f64 {
///         self.c * StateRef::split(ctx.x, ctx.reduction.len()).qd[joint]
///     }
///     fn uses_tracking_error(&self) -> bool { false }
/// }
/// let t = Term::custom("viscous", Viscous { c: 0.5 });
/// let x = [0.1, 10.0, 2.0, 200.0]; // one joint: q, θm, q̇, θ̇m
/// assert_eq!(t.eval(&EvalContext::new(0.0, &x, None, &[0.01]), 0), 1.0);
/// ```
pub trait UserTerm: Send + Sync + std::fmt::Debug + 'static {
    /// The term's value for joint `joint` (0-based, `< n`). Must not allocate.
    fn eval(&self, ctx: &EvalContext<'_>, joint: usize) -> f64;

    /// True if `eval` reads the tracking error ([`EvalContext::x_hat`] or the error norms):
    /// the runner then samples the reference at the integrator's stage times; otherwise those
    /// fields hold `x` (`x_des = 0`). Default `true` (always correct); return `false` for a
    /// term of `t` and `x` only to skip that work.
    fn uses_tracking_error(&self) -> bool {
        true
    }
}

/// A [`Term::Custom`]: the kind's name and table as written (what serializes back, so sweeps
/// and the summary's scenario echo keep it) and, once built, the [`UserTerm`] that is
/// evaluated. A term read from a file is not built until the program that registered its
/// kind builds it (`fjm_sim::Registry`); [`Term::check`] refuses an unbuilt term.
#[derive(Clone)]
pub struct CustomTerm {
    kind: String,
    table: toml::Table,
    term: Option<Arc<dyn UserTerm>>,
}

impl CustomTerm {
    /// A term as read: its kind and the other keys of its table, not built.
    pub fn new(kind: impl Into<String>, table: toml::Table) -> Self {
        Self { kind: kind.into(), table, term: None }
    }

    /// The kind name.
    pub fn kind(&self) -> &str {
        &self.kind
    }

    /// The table without `kind`, as written.
    pub fn table(&self) -> &toml::Table {
        &self.table
    }

    /// The table with `kind` (what a scenario file says).
    pub fn to_table(&self) -> toml::Table {
        let mut t = toml::Table::new();
        t.insert("kind".into(), toml::Value::String(self.kind.clone()));
        t.extend(self.table.iter().map(|(k, v)| (k.clone(), v.clone())));
        t
    }

    /// The built term, if any.
    pub fn term(&self) -> Option<&Arc<dyn UserTerm>> {
        self.term.as_ref()
    }

    /// Sets the built term (what a registry does with the term it read from `table`).
    pub fn set_term(&mut self, term: Arc<dyn UserTerm>) {
        self.term = Some(term);
    }

    /// The value for joint `joint`.
    ///
    /// # Panics
    /// If the term is not built ([`Term::check`] refuses it first).
    #[inline]
    fn eval(&self, ctx: &EvalContext<'_>, joint: usize) -> f64 {
        match &self.term {
            Some(t) => t.eval(ctx, joint),
            None => panic!("{}", self.unbuilt()),
        }
    }

    fn unbuilt(&self) -> String {
        format!(
            "disturbance term kind `{}` is not built: it is neither built in nor built by a registry that knows it (fjm_sim::Registry::with_term)",
            self.kind
        )
    }
}

impl std::fmt::Debug for CustomTerm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CustomTerm").field("kind", &self.kind).field("table", &self.table).field("term", &self.term).finish()
    }
}

/// Equal kind and table (the built term is what the table describes).
impl PartialEq for CustomTerm {
    fn eq(&self, other: &Self) -> bool {
        self.kind == other.kind && self.table == other.table
    }
}

impl Serialize for Term {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Term::Custom(c) => c.to_table().serialize(s),
            builtin => Term::serialize(builtin, s),
        }
    }
}

impl<'de> Deserialize<'de> for Term {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::{Error, Unexpected};
        let mut table = toml::Table::deserialize(d)?;
        let kind = match table.get("kind") {
            None => return Err(D::Error::missing_field("kind")),
            Some(toml::Value::String(k)) => k.clone(),
            Some(other) => return Err(D::Error::invalid_type(Unexpected::Other(other.type_str()), &"a disturbance term kind name")),
        };
        if Term::BUILTIN_KINDS.contains(&kind.as_str()) {
            return Term::deserialize(fjm_toml::ValueDeserializer::<D::Error>::new(&toml::Value::Table(table)));
        }
        table.remove("kind");
        Ok(Term::Custom(Box::new(CustomTerm::new(kind, table))))
    }
}

/// What a [`Term`] may depend on, for one evaluation of the right-hand side.
#[derive(Clone, Copy, Debug)]
pub struct EvalContext<'a> {
    /// Time \[s\].
    pub t: f64,
    /// The state `x = [q, θm, q̇, θ̇m]` (4n; [`StateRef::split`] names the blocks).
    pub x: &'a [f64],
    /// The tracking error `x̂ = x − x_des` (4n), when the runner supplies it (a term that
    /// [uses the tracking error](Term::uses_tracking_error)); else `x`.
    pub x_hat: &'a [f64],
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
    pub fn new(t: f64, x: &'a [f64], x_hat: Option<&'a [f64]>, reduction: &'a [f64]) -> Self {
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
            x,
            x_hat: e,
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
    /// The `kind` names of the built-in terms (every other name is a [`Term::Custom`]).
    pub const BUILTIN_KINDS: [&'static str; 10] = [
        "zero",
        "constant",
        "step",
        "sine",
        "sign_of_link_angle",
        "error_norm",
        "sign_of_deflection",
        "paper_error_norm",
        "state_norm",
        "sum",
    ];

    /// A built [`Term::Custom`] of kind `kind` from code (its table is empty: it serializes
    /// as `{ kind = "…" }`; a term read from a file keeps its table).
    pub fn custom(kind: impl Into<String>, term: impl UserTerm) -> Self {
        let mut c = CustomTerm::new(kind, toml::Table::new());
        c.set_term(Arc::new(term));
        Term::Custom(Box::new(c))
    }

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
    /// sum, or a custom term that says so), so a runner must sample the reference at the
    /// integrator's stage times.
    pub fn uses_tracking_error(&self) -> bool {
        match self {
            Term::ErrorNorm { .. } | Term::PaperErrorNorm { .. } => true,
            Term::Sum { terms } => terms.iter().any(Term::uses_tracking_error),
            Term::Custom(c) => c.term.as_ref().is_some_and(|t| t.uses_tracking_error()),
            _ => false,
        }
    }

    /// The term's value for joint `joint`. Does not allocate (a custom term: if its `eval`
    /// does not).
    ///
    /// # Panics
    /// On a [`Term::Custom`] that is not built ([`Term::check`] refuses it first).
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
            Term::Custom(c) => c.eval(ctx, joint),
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

    /// The kind of the first [`Term::Custom`] in this term that is not built, if any.
    pub fn unbuilt_kind(&self) -> Option<&str> {
        match self {
            Term::Custom(c) if c.term.is_none() => Some(&c.kind),
            Term::Sum { terms } => terms.iter().find_map(Term::unbuilt_kind),
            _ => None,
        }
    }

    /// Checks that every number is finite (`t1` may be +∞), `t0 ≤ t1` and every custom term is
    /// built (its own values are its kind's to check, when it is read).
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
            Term::Custom(c) => match c.term {
                Some(_) => Ok(()),
                None => Err(c.unbuilt()),
            },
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

    /// The kind of the first custom term that is not built, if any ([`Term::unbuilt_kind`]).
    pub fn unbuilt_kind(&self) -> Option<&str> {
        Channel::ALL.iter().flat_map(|c| self.channel(*c)).find_map(Term::unbuilt_kind)
    }

    /// Every term, mutably, with its channel and joint (to build custom terms in place).
    pub fn terms_mut(&mut self) -> impl Iterator<Item = (Channel, usize, &mut Term)> + '_ {
        let Disturbances { link_uncertainty, link_disturbance, motor_disturbance, actuator_fault, .. } = self;
        [
            (Channel::LinkUncertainty, link_uncertainty),
            (Channel::LinkDisturbance, link_disturbance),
            (Channel::MotorDisturbance, motor_disturbance),
            (Channel::ActuatorFault, actuator_fault),
        ]
        .into_iter()
        .flat_map(|(c, ch)| ch.iter_mut().enumerate().map(move |(i, t)| (c, i, t)))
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

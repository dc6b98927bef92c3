//! [`Term`]: one scalar disturbance term (built-in kinds, sums, a program's own kind), its
//! strict serde form, and [`EvalContext`], what a term may read when it is evaluated.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::custom::{CustomTerm, UserTerm};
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

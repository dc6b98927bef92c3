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
//!
//! This file holds the channels and [`Disturbances`]; `term.rs` the [`Term`]s and their
//! [`EvalContext`], `custom.rs` a program's own kinds ([`UserTerm`], [`CustomTerm`]).

mod custom;
mod term;

use serde::{Deserialize, Serialize};

use crate::error::PlantError;
pub use custom::{CustomTerm, UserTerm};
pub use term::{EvalContext, Term};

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

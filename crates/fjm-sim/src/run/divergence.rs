//! What stopped a run early: [`Divergence`] (a non-finite state, input or internal state, or a
//! collision check that could not place the robot).

use serde::Serialize;

/// What stopped a run early.
#[derive(Clone, Debug, PartialEq, Serialize, thiserror::Error)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum Divergence {
    /// The plant state became NaN or infinite inside an RK4 step.
    #[error("diverged: state `{name}` (component {index}) became non-finite at t = {}", round_time(*.t))]
    State {
        /// End of the RK4 step that produced it \[s\].
        t: f64,
        /// Index into `x = [q, θm, q̇, θ̇m]`.
        index: usize,
        /// Its column name (`q_elbow`, …).
        name: String,
    },
    /// The controller returned a non-finite input.
    #[error("diverged: control input `{name}` (component {index}) is non-finite at t = {}", round_time(*.t))]
    Input {
        /// Sample time \[s\].
        t: f64,
        /// Joint index.
        index: usize,
        /// Column name (`u_elbow`).
        name: String,
    },
    /// A controller internal state became non-finite.
    #[error("diverged: controller state `{name}` (component {index}) became non-finite at t = {}", round_time(*.t))]
    Internal {
        /// Time of the update \[s\].
        t: f64,
        /// Index into z.
        index: usize,
        /// Its name.
        name: String,
    },
    /// A collision check could not place the robot (a shape beyond
    /// [`fjm_collision::MAX_REACH`] from the origin: the state ran away while still finite).
    #[error("diverged: {reason} (collision check at t = {})", round_time(*.t))]
    Collision {
        /// Sample time \[s\].
        t: f64,
        /// The check's message.
        reason: String,
    },
}

impl Divergence {
    /// The divergence a collision check at time `t` reveals when it cannot check the state:
    /// a non-finite joint position is [`Divergence::State`] (`state_names` are the columns of
    /// `x`, whose first entries are the joint positions); any other reason (a shape thrown
    /// beyond [`fjm_collision::MAX_REACH`]) is [`Divergence::Collision`] with the check's
    /// message.
    pub fn from_check(t: f64, e: fjm_collision::CheckError, state_names: &[String]) -> Self {
        match e {
            fjm_collision::CheckError::NonFinite { index, .. } if index < state_names.len() => {
                Divergence::State { t, index, name: state_names[index].clone() }
            }
            other => Divergence::Collision { t, reason: other.to_string() },
        }
    }
}

/// A time rounded to 1 ns for messages (`0.1021`, not `0.10210000000000001`).
fn round_time(t: f64) -> f64 {
    (t * 1e9).round() / 1e9
}

impl Divergence {
    /// When it happened \[s\].
    pub fn time(&self) -> f64 {
        match self {
            Divergence::State { t, .. }
            | Divergence::Input { t, .. }
            | Divergence::Internal { t, .. }
            | Divergence::Collision { t, .. } => *t,
        }
    }
}

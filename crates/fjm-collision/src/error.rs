//! Why a collision model cannot be built, and why a check cannot be made.

use std::path::PathBuf;

/// Why a collision model cannot be built.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CollisionError {
    /// A disabled pair names a link the robot does not have.
    #[error("disabled pair [`{a}`, `{b}`]: link `{unknown}` does not exist")]
    UnknownLink {
        /// First link of the pair.
        a: String,
        /// Second link of the pair.
        b: String,
        /// The one that does not exist.
        unknown: String,
    },
    /// An SRDF file that cannot be read.
    #[error("cannot read `{}`: {message}", path.display())]
    SrdfRead {
        /// The file.
        path: PathBuf,
        /// The OS error.
        message: String,
    },
    /// An SRDF that is not well-formed XML, or a `<disable_collisions>` without `link1`/`link2`.
    #[error("{}SRDF: {message}", path.as_ref().map_or(String::new(), |p| format!("`{}`: ", p.display())))]
    Srdf {
        /// The file, when it was read from one.
        path: Option<PathBuf>,
        /// What is wrong, with the line.
        message: String,
    },
    /// An obstacle with a non-positive or non-finite size, or a zero plane normal.
    #[error("obstacle `{name}`: {reason}")]
    BadObstacle {
        /// The obstacle.
        name: String,
        /// What is wrong, with the value.
        reason: String,
    },
}

/// Why [`crate::CollisionModel::check`] cannot check a configuration.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CheckError {
    /// An entry of the configuration is NaN or infinite (e.g. the state of a simulation that
    /// diverged).
    #[error("collision check at a non-finite configuration: q[{index}] = {value}")]
    NonFinite {
        /// The joint (index into `q`).
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A shape lies farther from the world origin than [`crate::MAX_REACH`] (a finite but
    /// diverged state, e.g. a prismatic joint at 1e200 m: the distance queries would overflow).
    #[error("collision check: link `{link}` is {distance:e} m from the world origin, beyond {max:e} m")]
    OutOfReach {
        /// The link of the shape.
        link: String,
        /// Its shape's distance from the origin (m; may be +∞ or NaN).
        distance: f64,
        /// [`crate::MAX_REACH`].
        max: f64,
    },
    /// The configuration does not have one entry per joint.
    #[error("collision check at a configuration of {got} entries; the model has {nv} joints")]
    Length {
        /// Entries given.
        got: usize,
        /// The model's number of joints.
        nv: usize,
    },
    /// The workspace was built for another model.
    #[error(
        "workspace built for {bodies} bodies, {shapes} shapes and {pairs} pairs; the model has {model_bodies}, {model_shapes} and {model_pairs}"
    )]
    Workspace {
        /// Bodies of the workspace's model.
        bodies: usize,
        /// Shapes of the workspace's model.
        shapes: usize,
        /// Pairs of the workspace's model.
        pairs: usize,
        /// Bodies of this model.
        model_bodies: usize,
        /// Shapes of this model.
        model_shapes: usize,
        /// Pairs of this model.
        model_pairs: usize,
    },
}

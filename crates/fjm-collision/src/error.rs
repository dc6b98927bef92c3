//! Why a collision model cannot be built.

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

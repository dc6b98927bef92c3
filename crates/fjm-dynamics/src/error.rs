//! Errors raised while building a [`crate::Model`].

/// Why a kinematic tree cannot become a model. Every variant names the culprit.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// The description has no links.
    #[error("the robot has no links")]
    Empty,
    /// Two links share a name.
    #[error("duplicate link name `{link}`")]
    DuplicateLink {
        /// The repeated name.
        link: String,
    },
    /// Two joints share a name.
    #[error("duplicate joint name `{joint}`")]
    DuplicateJoint {
        /// The repeated name.
        joint: String,
    },
    /// A joint names a link that does not exist.
    #[error("joint `{joint}` refers to unknown link `{link}`")]
    UnknownLink {
        /// The joint.
        joint: String,
        /// The missing link.
        link: String,
    },
    /// A link is the child of two joints.
    #[error("link `{link}` has two parent joints, `{}` and `{}`", joints[0], joints[1])]
    TwoParents {
        /// The link.
        link: String,
        /// Both parent joints.
        joints: [String; 2],
    },
    /// More than one link has no parent.
    #[error("the tree has several roots: {}", links.join(", "))]
    SeveralRoots {
        /// The parentless links.
        links: Vec<String>,
    },
    /// The joints form a cycle.
    #[error("the joints form a cycle through link `{link}`")]
    Cycle {
        /// A link on (or behind) the cycle.
        link: String,
    },
    /// A movable joint has a zero-length axis.
    #[error("joint `{joint}` has a zero-length axis")]
    ZeroAxis {
        /// The joint.
        joint: String,
    },
    /// A value is NaN or infinite.
    #[error("non-finite value in {what}")]
    NonFinite {
        /// Where.
        what: String,
    },
    /// A link has a negative mass.
    #[error("link `{link}` has negative mass {mass}")]
    NegativeMass {
        /// The link.
        link: String,
        /// The mass found.
        mass: f64,
    },
    /// A link inertia is not physically valid.
    #[error("link `{link}`: {reason}")]
    BadInertia {
        /// The link.
        link: String,
        /// What is wrong, with the values.
        reason: String,
    },
    /// A movable joint moves nothing with mass or inertia: the mass matrix would be singular.
    #[error("joint `{joint}` moves a subtree with no mass and no inertia about its axis (the mass matrix would be singular)")]
    MasslessSubtree {
        /// The joint.
        joint: String,
    },
    /// A mimic relation the builder cannot accept (unknown or fixed joint, a joint that mimics
    /// itself or is given two leaders, a cycle of mimics).
    #[error("mimic joint `{joint}`: {reason}")]
    BadMimic {
        /// The follower joint.
        joint: String,
        /// What is wrong.
        reason: String,
    },
}

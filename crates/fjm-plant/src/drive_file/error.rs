//! [`DriveError`] and [`Scope`]: what is wrong in a drive file, in which table, where.

use std::fmt;
use std::path::PathBuf;

use fjm_toml::Location;

use crate::drives::{DriveKind, InputKind};

/// Where a value came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Scope {
    /// The top level of the file.
    File,
    /// The `[defaults]` table.
    Defaults,
    /// A `[joints.NAME]` table, or the resolved drive of that joint.
    Joint(String),
    /// A URDF drive hint for that joint.
    UrdfHint(String),
    /// A `[groups.NAME]` table.
    Group(String),
}

impl Scope {
    /// The joint this scope names, if any.
    pub fn joint(&self) -> Option<&str> {
        match self {
            Scope::Joint(j) | Scope::UrdfHint(j) => Some(j),
            Scope::File | Scope::Defaults | Scope::Group(_) => None,
        }
    }

    /// The table as written in the file (`[defaults]`, `[groups.G]`, `[joints.J]`).
    pub fn table(&self) -> String {
        match self {
            Scope::File => "the drive file".into(),
            Scope::Defaults => "[defaults]".into(),
            Scope::Joint(j) => format!("[joints.{j}]"),
            Scope::UrdfHint(j) => format!("the URDF ({j})"),
            Scope::Group(g) => format!("[groups.{g}]"),
        }
    }
}

impl fmt::Display for Scope {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Scope::File => f.write_str("drive file"),
            Scope::Defaults => f.write_str("[defaults]"),
            Scope::Joint(j) => write!(f, "joint `{j}`"),
            Scope::UrdfHint(j) => write!(f, "joint `{j}` (URDF hint)"),
            Scope::Group(g) => write!(f, "[groups.{g}]"),
        }
    }
}

fn at(loc: &Option<Location>) -> String {
    loc.map(|l| format!(" ({l})")).unwrap_or_default()
}

fn did_you_mean(s: &Option<String>) -> String {
    s.as_ref().map(|s| format!(", did you mean `{s}`?")).unwrap_or_default()
}

fn input_str(i: &Option<InputKind>) -> String {
    i.map_or_else(|| "(not given)".to_string(), |i| format!("\"{i}\""))
}

/// A drive file that cannot be used. Every variant names where (table or joint), the key and
/// the value found, and the line and column when the value is in the file.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DriveError {
    /// The file could not be read.
    #[error("cannot read drive file `{}`: {message}", path.display())]
    Io {
        /// Path given.
        path: PathBuf,
        /// The OS error.
        message: String,
    },
    /// Not valid TOML.
    #[error("TOML syntax error at line {line}, column {column}: {message}")]
    Syntax {
        /// Line, from 1.
        line: usize,
        /// Column, from 1.
        column: usize,
        /// What the TOML parser said.
        message: String,
    },
    /// A key the format does not know.
    #[error("{scope}: unknown key `{key}`{}{}", did_you_mean(.suggestion), at(.location))]
    UnknownKey {
        /// Table.
        scope: Scope,
        /// The key found.
        key: String,
        /// The closest known key, if close.
        suggestion: Option<String>,
        /// Where.
        location: Option<Location>,
    },
    /// A value of the wrong TOML type.
    #[error("{scope}: `{key}` must be {expected}, got {found}{}", at(.location))]
    WrongType {
        /// Table.
        scope: Scope,
        /// Key.
        key: String,
        /// Expected type.
        expected: &'static str,
        /// The TOML type (and value, for scalars) found.
        found: String,
        /// Where.
        location: Option<Location>,
    },
    /// A string key (`kind`, `input`) with a value outside its set.
    #[error("{scope}: `{key}` must be {expected}, got \"{value}\"{}", at(.location))]
    BadChoice {
        /// Table.
        scope: Scope,
        /// Key.
        key: String,
        /// Value found.
        value: String,
        /// The allowed values.
        expected: &'static str,
        /// Where.
        location: Option<Location>,
    },
    /// A `[joints.NAME]` table for a name that is not a movable joint of the robot.
    #[error("unknown joint `{joint}` in [joints]{}{}; the movable joints are: {}", did_you_mean(.suggestion), at(.location), .known.join(", "))]
    UnknownJoint {
        /// The name found.
        joint: String,
        /// The closest movable joint name, if close.
        suggestion: Option<String>,
        /// The movable joints of the robot.
        known: Vec<String>,
        /// Where.
        location: Option<Location>,
    },
    /// A `[joints.NAME]` table, or a group naming exactly, a mimic joint that follows a
    /// leader: it has no drive of its own (the leader's drive moves both).
    #[error("{table}: joint `{joint}` mimics `{leader}` and has no drive of its own (the drive of `{leader}` moves both){}; remove it, or load the robot with mimic joints independent (`[robot] mimic = \"independent\"`, `--mimic independent`)", at(.location))]
    MimicJoint {
        /// `[joints.NAME]` or `[groups.G]`.
        table: String,
        /// The follower.
        joint: String,
        /// Its (root) leader.
        leader: String,
        /// Where.
        location: Option<Location>,
    },
    /// A quantity that must be positive (inertia, stiffness, gear ratio, resistance, gain,
    /// torque constant, input limit).
    #[error("{scope}: {key} must be > 0, got {value}{}", at(.location))]
    NonPositive {
        /// Table, joint or hint.
        scope: Scope,
        /// Key.
        key: String,
        /// Value found.
        value: f64,
        /// Where.
        location: Option<Location>,
    },
    /// A damping or back-EMF constant below zero.
    #[error("{scope}: {key} must be ≥ 0, got {value}{}", at(.location))]
    Negative {
        /// Table.
        scope: Scope,
        /// Key.
        key: String,
        /// Value found.
        value: f64,
        /// Where.
        location: Option<Location>,
    },
    /// An efficiency outside (0, 1].
    #[error("{scope}: {key} must be in (0, 1], got {value}{}", at(.location))]
    EfficiencyOutOfRange {
        /// Table.
        scope: Scope,
        /// Key.
        key: String,
        /// Value found.
        value: f64,
        /// Where.
        location: Option<Location>,
    },
    /// A value outside the physically meaningful range of its quantity.
    #[error("{scope}: {key} must be in [{min:e}, {max:e}] (a physical drive), got {value:e}{}", at(.location))]
    OutOfRange {
        /// Table, joint or hint.
        scope: Scope,
        /// Key.
        key: String,
        /// Value found.
        value: f64,
        /// Smallest allowed.
        min: f64,
        /// Largest allowed.
        max: f64,
        /// Where.
        location: Option<Location>,
    },
    /// `inf` or `nan`.
    #[error("{scope}: {key} must be finite, got {value}{}", at(.location))]
    NotFinite {
        /// Table, joint or hint.
        scope: Scope,
        /// Key.
        key: String,
        /// Value found.
        value: f64,
        /// Where.
        location: Option<Location>,
    },
    /// A movable joint whose drive lacks required keys (after `[defaults]` and hints).
    #[error("joint `{joint}`: incomplete drive (kind = \"{kind}\", input = {}): missing {}", input_str(.input), .missing.join(", "))]
    Incomplete {
        /// Joint.
        joint: String,
        /// Resolved kind.
        kind: DriveKind,
        /// Resolved input (`None`: a lumped drive without `input`).
        input: Option<InputKind>,
        /// The missing keys (alternatives are described in one entry).
        missing: Vec<String>,
    },
    /// A key in a joint table that does not belong to that joint's kind and input.
    #[error("{scope}: key `{key}` does not belong to kind = \"{kind}\", input = \"{input}\"{}", at(.location))]
    NotForKind {
        /// Table.
        scope: Scope,
        /// Key.
        key: String,
        /// Resolved kind of the joint.
        kind: DriveKind,
        /// Resolved input of the joint.
        input: InputKind,
        /// Where.
        location: Option<Location>,
    },
    /// A key in `[defaults]` that belongs to the kind/input of no joint.
    #[error("[defaults]: key `{key}` applies to no joint (the joints are {used}){}", at(.location))]
    UnusedDefault {
        /// Key.
        key: String,
        /// The kind/input combinations in use, e.g. `kind = "motor", input = "torque"`.
        used: String,
        /// Where.
        location: Option<Location>,
    },
    /// A `[groups.G]` pattern that matches no movable joint.
    #[error("[groups.{group}]: pattern `{pattern}` matches no movable joint{}{}; the movable joints are: {}", did_you_mean(.suggestion), at(.location), .known.join(", "))]
    GroupPattern {
        /// The group.
        group: String,
        /// The pattern as written.
        pattern: String,
        /// The closest movable joint name, if close.
        suggestion: Option<String>,
        /// The movable joints of the robot.
        known: Vec<String>,
        /// Where.
        location: Option<Location>,
    },
    /// A `[groups.G]` table without a usable `joints` list.
    #[error("[groups.{group}]: `joints` {reason}{}", at(.location))]
    GroupJoints {
        /// The group.
        group: String,
        /// What is wrong.
        reason: String,
        /// Where.
        location: Option<Location>,
    },
    /// A key in `[groups.G]` that belongs to the kind/input of none of the group's joints.
    #[error("[groups.{group}]: key `{key}` applies to none of its joints ({joints}){}", at(.location))]
    UnusedGroupKey {
        /// The group.
        group: String,
        /// Key.
        key: String,
        /// The group's joints with their kind and input.
        joints: String,
        /// Where.
        location: Option<Location>,
    },
    /// `input_gain` / `back_emf_damping` together with electrics in one table.
    #[error("{scope}: give either `{gain_key}` or the electrics, not both (found `{electrics_key}` too){}", at(.location))]
    GainAndElectrics {
        /// Table.
        scope: Scope,
        /// The gain key found (`input_gain` or `back_emf_damping`).
        gain_key: String,
        /// The electrics key found.
        electrics_key: String,
        /// Where (the electrics key).
        location: Option<Location>,
    },
}

//! The drive side file (`ROBOT.drives.toml`, `docs/drive-file.md`), read strictly.
//!
//! The TOML document is walked as a spanned table (not through serde), so that every error
//! names the table (`[defaults]` or the joint), the key, the value and the line and column.
//!
//! Resolution per movable joint, highest precedence first: `[joints.NAME]`, the
//! `[groups.G]` whose `joints` patterns match it (the later in the file first), `[defaults]`,
//! the URDF hints ([`DriveHint`]: rotor inertia and gear ratio for motor drives only; the
//! `<limit effort>` for `input_limit`, converted through the drive). `kind` defaults to
//! `"motor"`, `input` to `"torque"` for a motor drive; a lumped drive must say its `input`.
//!
//! Strictness rules beyond the key table of `docs/drive-file.md`:
//! - A key in `[joints.NAME]` must belong to that joint's kind and input.
//! - A key in `[defaults]` applies to the joints whose kind and input it belongs to; a
//!   default that applies to no joint at all is an error ([`DriveError::UnusedDefault`]).
//! - Lumped voltage drives take either `input_gain` (+ optional `back_emf_damping`, default 0)
//!   or the electrics (`gear_ratio` = K_g, `torque_constant`, `back_emf_constant`,
//!   `resistance`, efficiencies default 1). Both in the same table is an error; a joint table
//!   that chooses one overrides the other from `[defaults]`.
//! - Integers are accepted where a number is expected (`gear_ratio = 100`).
//! - URDF hints for joints that are not movable are ignored; a hint that is used must be
//!   positive and finite.
//! - A group's keys apply to its joints whose kind and input they belong to (like
//!   `[defaults]`); a key that belongs to none of them is an error
//!   ([`DriveError::UnusedGroupKey`]), and so is a pattern that matches no movable joint
//!   ([`DriveError::GroupPattern`]).
//! - `input_limit = "none"` (in any table) means no limit, and stops the URDF effort from
//!   supplying one.

use std::collections::{BTreeMap, HashMap};
use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

use toml::de::{DeTable, DeValue};
use toml::Spanned;

use crate::drives::{Drive, DriveKind, Electrics, InputKind};

/// Drive data found in the robot description (Drake `<drake:rotor_inertia>`,
/// `<drake:gear_ratio>`, ROS `<mechanicalReduction>`), used as defaults for motor drives.
/// The side file wins.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DriveHint {
    /// Joint name.
    pub joint: String,
    /// Rotor inertia `J` \[kg·m²\], motor side.
    pub rotor_inertia: Option<f64>,
    /// Gear ratio `N` (motor turns per link turn).
    pub gear_ratio: Option<f64>,
    /// The URDF `<limit effort>`: the largest link-side torque (N·m; N for a prismatic
    /// joint). `None` or 0: no limit. Turned into the default `input_limit`
    /// ([`LimitSource::UrdfEffort`]).
    pub effort: Option<f64>,
}

/// Where a joint's `input_limit` came from ([`DriveFileReport::limit_sources`]).
#[derive(Clone, Debug, PartialEq)]
pub enum LimitSource {
    /// No limit anywhere (no key, no URDF effort).
    Unlimited,
    /// `input_limit = value` in that table.
    File(Scope),
    /// `input_limit = "none"` in that table: no limit, whatever the URDF says.
    Disabled(Scope),
    /// The URDF `<limit effort>` through the drive: `effort · r / k_u`, i.e. `effort / N` for
    /// a motor with torque input (an ideal, lossless gearbox), `effort / (N ηg ηm Km / Rm)`
    /// for voltage input (the voltage giving that torque at stall), `effort` for a lumped
    /// torque drive, `effort / K1` for a lumped voltage drive.
    UrdfEffort {
        /// The link-side effort of the URDF.
        effort: f64,
    },
}

impl fmt::Display for LimitSource {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LimitSource::Unlimited => f.write_str("none"),
            LimitSource::File(s) => write!(f, "{}", s.table()),
            LimitSource::Disabled(s) => write!(f, "off in {}", s.table()),
            LimitSource::UrdfEffort { effort } => write!(f, "URDF effort {effort}"),
        }
    }
}

/// What [`parse_drive_file_report`] returns: the drives and what the file reader noticed.
#[derive(Clone, Debug, PartialEq)]
pub struct DriveFileReport {
    /// One per movable joint, in the order of `q`.
    pub drives: Vec<Drive>,
    /// Where each joint's `input_limit` came from, in the same order.
    pub limit_sources: Vec<LimitSource>,
    /// Things that load but deserve a look (a URDF gear ratio of exactly 1 used as the
    /// motor drive's `N`: a placeholder, most likely), one line each, naming the joint.
    pub warnings: Vec<String>,
}

/// Line and column (both 1-based; the column counts characters) in the drive file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Location {
    /// Line, from 1.
    pub line: usize,
    /// Column, from 1.
    pub column: usize,
}

impl Location {
    /// The location of byte `offset` in `text`.
    pub fn from_offset(text: &str, offset: usize) -> Self {
        let offset = offset.min(text.len());
        let before = &text[..floor_char_boundary(text, offset)];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |p| p + 1);
        Self { line, column: before[line_start..].chars().count() + 1 }
    }
}

fn floor_char_boundary(s: &str, mut i: usize) -> usize {
    while i > 0 && !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}, column {}", self.line, self.column)
    }
}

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

// ---- the key table of docs/drive-file.md

#[derive(Clone, Copy, PartialEq, Eq)]
enum Check {
    Choice,
    Positive,
    NonNegative,
    Efficiency,
}

/// (key, check, motor/torque, motor/voltage, lumped/torque, lumped/voltage)
const KEYS: &[(&str, Check, [bool; 4])] = &[
    ("kind", Check::Choice, [true; 4]),
    ("input", Check::Choice, [true; 4]),
    ("rotor_inertia", Check::Positive, [true, true, false, false]),
    ("gear_ratio", Check::Positive, [true, true, false, true]),
    ("stiffness", Check::Positive, [true; 4]),
    ("motor_damping", Check::NonNegative, [true, true, false, false]),
    ("link_damping", Check::NonNegative, [true; 4]),
    ("input_limit", Check::Positive, [true; 4]),
    ("torque_constant", Check::Positive, [false, true, false, true]),
    ("back_emf_constant", Check::NonNegative, [false, true, false, true]),
    ("resistance", Check::Positive, [false, true, false, true]),
    ("motor_efficiency", Check::Efficiency, [false, true, false, true]),
    ("gear_efficiency", Check::Efficiency, [false, true, false, true]),
    ("inertia", Check::Positive, [false, false, true, true]),
    ("damping", Check::NonNegative, [false, false, true, true]),
    ("input_gain", Check::Positive, [false, false, false, true]),
    ("back_emf_damping", Check::NonNegative, [false, false, false, true]),
];

const GAIN_KEYS: [&str; 2] = ["input_gain", "back_emf_damping"];
/// Electrics of a lumped voltage drive (`gear_ratio` is K_g there).
const ELECTRICS_KEYS: [&str; 6] =
    ["gear_ratio", "torque_constant", "back_emf_constant", "resistance", "motor_efficiency", "gear_efficiency"];

fn combo(kind: DriveKind, input: InputKind) -> usize {
    match (kind, input) {
        (DriveKind::Motor, InputKind::Torque) => 0,
        (DriveKind::Motor, InputKind::Voltage) => 1,
        (DriveKind::Lumped, InputKind::Torque) => 2,
        (DriveKind::Lumped, InputKind::Voltage) => 3,
    }
}

fn belongs(key: &str, kind: DriveKind, input: InputKind) -> bool {
    KEYS.iter().any(|(k, _, allowed)| *k == key && allowed[combo(kind, input)])
}

// ---- a table as read

#[derive(Clone, Copy, Debug)]
enum Raw {
    Num(f64),
    Kind(DriveKind),
    Input(InputKind),
    /// `input_limit = "none"`.
    NoLimit,
}

#[derive(Clone, Copy, Debug)]
struct Entry {
    raw: Raw,
    location: Option<Location>,
    /// Byte offset, to report errors in file order.
    offset: usize,
}

#[derive(Clone, Debug, Default)]
struct RawTable {
    entries: HashMap<&'static str, Entry>,
}

impl RawTable {
    fn num(&self, key: &str) -> Option<(f64, Option<Location>)> {
        match self.entries.get(key) {
            Some(Entry { raw: Raw::Num(v), location, .. }) => Some((*v, *location)),
            _ => None,
        }
    }
    fn kind(&self) -> Option<DriveKind> {
        match self.entries.get("kind") {
            Some(Entry { raw: Raw::Kind(k), .. }) => Some(*k),
            _ => None,
        }
    }
    fn input(&self) -> Option<InputKind> {
        match self.entries.get("input") {
            Some(Entry { raw: Raw::Input(i), .. }) => Some(*i),
            _ => None,
        }
    }
    fn has(&self, key: &str) -> bool {
        self.entries.contains_key(key)
    }
    /// Keys in file order.
    fn keys_in_order(&self) -> Vec<(&'static str, Entry)> {
        let mut v: Vec<_> = self.entries.iter().map(|(k, e)| (*k, *e)).collect();
        v.sort_by_key(|(_, e)| e.offset);
        v
    }
}

struct Reader<'a> {
    text: &'a str,
}

impl Reader<'_> {
    fn loc(&self, span: Range<usize>) -> Option<Location> {
        Some(Location::from_offset(self.text, span.start))
    }

    /// The drive keys of a table; `extra` is one more key that the caller reads (a group's
    /// `joints`), skipped here.
    fn read_table(&self, scope: &Scope, table: &DeTable<'_>, extra: Option<&str>) -> Result<RawTable, DriveError> {
        let mut items: Vec<(&Spanned<std::borrow::Cow<'_, str>>, &Spanned<DeValue<'_>>)> = table.iter().collect();
        items.sort_by_key(|(k, _)| k.span().start);
        let mut out = RawTable::default();
        for (key, value) in items {
            let name: &str = key.get_ref();
            if Some(name) == extra {
                continue;
            }
            let Some(&(kname, check, _)) = KEYS.iter().find(|(k, _, _)| *k == name) else {
                return Err(DriveError::UnknownKey {
                    scope: scope.clone(),
                    key: name.to_string(),
                    suggestion: closest(name, KEYS.iter().map(|(k, _, _)| *k).chain(extra)),
                    location: self.loc(key.span()),
                });
            };
            let location = self.loc(value.span());
            let raw = match check {
                _ if kname == "input_limit" && value.get_ref().as_str().is_some() => {
                    if value.get_ref().as_str() != Some("none") {
                        return Err(wrong_type(scope, kname, "a number or \"none\"", value.get_ref(), location));
                    }
                    Raw::NoLimit
                }
                Check::Choice => {
                    let Some(s) = value.get_ref().as_str() else {
                        return Err(wrong_type(scope, kname, "a string", value.get_ref(), location));
                    };
                    if kname == "kind" {
                        match s {
                            "motor" => Raw::Kind(DriveKind::Motor),
                            "lumped" => Raw::Kind(DriveKind::Lumped),
                            _ => {
                                return Err(DriveError::BadChoice {
                                    scope: scope.clone(),
                                    key: kname.into(),
                                    value: s.into(),
                                    expected: "\"motor\" or \"lumped\"",
                                    location,
                                })
                            }
                        }
                    } else {
                        match s {
                            "torque" => Raw::Input(InputKind::Torque),
                            "voltage" => Raw::Input(InputKind::Voltage),
                            _ => {
                                return Err(DriveError::BadChoice {
                                    scope: scope.clone(),
                                    key: kname.into(),
                                    value: s.into(),
                                    expected: "\"torque\" or \"voltage\"",
                                    location,
                                })
                            }
                        }
                    }
                }
                _ => {
                    let v = number(value.get_ref()).ok_or_else(|| wrong_type(scope, kname, "a number", value.get_ref(), location))?;
                    check_value(scope, kname, check, v, location)?;
                    Raw::Num(v)
                }
            };
            out.entries.insert(kname, Entry { raw, location, offset: key.span().start });
        }
        Ok(out)
    }
}

fn check_value(scope: &Scope, key: &str, check: Check, v: f64, location: Option<Location>) -> Result<(), DriveError> {
    let (scope, key) = (scope.clone(), key.to_string());
    if !v.is_finite() {
        return Err(DriveError::NotFinite { scope, key, value: v, location });
    }
    match check {
        Check::Positive if v <= 0.0 => Err(DriveError::NonPositive { scope, key, value: v, location }),
        Check::NonNegative if v < 0.0 => Err(DriveError::Negative { scope, key, value: v, location }),
        Check::Efficiency if !(v > 0.0 && v <= 1.0) => Err(DriveError::EfficiencyOutOfRange { scope, key, value: v, location }),
        _ => Ok(()),
    }
}

fn number(v: &DeValue<'_>) -> Option<f64> {
    match v {
        DeValue::Float(f) => f.as_str().replace('_', "").parse().ok(),
        DeValue::Integer(i) => i64::from_str_radix(&i.as_str().replace('_', ""), i.radix()).ok().map(|i| i as f64),
        _ => None,
    }
}

fn describe(v: &DeValue<'_>) -> String {
    match v {
        DeValue::String(s) => format!("string \"{s}\""),
        DeValue::Boolean(b) => format!("boolean {b}"),
        DeValue::Integer(i) => format!("integer {i}"),
        DeValue::Float(f) => format!("float {f}"),
        other => other.type_str().to_string(),
    }
}

fn wrong_type(scope: &Scope, key: &str, expected: &'static str, found: &DeValue<'_>, location: Option<Location>) -> DriveError {
    DriveError::WrongType { scope: scope.clone(), key: key.to_string(), expected, found: describe(found), location }
}

/// The candidate within edit distance ≤ max(1, len/3), if any.
fn closest<'a>(name: &str, candidates: impl Iterator<Item = &'a str>) -> Option<String> {
    let limit = (name.chars().count() / 3).max(1);
    candidates.map(|c| (levenshtein(name, c), c)).filter(|(d, _)| *d <= limit).min_by_key(|(d, _)| *d).map(|(_, c)| c.to_string())
}

fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            cur[j + 1] = (prev[j] + usize::from(ca != *cb)).min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// Parses a drive side file (`docs/drive-file.md`) for the movable joints `joint_names`
/// (in the order of `q`), with drive hints from the robot description. Returns one
/// [`Drive`] per joint, in that order.
///
/// # Errors
/// Every problem listed under "Errors" in `docs/drive-file.md`, as a [`DriveError`]; the
/// first one found (file order for table contents, `joint_names` order for missing keys).
pub fn parse_drive_file(toml_text: &str, joint_names: &[String], hints: &[DriveHint]) -> Result<Vec<Drive>, DriveError> {
    parse_drive_file_report(toml_text, joint_names, hints).map(|r| r.drives)
}

/// [`parse_drive_file`], also saying where each input limit came from and what deserves a
/// warning.
///
/// # Errors
/// As [`parse_drive_file`].
pub fn parse_drive_file_report(toml_text: &str, joint_names: &[String], hints: &[DriveHint]) -> Result<DriveFileReport, DriveError> {
    parse_drive_file_with_mimics(toml_text, joint_names, hints, &[])
}

/// A mimic joint that follows a leader and has no drive ([`parse_drive_file_with_mimics`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MimicFollower {
    /// The follower joint.
    pub joint: String,
    /// Its root leader (a name in `joint_names`).
    pub leader: String,
}

impl MimicFollower {
    /// The followers of a rigid model with mimic joints (empty without).
    pub fn of(model: &fjm_dynamics::Model<f64>) -> Vec<MimicFollower> {
        let Some(c) = model.coupling() else { return Vec::new() };
        (0..model.nb())
            .filter(|&i| c.is_follower(i))
            .map(|i| MimicFollower { joint: model.body_joint_names()[i].clone(), leader: model.joint_names()[c.dof_of_body(i)].clone() })
            .collect()
    }
}

/// [`parse_drive_file_report`] for a robot whose mimic joints follow a leader: a
/// `[joints.NAME]` table or a group entry naming a follower exactly is refused
/// ([`DriveError::MimicJoint`]); patterns match only the independent joints.
///
/// # Errors
/// As [`parse_drive_file`].
pub fn parse_drive_file_with_mimics(
    toml_text: &str,
    joint_names: &[String],
    hints: &[DriveHint],
    followers: &[MimicFollower],
) -> Result<DriveFileReport, DriveError> {
    let reader = Reader { text: toml_text };
    let doc = DeTable::parse(toml_text).map_err(|e| {
        let loc = Location::from_offset(toml_text, e.span().map_or(0, |s| s.start));
        DriveError::Syntax { line: loc.line, column: loc.column, message: e.message().trim().to_string() }
    })?;
    let doc = doc.get_ref();

    let mut defaults = RawTable::default();
    let mut groups: Vec<Group> = Vec::new();
    let mut joint_tables: BTreeMap<String, RawTable> = BTreeMap::new();
    let mut top: Vec<_> = doc.iter().collect();
    top.sort_by_key(|(k, _)| k.span().start);
    for (key, value) in top {
        let location = reader.loc(value.span());
        match key.get_ref().as_ref() {
            "defaults" => {
                let DeValue::Table(t) = value.get_ref() else {
                    return Err(wrong_type(&Scope::File, "defaults", "a table", value.get_ref(), location));
                };
                defaults = reader.read_table(&Scope::Defaults, t, None)?;
            }
            "joints" => {
                let DeValue::Table(t) = value.get_ref() else {
                    return Err(wrong_type(&Scope::File, "joints", "a table of joint tables", value.get_ref(), location));
                };
                let mut items: Vec<_> = t.iter().collect();
                items.sort_by_key(|(k, _)| k.span().start);
                for (jname, jvalue) in items {
                    let jname: &str = jname.get_ref();
                    let jloc = reader.loc(jvalue.span());
                    if let Some(f) = followers.iter().find(|f| f.joint == jname) {
                        return Err(DriveError::MimicJoint {
                            table: format!("[joints.{jname}]"),
                            joint: jname.to_string(),
                            leader: f.leader.clone(),
                            location: jloc,
                        });
                    }
                    if !joint_names.iter().any(|n| n == jname) {
                        return Err(DriveError::UnknownJoint {
                            joint: jname.to_string(),
                            suggestion: closest(jname, joint_names.iter().map(String::as_str)),
                            known: joint_names.to_vec(),
                            location: jloc,
                        });
                    }
                    let scope = Scope::Joint(jname.to_string());
                    let DeValue::Table(jt) = jvalue.get_ref() else {
                        return Err(wrong_type(&scope, jname, "a table", jvalue.get_ref(), jloc));
                    };
                    let raw = reader.read_table(&scope, jt, None)?;
                    joint_tables.insert(jname.to_string(), raw);
                }
            }
            "groups" => {
                let DeValue::Table(t) = value.get_ref() else {
                    return Err(wrong_type(&Scope::File, "groups", "a table of group tables", value.get_ref(), location));
                };
                let mut items: Vec<_> = t.iter().collect();
                items.sort_by_key(|(k, _)| k.span().start);
                for (gname, gvalue) in items {
                    groups.push(read_group(&reader, gname.get_ref(), gvalue, joint_names, followers)?);
                }
            }
            other => {
                return Err(DriveError::UnknownKey {
                    scope: Scope::File,
                    key: other.to_string(),
                    suggestion: closest(other, ["defaults", "groups", "joints"].into_iter()),
                    location: reader.loc(key.span()),
                })
            }
        }
    }
    check_gain_vs_electrics(&Scope::Defaults, &defaults, false)?;
    for g in &groups {
        check_gain_vs_electrics(&Scope::Group(g.name.clone()), &g.table, false)?;
    }

    let mut used_defaults: HashMap<&'static str, bool> = defaults.entries.keys().map(|k| (*k, false)).collect();
    let mut combos_in_use: Vec<(DriveKind, InputKind)> = Vec::new();
    let empty = RawTable::default();
    let mut drives = Vec::with_capacity(joint_names.len());
    let mut limit_sources = Vec::with_capacity(joint_names.len());
    let mut warnings = Vec::new();
    for (k, name) in joint_names.iter().enumerate() {
        let jt = joint_tables.get(name).unwrap_or(&empty);
        let hint = hints.iter().rev().find(|h| &h.joint == name);
        // Joint table, then the matching groups, the later in the file first, then [defaults].
        let mut layers = vec![Layer { scope: Scope::Joint(name.clone()), table: jt }];
        for g in groups.iter().rev().filter(|g| g.members[k]) {
            layers.push(Layer { scope: Scope::Group(g.name.clone()), table: &g.table });
        }
        layers.push(Layer { scope: Scope::Defaults, table: &defaults });
        let (drive, source, warning) = resolve_joint(name, &layers, hint, &mut used_defaults)?;
        let c = (drive.kind, drive.input);
        if !combos_in_use.contains(&c) {
            combos_in_use.push(c);
        }
        drives.push(drive);
        limit_sources.push(source);
        warnings.extend(warning);
    }
    for g in &groups {
        let members: Vec<usize> = (0..joint_names.len()).filter(|&k| g.members[k]).collect();
        let unused =
            g.table.keys_in_order().into_iter().find(|(key, _)| {
                *key != "kind" && *key != "input" && !members.iter().any(|&k| belongs(key, drives[k].kind, drives[k].input))
            });
        if let Some((key, e)) = unused {
            let joints = members
                .iter()
                .map(|&k| format!("`{}`: kind = \"{}\", input = \"{}\"", joint_names[k], drives[k].kind, drives[k].input))
                .collect::<Vec<_>>()
                .join("; ");
            return Err(DriveError::UnusedGroupKey { group: g.name.clone(), key: key.to_string(), joints, location: e.location });
        }
    }
    if !joint_names.is_empty() {
        let unused = defaults.keys_in_order().into_iter().find(|(k, _)| *k != "kind" && *k != "input" && !used_defaults[k]);
        if let Some((key, e)) = unused {
            let used = combos_in_use.iter().map(|(k, i)| format!("kind = \"{k}\", input = \"{i}\"")).collect::<Vec<_>>().join("; ");
            return Err(DriveError::UnusedDefault { key: key.to_string(), used, location: e.location });
        }
    }
    Ok(DriveFileReport { drives, limit_sources, warnings })
}

/// A `[groups.NAME]` table: which joints it covers and its drive keys.
struct Group {
    name: String,
    /// One per movable joint.
    members: Vec<bool>,
    table: RawTable,
}

/// One level of the lookup for a joint.
struct Layer<'a> {
    scope: Scope,
    table: &'a RawTable,
}

fn read_group(
    reader: &Reader<'_>,
    name: &str,
    value: &Spanned<DeValue<'_>>,
    joint_names: &[String],
    followers: &[MimicFollower],
) -> Result<Group, DriveError> {
    let scope = Scope::Group(name.to_string());
    let location = reader.loc(value.span());
    let DeValue::Table(t) = value.get_ref() else {
        return Err(wrong_type(&scope, name, "a table", value.get_ref(), location));
    };
    let bad = |reason: &str, location| DriveError::GroupJoints { group: name.to_string(), reason: reason.to_string(), location };
    let Some(list) = t.get("joints") else {
        return Err(bad("is missing: list the joint names or patterns (`*`, `?`) the group covers", location));
    };
    let list_loc = reader.loc(list.span());
    let DeValue::Array(items) = list.get_ref() else {
        return Err(bad(&format!("must be an array of strings, got {}", describe(list.get_ref())), list_loc));
    };
    if items.is_empty() {
        return Err(bad("must name at least one joint or pattern", list_loc));
    }
    let mut members = vec![false; joint_names.len()];
    for item in items {
        let item_loc = reader.loc(item.span());
        let Some(pattern) = item.get_ref().as_str() else {
            return Err(bad(&format!("must be an array of strings, got {}", describe(item.get_ref())), item_loc));
        };
        if let Some(f) = followers.iter().find(|f| f.joint == pattern) {
            return Err(DriveError::MimicJoint {
                table: format!("[groups.{name}]"),
                joint: f.joint.clone(),
                leader: f.leader.clone(),
                location: item_loc,
            });
        }
        let mut any = false;
        for (k, j) in joint_names.iter().enumerate() {
            if glob_match(pattern, j) {
                members[k] = true;
                any = true;
            }
        }
        if !any {
            return Err(DriveError::GroupPattern {
                group: name.to_string(),
                pattern: pattern.to_string(),
                suggestion: closest(pattern, joint_names.iter().map(String::as_str)),
                known: joint_names.to_vec(),
                location: item_loc,
            });
        }
    }
    let table = reader.read_table(&scope, t, Some("joints"))?;
    Ok(Group { name: name.to_string(), members, table })
}

/// Shell-style matching of a whole name: `*` any run of characters (also none), `?` one
/// character, everything else itself.
pub fn glob_match(pattern: &str, name: &str) -> bool {
    let p: Vec<char> = pattern.chars().collect();
    let n: Vec<char> = name.chars().collect();
    // Iterative matching with backtracking to the last `*`.
    let (mut i, mut j) = (0, 0);
    let mut star: Option<(usize, usize)> = None;
    while j < n.len() {
        if i < p.len() && (p[i] == '?' || p[i] == n[j]) {
            i += 1;
            j += 1;
        } else if i < p.len() && p[i] == '*' {
            star = Some((i, j));
            i += 1;
        } else if let Some((si, sj)) = star {
            i = si + 1;
            j = sj + 1;
            star = Some((si, sj + 1));
        } else {
            return false;
        }
    }
    p[i..].iter().all(|&c| c == '*')
}

/// Reads and parses a drive side file; see [`parse_drive_file`].
///
/// # Errors
/// [`DriveError::Io`] if the file cannot be read, else as [`parse_drive_file`].
pub fn load_drive_file(path: impl AsRef<Path>, joint_names: &[String], hints: &[DriveHint]) -> Result<Vec<Drive>, DriveError> {
    load_drive_file_report(path, joint_names, hints).map(|r| r.drives)
}

/// Reads and parses a drive side file; see [`parse_drive_file_report`].
///
/// # Errors
/// [`DriveError::Io`] if the file cannot be read, else as [`parse_drive_file`].
pub fn load_drive_file_report(path: impl AsRef<Path>, joint_names: &[String], hints: &[DriveHint]) -> Result<DriveFileReport, DriveError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|e| DriveError::Io { path: path.to_path_buf(), message: e.to_string() })?;
    parse_drive_file_report(&text, joint_names, hints)
}

/// [`load_drive_file_report`] with [`parse_drive_file_with_mimics`].
///
/// # Errors
/// [`DriveError::Io`] if the file cannot be read, else as [`parse_drive_file`].
pub fn load_drive_file_with_mimics(
    path: impl AsRef<Path>,
    joint_names: &[String],
    hints: &[DriveHint],
    followers: &[MimicFollower],
) -> Result<DriveFileReport, DriveError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|e| DriveError::Io { path: path.to_path_buf(), message: e.to_string() })?;
    parse_drive_file_with_mimics(&text, joint_names, hints, followers)
}

/// Both a gain key and an electrics key in one table. For `[defaults]` (`include_gear =
/// false`) `gear_ratio` does not count: it is also the motor drives' `N`.
fn check_gain_vs_electrics(scope: &Scope, t: &RawTable, include_gear: bool) -> Result<(), DriveError> {
    let gain = GAIN_KEYS.iter().find(|k| t.has(k));
    let elec = ELECTRICS_KEYS.iter().filter(|k| include_gear || **k != "gear_ratio").find(|k| t.has(k));
    if let (Some(g), Some(e)) = (gain, elec) {
        return Err(DriveError::GainAndElectrics {
            scope: scope.clone(),
            gain_key: g.to_string(),
            electrics_key: e.to_string(),
            location: t.entries[e].location,
        });
    }
    Ok(())
}

fn resolve_joint(
    name: &str,
    layers: &[Layer<'_>],
    hint: Option<&DriveHint>,
    used: &mut HashMap<&'static str, bool>,
) -> Result<(Drive, LimitSource, Option<String>), DriveError> {
    let scope = Scope::Joint(name.to_string());
    let jt = layers[0].table;
    let inherited = &layers[1..];
    let kind = layers.iter().find_map(|l| l.table.kind()).unwrap_or(DriveKind::Motor);
    let input = layers.iter().find_map(|l| l.table.input()).or(match kind {
        DriveKind::Motor => Some(InputKind::Torque),
        DriveKind::Lumped => None,
    });
    let Some(input) = input else {
        return Err(DriveError::Incomplete {
            joint: name.to_string(),
            kind,
            input: None,
            missing: vec!["input (\"torque\" or \"voltage\")".to_string()],
        });
    };
    for (key, e) in jt.keys_in_order() {
        if !belongs(key, kind, input) {
            return Err(DriveError::NotForKind { scope: scope.clone(), key: key.to_string(), kind, input, location: e.location });
        }
    }
    // Lumped voltage: gain or electrics, chosen by the first table (joint, groups, defaults)
    // that says (`gear_ratio` alone decides only in the joint table: elsewhere it is also N).
    let lumped_mode = if kind == DriveKind::Lumped && input == InputKind::Voltage {
        check_gain_vs_electrics(&scope, jt, true)?;
        let has_any = |t: &RawTable, keys: &[&str]| keys.iter().any(|k| t.has(k));
        let electrics = |t: &RawTable| ELECTRICS_KEYS.iter().any(|k| *k != "gear_ratio" && t.has(k));
        let decided = if has_any(jt, &GAIN_KEYS) {
            Some(LumpedMode::Gain)
        } else if has_any(jt, &ELECTRICS_KEYS) {
            Some(LumpedMode::Electrics)
        } else {
            inherited.iter().find_map(|l| {
                if has_any(l.table, &GAIN_KEYS) {
                    Some(LumpedMode::Gain)
                } else if electrics(l.table) {
                    Some(LumpedMode::Electrics)
                } else {
                    None
                }
            })
        };
        Some(decided.unwrap_or(LumpedMode::Undecided))
    } else {
        None
    };
    let excluded: &[&str] = match lumped_mode {
        Some(LumpedMode::Gain) => &ELECTRICS_KEYS,
        Some(LumpedMode::Electrics) => &GAIN_KEYS,
        _ => &[],
    };

    // input_limit: a number, or "none", from the first table that has it; else the URDF effort.
    let mut limit_key: Option<(Option<f64>, LimitSource)> = None;
    for l in layers {
        let Some(e) = l.table.entries.get("input_limit") else { continue };
        if matches!(l.scope, Scope::Defaults) {
            used.insert("input_limit", true);
        }
        limit_key = Some(match e.raw {
            Raw::NoLimit => (None, LimitSource::Disabled(l.scope.clone())),
            Raw::Num(v) => (Some(v), LimitSource::File(l.scope.clone())),
            _ => unreachable!("input_limit is read as a number or \"none\""),
        });
        break;
    }

    let mut hinted: Vec<&'static str> = Vec::new();
    let mut missing: Vec<String> = Vec::new();
    let mut get = |key: &'static str, required: bool, missing: &mut Vec<String>| -> Result<Option<f64>, DriveError> {
        if let Some((v, _)) = jt.num(key) {
            return Ok(Some(v));
        }
        if belongs(key, kind, input) && !excluded.contains(&key) {
            for l in inherited {
                if let Some((v, _)) = l.table.num(key) {
                    if matches!(l.scope, Scope::Defaults) {
                        used.insert(key, true);
                    }
                    return Ok(Some(v));
                }
            }
        }
        if kind == DriveKind::Motor {
            let hinted_value = match key {
                "rotor_inertia" => hint.and_then(|h| h.rotor_inertia),
                "gear_ratio" => hint.and_then(|h| h.gear_ratio),
                _ => None,
            };
            if let Some(v) = hinted_value {
                check_value(&Scope::UrdfHint(name.to_string()), key, Check::Positive, v, None)?;
                hinted.push(key);
                return Ok(Some(v));
            }
        }
        if required {
            missing.push(key.to_string());
        }
        Ok(None)
    };
    let stiffness = get("stiffness", true, &mut missing)?;
    let link_damping = get("link_damping", false, &mut missing)?.unwrap_or(0.0);
    let electrics_of = |get: &mut Getter<'_>, missing: &mut Vec<String>| -> Result<Option<Electrics>, DriveError> {
        let km = get("torque_constant", true, missing)?;
        let kb = get("back_emf_constant", true, missing)?;
        let rm = get("resistance", true, missing)?;
        let em = get("motor_efficiency", false, missing)?.unwrap_or(1.0);
        let eg = get("gear_efficiency", false, missing)?.unwrap_or(1.0);
        Ok(match (km, kb, rm) {
            (Some(km), Some(kb), Some(rm)) => {
                Some(Electrics { torque_constant: km, back_emf_constant: kb, resistance: rm, motor_efficiency: em, gear_efficiency: eg })
            }
            _ => None,
        })
    };

    let (j, b, b_emf, k_u, r, gear_ratio, electrics) = match kind {
        DriveKind::Motor => {
            let j = get("rotor_inertia", true, &mut missing)?;
            let n = get("gear_ratio", true, &mut missing)?;
            let b = get("motor_damping", true, &mut missing)?;
            let el = if input == InputKind::Voltage { electrics_of(&mut get, &mut missing)? } else { None };
            let (b_emf, k_u) = el.map_or((0.0, 1.0), |e| (e.emf_damping(), e.gain()));
            (j, b, b_emf, k_u, n.map(|n| 1.0 / n), n, el)
        }
        DriveKind::Lumped => {
            let j = get("inertia", true, &mut missing)?;
            let b = get("damping", true, &mut missing)?;
            match lumped_mode {
                None => (j, b, 0.0, 1.0, Some(1.0), None, None),
                Some(LumpedMode::Gain) => {
                    let k1 = get("input_gain", true, &mut missing)?.unwrap_or(f64::NAN);
                    let k2 = get("back_emf_damping", false, &mut missing)?.unwrap_or(0.0);
                    (j, b, k2, k1, Some(1.0), None, None)
                }
                Some(LumpedMode::Electrics) => {
                    let kg = get("gear_ratio", true, &mut missing)?;
                    let el = electrics_of(&mut get, &mut missing)?;
                    match (kg, el) {
                        (Some(kg), Some(e)) => (j, b, e.emf_damping() * kg * kg, e.gain() * kg, Some(1.0), Some(kg), Some(e)),
                        _ => (j, b, 0.0, f64::NAN, Some(1.0), kg, el),
                    }
                }
                Some(LumpedMode::Undecided) => {
                    missing.push("input_gain (or the electrics: gear_ratio, torque_constant, back_emf_constant, resistance)".to_string());
                    (j, b, 0.0, f64::NAN, Some(1.0), None, None)
                }
            }
        }
    };
    if !missing.is_empty() {
        return Err(DriveError::Incomplete { joint: name.to_string(), kind, input: Some(input), missing });
    }
    let (Some(j), Some(b), Some(r), Some(stiffness)) = (j, b, r, stiffness) else {
        unreachable!("missing keys are reported above");
    };
    // The URDF effort is link-side: through an ideal gearbox the input that produces it is
    // effort · r / k_u (motor torque effort / N; at stall, voltage effort / (N k_u)).
    let (input_limit, source) = match (limit_key, hint.and_then(|h| h.effort)) {
        (Some(l), _) => l,
        (None, Some(effort)) if effort.is_finite() && effort > 0.0 => (Some(effort * r / k_u), LimitSource::UrdfEffort { effort }),
        (None, _) => (None, LimitSource::Unlimited),
    };
    let warning = (kind == DriveKind::Motor && hinted.contains(&"gear_ratio") && gear_ratio == Some(1.0)).then(|| {
        format!(
            "joint `{name}`: gear_ratio = 1 comes from the URDF (<mechanicalReduction> or drake:gear_ratio), most likely \
             a placeholder; a geared motor drive needs its real N: set gear_ratio in the drive file"
        )
    });
    let drive = Drive {
        rotor_inertia: j,
        motor_damping: b,
        back_emf_damping: b_emf,
        input_gain: k_u,
        reduction: r,
        stiffness,
        link_damping,
        input_limit,
        input,
        kind,
        gear_ratio,
        electrics,
    };
    Ok((drive, source, warning))
}

/// Looks a key up (joint table, then `[defaults]`, then URDF hints); a missing required key
/// is pushed onto the list.
type Getter<'a> = dyn FnMut(&'static str, bool, &mut Vec<String>) -> Result<Option<f64>, DriveError> + 'a;

#[derive(Clone, Copy, PartialEq, Eq)]
enum LumpedMode {
    Gain,
    Electrics,
    Undecided,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locations_are_one_based() {
        let t = "a\nbé = 1\n";
        assert_eq!(Location::from_offset(t, 0), Location { line: 1, column: 1 });
        assert_eq!(Location::from_offset(t, 2), Location { line: 2, column: 1 });
        assert_eq!(Location::from_offset(t, 7), Location { line: 2, column: 5 });
    }

    #[test]
    fn suggestions() {
        assert_eq!(closest("stifness", KEYS.iter().map(|k| k.0)).as_deref(), Some("stiffness"));
        assert_eq!(closest("zzz", KEYS.iter().map(|k| k.0)), None);
    }
}

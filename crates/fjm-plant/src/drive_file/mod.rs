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

mod error;
mod keys;
mod read;
mod resolve;

use std::collections::{BTreeMap, HashMap};
use std::fmt;
use std::path::Path;

use toml::de::DeValue;

pub use error::{DriveError, Scope};
pub use fjm_toml::Location;
pub use keys::RANGES;
pub use read::glob_match;

use crate::drives::{Drive, DriveKind, InputKind};
use fjm_toml::closest;
use keys::belongs;
use read::{read_group, wrong_type, Group, RawTable, Reader};
use resolve::{check_gain_vs_electrics, resolve_joint, Layer, Resolved};

/// Drive data found in the robot description, used as defaults for motor drives (the side
/// file wins); the same type the URDF loader returns.
pub use fjm_dynamics::DriveHint;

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
    let doc = fjm_toml::parse(toml_text).map_err(|e| {
        let loc = e.location.unwrap_or(Location { line: 1, column: 1 });
        let message = match &e.near {
            Some(n) => format!("{}: `{n}`", e.message),
            None => e.message.clone(),
        };
        DriveError::Syntax { line: loc.line, column: loc.column, message }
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
                    suggestion: closest(other, ["defaults", "groups", "joints"]),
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
        let Resolved { drive, limit_source: source, warning } = resolve_joint(name, &layers, hint, &mut used_defaults)?;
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

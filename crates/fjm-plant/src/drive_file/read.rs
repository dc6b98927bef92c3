//! Reading the tables of a drive file as written: every value typed and range-checked, with
//! its location.

use std::collections::HashMap;
use std::ops::Range;

use fjm_toml::{closest, Location};
use toml::de::{DeTable, DeValue};
use toml::Spanned;

use super::error::{DriveError, Scope};
use super::keys::{check_value, Check, KEYS};
use crate::drives::{DriveKind, InputKind};

// ---- a table as read

#[derive(Clone, Copy, Debug)]
pub(super) enum Raw {
    Num(f64),
    Kind(DriveKind),
    Input(InputKind),
    /// `input_limit = "none"`.
    NoLimit,
}

#[derive(Clone, Copy, Debug)]
pub(super) struct Entry {
    pub raw: Raw,
    pub location: Option<Location>,
    /// Byte offset, to report errors in file order.
    offset: usize,
}

#[derive(Clone, Debug, Default)]
pub(super) struct RawTable {
    pub entries: HashMap<&'static str, Entry>,
}

impl RawTable {
    pub(super) fn num(&self, key: &str) -> Option<(f64, Option<Location>)> {
        match self.entries.get(key) {
            Some(Entry { raw: Raw::Num(v), location, .. }) => Some((*v, *location)),
            _ => None,
        }
    }
    pub(super) fn kind(&self) -> Option<DriveKind> {
        match self.entries.get("kind") {
            Some(Entry { raw: Raw::Kind(k), .. }) => Some(*k),
            _ => None,
        }
    }
    pub(super) fn input(&self) -> Option<InputKind> {
        match self.entries.get("input") {
            Some(Entry { raw: Raw::Input(i), .. }) => Some(*i),
            _ => None,
        }
    }
    pub(super) fn has(&self, key: &str) -> bool {
        self.entries.contains_key(key)
    }
    /// Keys in file order.
    pub(super) fn keys_in_order(&self) -> Vec<(&'static str, Entry)> {
        let mut v: Vec<_> = self.entries.iter().map(|(k, e)| (*k, *e)).collect();
        v.sort_by_key(|(_, e)| e.offset);
        v
    }
}

pub(super) struct Reader<'a> {
    pub text: &'a str,
}

impl Reader<'_> {
    pub(super) fn loc(&self, span: Range<usize>) -> Option<Location> {
        Some(Location::from_offset(self.text, span.start))
    }

    /// The drive keys of a table; `extra` is one more key that the caller reads (a group's
    /// `joints`), skipped here.
    pub(super) fn read_table(&self, scope: &Scope, table: &DeTable<'_>, extra: Option<&str>) -> Result<RawTable, DriveError> {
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

pub(super) fn number(v: &DeValue<'_>) -> Option<f64> {
    match v {
        DeValue::Float(f) => f.as_str().replace('_', "").parse().ok(),
        DeValue::Integer(i) => i64::from_str_radix(&i.as_str().replace('_', ""), i.radix()).ok().map(|i| i as f64),
        _ => None,
    }
}

pub(super) fn describe(v: &DeValue<'_>) -> String {
    match v {
        DeValue::String(s) => format!("string \"{s}\""),
        DeValue::Boolean(b) => format!("boolean {b}"),
        DeValue::Integer(i) => format!("integer {i}"),
        DeValue::Float(f) => format!("float {f}"),
        other => other.type_str().to_string(),
    }
}

pub(super) fn wrong_type(scope: &Scope, key: &str, expected: &'static str, found: &DeValue<'_>, location: Option<Location>) -> DriveError {
    DriveError::WrongType { scope: scope.clone(), key: key.to_string(), expected, found: describe(found), location }
}

/// A `[groups.NAME]` table: which joints it covers and its drive keys.
pub(super) struct Group {
    pub name: String,
    /// One per movable joint.
    pub members: Vec<bool>,
    pub table: RawTable,
}

pub(super) fn read_group(
    reader: &Reader<'_>,
    name: &str,
    value: &Spanned<DeValue<'_>>,
    joint_names: &[String],
    followers: &[super::MimicFollower],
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

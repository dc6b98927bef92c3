//! The numeric rules of the pre-pass: which attribute must be finite, not NaN or merely
//! parse, element by element, which elements may appear once, and the strict number reader.

use super::xml_err;
use crate::error::UrdfError;

/// How strictly a numeric attribute is checked.
#[derive(Clone, Copy, PartialEq)]
pub(super) enum Policy {
    /// Must be finite (it enters the dynamics).
    Finite,
    /// Must not be NaN (limits: infinite means unlimited).
    NotNan,
    /// Must parse (urdf-rs reads it; it does not enter the dynamics).
    Parse,
}

pub(super) type Rule = (&'static str, usize, Policy);

pub(super) const ORIGIN: &[Rule] = &[("xyz", 3, Policy::Finite), ("rpy", 3, Policy::Finite), ("quat_xyzw", 4, Policy::Finite)];
pub(super) const INERTIA: &[Rule] = &[
    ("ixx", 1, Policy::Finite),
    ("ixy", 1, Policy::Finite),
    ("ixz", 1, Policy::Finite),
    ("iyy", 1, Policy::Finite),
    ("iyz", 1, Policy::Finite),
    ("izz", 1, Policy::Finite),
];
pub(super) const LIMIT: &[Rule] = &[
    ("lower", 1, Policy::NotNan),
    ("upper", 1, Policy::NotNan),
    ("effort", 1, Policy::NotNan),
    ("velocity", 1, Policy::NotNan),
    ("acceleration", 1, Policy::NotNan),
    ("deceleration", 1, Policy::NotNan),
    ("jerk", 1, Policy::NotNan),
];
pub(super) const LIMIT_PARSE: &[Rule] = &[
    ("lower", 1, Policy::Parse),
    ("upper", 1, Policy::Parse),
    ("effort", 1, Policy::Parse),
    ("velocity", 1, Policy::Parse),
    ("acceleration", 1, Policy::Parse),
    ("deceleration", 1, Policy::Parse),
    ("jerk", 1, Policy::Parse),
];

/// The numeric attributes urdf-rs reads at `path` (element names below a top-level `top`).
/// Visuals, collisions, materials, `<dynamics>`, `<calibration>` and `<safety_controller>`
/// are not given to urdf-rs (see [`for_urdf_rs`]) and not checked.
pub(super) fn rules(top: &str, path: &[&str], fixed_joint: bool) -> &'static [Rule] {
    match (top, path) {
        ("link", ["inertial", "origin"]) => ORIGIN,
        ("link", ["inertial", "mass"]) => &[("value", 1, Policy::Finite)],
        ("link", ["inertial", "inertia"]) => INERTIA,
        ("joint", ["origin"]) => ORIGIN,
        // A fixed joint's axis, limit and mimic are ignored, but urdf-rs still parses them.
        ("joint", ["axis"]) if fixed_joint => &[("xyz", 3, Policy::Parse)],
        ("joint", ["axis"]) => &[("xyz", 3, Policy::Finite)],
        ("joint", ["limit"]) if fixed_joint => LIMIT_PARSE,
        ("joint", ["limit"]) => LIMIT,
        ("joint", ["mimic"]) if fixed_joint => &[("multiplier", 1, Policy::Parse), ("offset", 1, Policy::Parse)],
        ("joint", ["mimic"]) => &[("multiplier", 1, Policy::Finite), ("offset", 1, Policy::Finite)],
        _ => &[],
    }
}

/// Elements that may appear at most once below a top-level element.
pub(super) fn singletons(top: &str, path: &[&str]) -> &'static [&'static str] {
    match (top, path) {
        ("link", []) => &["inertial"],
        ("link", ["inertial"]) => &["origin", "mass", "inertia"],
        ("joint", []) => &["origin", "parent", "child", "axis", "limit", "mimic"],
        _ => &[],
    }
}

/// Parses a whitespace-separated list of exactly `n` numbers, as URDF writes them.
pub(crate) fn parse_numbers(text: &str, n: usize) -> Result<Vec<f64>, String> {
    let tokens: Vec<&str> = text.split_whitespace().collect();
    let mut out = Vec::with_capacity(n);
    for t in &tokens {
        match t.parse::<f64>() {
            Ok(x) => out.push(x),
            Err(_) => {
                return Err(if n == 1 {
                    format!("expected a number, found `{text}`")
                } else {
                    format!("expected {n} numbers, found `{t}` in `{text}`")
                })
            }
        }
    }
    if out.len() != n {
        return Err(if n == 1 {
            format!("expected a number, found `{text}`")
        } else {
            format!("expected {n} numbers, found {} in `{text}`", out.len())
        });
    }
    Ok(out)
}

pub(super) fn check_number(value: &str, n: usize, policy: Policy, where_: impl Fn() -> String) -> Result<Vec<f64>, UrdfError> {
    let v = parse_numbers(value, n).map_err(|m| xml_err(format!("{}: {m}", where_())))?;
    let bad = match policy {
        Policy::Finite => v.iter().any(|x| !x.is_finite()),
        Policy::NotNan => v.iter().any(|x| x.is_nan()),
        Policy::Parse => false,
    };
    if bad {
        return Err(UrdfError::NonFinite { element: where_(), value: value.trim().to_string() });
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_numbers_is_strict() {
        assert_eq!(parse_numbers(" 1 2\t3 ", 3).unwrap(), vec![1.0, 2.0, 3.0]);
        assert!(parse_numbers("1 abc 2 3", 3).is_err());
        assert!(parse_numbers("1 2", 3).is_err());
        assert!(parse_numbers("", 1).is_err());
    }
}

//! The key table of `docs/drive-file.md`: which key belongs to which kind and input, and
//! the range each value must lie in.

use fjm_toml::Location;

use super::error::{DriveError, Scope};
use crate::drives::{DriveKind, InputKind};

#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Check {
    Choice,
    Positive,
    NonNegative,
    Efficiency,
}

/// (key, check, motor/torque, motor/voltage, lumped/torque, lumped/voltage)
pub(super) const KEYS: &[(&str, Check, [bool; 4])] = &[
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

pub(super) const GAIN_KEYS: [&str; 2] = ["input_gain", "back_emf_damping"];
/// Electrics of a lumped voltage drive (`gear_ratio` is K_g there).
pub(super) const ELECTRICS_KEYS: [&str; 6] =
    ["gear_ratio", "torque_constant", "back_emf_constant", "resistance", "motor_efficiency", "gear_efficiency"];

pub(super) fn combo(kind: DriveKind, input: InputKind) -> usize {
    match (kind, input) {
        (DriveKind::Motor, InputKind::Torque) => 0,
        (DriveKind::Motor, InputKind::Voltage) => 1,
        (DriveKind::Lumped, InputKind::Torque) => 2,
        (DriveKind::Lumped, InputKind::Voltage) => 3,
    }
}

pub(super) fn belongs(key: &str, kind: DriveKind, input: InputKind) -> bool {
    KEYS.iter().any(|(k, _, allowed)| *k == key && allowed[combo(kind, input)])
}

pub(super) fn check_value(scope: &Scope, key: &str, check: Check, v: f64, location: Option<Location>) -> Result<(), DriveError> {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn misspelt_keys_get_a_suggestion() {
        assert_eq!(fjm_toml::closest("stifness", KEYS.iter().map(|k| k.0)).as_deref(), Some("stiffness"));
        assert_eq!(fjm_toml::closest("zzz", KEYS.iter().map(|k| k.0)), None);
    }
}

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
        _ => match range(&key) {
            Some((min, max)) if v != 0.0 && !(min..=max).contains(&v) => {
                Err(DriveError::OutOfRange { scope, key, value: v, min, max, location })
            }
            _ => Ok(()),
        },
    }
}

/// The physically meaningful range `[min, max]` of each drive quantity, as the table
/// "Ranges" of `docs/drive-file.md` lists it (a test compares the two): values outside are
/// impossible for a real drive (a subnormal rotor inertia, a gear ratio of 1e-300) and
/// refused. 0 stays allowed where the key allows it (dampings, `back_emf_constant`); the
/// efficiencies lie in (0, 1].
pub const RANGES: &[(&str, f64, f64)] = &[
    ("rotor_inertia", 1e-12, 1e6),
    ("inertia", 1e-12, 1e6),
    ("gear_ratio", 1e-3, 1e6),
    ("stiffness", 1e-6, 1e12),
    ("motor_damping", 1e-15, 1e9),
    ("link_damping", 1e-15, 1e9),
    ("damping", 1e-15, 1e9),
    ("back_emf_damping", 1e-15, 1e9),
    ("input_limit", 1e-9, 1e9),
    ("input_gain", 1e-9, 1e9),
    ("torque_constant", 1e-9, 1e6),
    ("back_emf_constant", 1e-9, 1e6),
    ("resistance", 1e-9, 1e9),
];

/// The range of `key` in [`RANGES`].
pub(super) fn range(key: &str) -> Option<(f64, f64)> {
    RANGES.iter().find(|(k, _, _)| *k == key).map(|&(_, min, max)| (min, max))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_signed_key_has_a_range_and_every_range_a_key() {
        for (k, check, _) in KEYS {
            let ranged = range(k).is_some();
            assert_eq!(ranged, matches!(check, Check::Positive | Check::NonNegative), "{k}");
        }
        for (k, min, max) in RANGES {
            assert!(KEYS.iter().any(|e| e.0 == *k) && min > &0.0 && min < max, "{k}");
        }
    }

    #[test]
    fn misspelt_keys_get_a_suggestion() {
        assert_eq!(fjm_toml::closest("stifness", KEYS.iter().map(|k| k.0)).as_deref(), Some("stiffness"));
        assert_eq!(fjm_toml::closest("zzz", KEYS.iter().map(|k| k.0)), None);
    }
}

//! Resolving one joint's drive from its layers (joint table, groups, `[defaults]`, URDF
//! hints), by precedence.

use std::collections::HashMap;

use super::error::{DriveError, Scope};
use super::keys::{belongs, check_value, Check, ELECTRICS_KEYS, GAIN_KEYS};
use super::read::{Raw, RawTable};
use super::{DriveHint, LimitSource};
use crate::drives::{Drive, DriveKind, Electrics, InputKind};

/// One level of the lookup for a joint.
pub(super) struct Layer<'a> {
    pub scope: Scope,
    pub table: &'a RawTable,
}

/// Both a gain key and an electrics key in one table. For `[defaults]` (`include_gear =
/// false`) `gear_ratio` does not count: it is also the motor drives' `N`.
pub(super) fn check_gain_vs_electrics(scope: &Scope, t: &RawTable, include_gear: bool) -> Result<(), DriveError> {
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

/// One joint's drive, resolved.
pub(super) struct Resolved {
    /// The drive.
    pub drive: Drive,
    /// Where its `input_limit` came from.
    pub limit_source: LimitSource,
    /// A warning about it (a placeholder gear ratio from the URDF).
    pub warning: Option<String>,
}

pub(super) fn resolve_joint(
    name: &str,
    layers: &[Layer<'_>],
    hint: Option<&DriveHint>,
    used: &mut HashMap<&'static str, bool>,
) -> Result<Resolved, DriveError> {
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
    Ok(Resolved { drive, limit_source: source, warning })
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

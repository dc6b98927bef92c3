//! [`Scenario::validate`]: everything that can be checked without the robot.

use fjm_control::ExplicitReference;
use fjm_plant::PlantError;

use fjm_toml::KeyIndex;

use super::{PerJoint, ReferenceSpec, Scenario};
use crate::error::{invalid, ScenarioError};
use crate::registry::Registry;

pub(super) fn positive(key: &str, v: f64) -> Result<(), ScenarioError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(key, format!("must be > 0, got {v}")))
    }
}

pub(super) fn finite_all(key: &str, v: &[f64]) -> Result<(), ScenarioError> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(invalid(format!("{key}[{i}]"), format!("must be finite, got {}", v[i]))),
        None => Ok(()),
    }
}

pub(super) fn len_is(key: &str, v: &[f64], n: usize, what: &str) -> Result<(), ScenarioError> {
    if v.len() == n {
        Ok(())
    } else {
        Err(invalid(key, format!("expected {n} values ({what}), got {}", v.len())))
    }
}

/// The largest magnitude of any number in a scenario file: no duration, rate, gain,
/// amplitude or factor of a physical run comes near it, so a larger one is a typo or a
/// fuzzer's, refused before anything is built.
pub const MAX_MAGNITUDE: f64 = 1e12;

/// What is wrong with the number `x` at the dotted key `path`, if anything: the rule every
/// number of a scenario (and every numeric flag and sweep value) obeys: finite, at most
/// [`MAX_MAGNITUDE`] in magnitude and not subnormal (0 is fine); `timing.max_steps`, a count,
/// may be larger.
pub fn number_problem(path: &str, x: f64) -> Option<&'static str> {
    if !x.is_finite() {
        Some("must be a finite number")
    } else if x.abs() > MAX_MAGNITUDE && path != "timing.max_steps" {
        Some("is out of range (no number may exceed 1e12 in magnitude)")
    } else if x != 0.0 && !x.is_normal() {
        Some("is subnormal (too close to 0 to be a physical value; write 0 or a normal number)")
    } else {
        None
    }
}

/// Every number written in the file obeys [`number_problem`]'s rule.
pub(super) fn check_numbers(keys: &KeyIndex) -> Result<(), ScenarioError> {
    for (path, x, location) in keys.numbers() {
        let Some(why) = number_problem(path, x) else {
            continue;
        };
        return Err(ScenarioError::Invalid {
            origin: String::new(),
            key: path.to_string(),
            message: format!("{why}, got {x:e}"),
            location: Some(location),
        });
    }
    Ok(())
}

impl Scenario {
    /// Checks everything that does not need the robot: name, timing, output and metric
    /// options, disturbance terms, perturbation factors, the reference's shape, the initial
    /// state's finiteness and the controller gains ([`fjm_control::ControllerSpec::validate`]), with the
    /// built-in kinds only ([`Scenario::validate_in`] for a registry's).
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the key (without file context).
    pub fn validate(&self) -> Result<(), ScenarioError> {
        self.validate_in(&Registry::new())
    }

    /// [`Scenario::validate`] with the kinds of `registry`: a registered controller,
    /// reference or disturbance-term kind's table is read strictly into its type and validated.
    ///
    /// # Errors
    /// [`ScenarioError`] naming the key (without file context).
    pub fn validate_in(&self, registry: &Registry) -> Result<(), ScenarioError> {
        if self.name.is_empty()
            || !self.name.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
            || self.name.starts_with('.')
        {
            return Err(invalid(
                "name",
                format!(
                    "must be non-empty and use only letters, digits, `-`, `_`, `.` (it names the output directory), got {:?}",
                    self.name
                ),
            ));
        }
        self.timing.clock().map(|_| ())?;
        if self.output.decimate == 0 {
            return Err(invalid("output.decimate", "must be ≥ 1, got 0"));
        }
        if !(self.output.transient.is_finite() && self.output.transient >= 0.0) {
            return Err(invalid("output.transient", format!("must be ≥ 0, got {}", self.output.transient)));
        }
        if let Some(t) = self.metrics.reaching_tolerance {
            positive("metrics.reaching_tolerance", t)?;
        }
        positive("metrics.reaching_relative_tolerance", self.metrics.reaching_relative_tolerance)?;
        positive("metrics.settling_band", self.metrics.settling_band)?;
        // Perturbation factors: positive and finite (lengths are checked against n in build).
        let p = &self.plant.perturbation;
        for (name, s) in [
            ("link_mass_scale", &p.link_mass_scale),
            ("link_mass_only_scale", &p.link_mass_only_scale),
            ("stiffness_scale", &p.stiffness_scale),
            ("damping_scale", &p.damping_scale),
            ("motor_damping_scale", &p.motor_damping_scale),
            ("link_damping_scale", &p.link_damping_scale),
            ("rotor_inertia_scale", &p.rotor_inertia_scale),
        ] {
            let n = match s {
                fjm_plant::Scale::Uniform(_) => 1,
                fjm_plant::Scale::PerJoint(v) => v.len(),
            };
            s.factors(name, n).map_err(|e| invalid(format!("plant.perturbation.{name}"), plant_reason(&e)))?;
        }
        if let Some(l) = &self.plant.input_limit {
            let v = match l {
                PerJoint::Uniform(v) => vec![*v],
                PerJoint::List(v) => v.clone(),
            };
            for (i, x) in v.iter().enumerate() {
                if !(x.is_finite() && *x > 0.0) {
                    let key = if matches!(l, PerJoint::List(_)) { format!("plant.input_limit[{i}]") } else { "plant.input_limit".into() };
                    return Err(invalid(key, format!("must be > 0, got {x}")));
                }
            }
        }
        registry.validate_disturbances(&self.disturbances)?;
        finite_all("disturbances.fault_matrix", &self.disturbances.fault_matrix)?;
        match &self.reference {
            ReferenceSpec::Consistent { trajectory } => trajectory.validate().map_err(|r| invalid("reference.trajectory", r))?,
            ReferenceSpec::Explicit { components } => {
                ExplicitReference::new(components.clone()).map_err(|r| invalid("reference.components", r))?;
            }
            ReferenceSpec::Custom(c) => registry.validate_reference(c)?,
        }
        let init = &self.initial;
        if init.x0.is_some() && (init.offset.is_some() || init.velocity_offset.is_some()) {
            return Err(invalid("initial.x0", "give either `x0` or `offset`/`velocity_offset`, not both"));
        }
        for (key, v) in [("initial.offset", &init.offset), ("initial.velocity_offset", &init.velocity_offset), ("initial.x0", &init.x0)] {
            if let Some(v) = v {
                finite_all(key, v)?;
            }
        }
        registry.validate_controller(&self.controller, "controller")?;
        self.controllers.validate(self.controller.name(), registry)?;
        if let Some(c) = &self.collision {
            if c.check_every == 0 {
                return Err(invalid("collision.check_every", "must be ≥ 1, got 0"));
            }
        }
        Ok(())
    }
}

fn plant_reason(e: &PlantError) -> String {
    match e {
        PlantError::Perturbation { reason, .. } | PlantError::Disturbance { reason, .. } => reason.clone(),
        other => other.to_string(),
    }
}

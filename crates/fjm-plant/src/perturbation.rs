//! Plant perturbations for robustness runs: the plant gets a perturbed [`FjmModel`], the
//! controller keeps the nominal one.
//!
//! ```toml
//! [perturbation]          # docs/math.md §5 case (3), Table 2 of the paper
//! stiffness_scale = 1.2
//! link_mass_scale = 0.8   # or one factor per joint: [0.8, 0.9]
//! damping_scale = 1.15
//! ```
//!
//! The paper's Table 2 varies one parameter of its model per row; for that the keys
//! `link_mass_only_scale` (mass and gravity torque, not the inertia about the joint),
//! `motor_damping_scale` and `link_damping_scale` change one thing each
//! (docs/paper-reproduction.md).

use serde::{Deserialize, Serialize};

use crate::drives::Drive;
use crate::error::PlantError;
use crate::fjm_model::FjmModel;

/// A multiplicative factor, for every joint or per joint.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Scale {
    /// The same factor for every joint.
    Uniform(f64),
    /// One factor per joint.
    PerJoint(Vec<f64>),
}

impl<'de> Deserialize<'de> for Scale {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Ok(match fjm_toml::NumberOrList::deserialize(d)? {
            fjm_toml::NumberOrList::Number(v) => Scale::Uniform(v),
            fjm_toml::NumberOrList::List(v) => Scale::PerJoint(v),
        })
    }
}

impl Default for Scale {
    fn default() -> Self {
        Scale::Uniform(1.0)
    }
}

impl From<f64> for Scale {
    fn from(v: f64) -> Self {
        Scale::Uniform(v)
    }
}

impl Scale {
    /// Factor of joint `i`.
    pub fn factor(&self, i: usize) -> f64 {
        match self {
            Scale::Uniform(v) => *v,
            Scale::PerJoint(v) => v[i],
        }
    }

    /// The n factors, checked: positive, finite, n of them.
    ///
    /// # Errors
    /// [`PlantError::Perturbation`] naming `what`.
    pub fn factors(&self, what: &str, n: usize) -> Result<Vec<f64>, PlantError> {
        let v = match self {
            Scale::Uniform(v) => vec![*v; n],
            Scale::PerJoint(v) => {
                if v.len() != n {
                    return Err(PlantError::Perturbation {
                        what: what.into(),
                        reason: format!("expected {n} factors (one per joint), got {}", v.len()),
                    });
                }
                v.clone()
            }
        };
        if let Some(bad) = v.iter().find(|f| !(f.is_finite() && **f > 0.0)) {
            return Err(PlantError::Perturbation { what: what.into(), reason: format!("factors must be positive and finite, got {bad}") });
        }
        Ok(v)
    }

    /// True if every factor is 1.
    pub fn is_identity(&self) -> bool {
        match self {
            Scale::Uniform(v) => *v == 1.0,
            Scale::PerJoint(v) => v.iter().all(|f| *f == 1.0),
        }
    }
}

/// Multiplicative changes of the plant parameters.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Perturbation {
    /// Mass and rotational inertia of each link body (centre of mass unchanged), via
    /// `Model::with_scaled_inertias`.
    pub link_mass_scale: Scale,
    /// Mass (and first moment) of each link body with its rotational inertia about its own
    /// joint frame kept, via `Model::with_scaled_masses`: on the single link the gravity
    /// torque `m g h` scales and `Jarm` does not (the paper's "mass of the link").
    pub link_mass_only_scale: Scale,
    /// Joint stiffness `Ks`.
    pub stiffness_scale: Scale,
    /// Mechanical viscous damping, motor side `B` and link side `b_l` alike. The back-EMF
    /// damping `b_emf` is electrical and not scaled.
    pub damping_scale: Scale,
    /// Motor-side viscous damping `B` alone (multiplies `damping_scale`).
    pub motor_damping_scale: Scale,
    /// Link-side viscous damping `b_l` alone (multiplies `damping_scale`).
    pub link_damping_scale: Scale,
    /// Rotor inertia `J`.
    pub rotor_inertia_scale: Scale,
}

impl Perturbation {
    /// No change.
    pub fn none() -> Self {
        Self::default()
    }

    /// The 2-link benchmark's case (3) (docs/math.md §5) and the paper's Table 2: `Ks +20 %`, link masses `−20 %`,
    /// dampings `+15 %`.
    pub fn table2() -> Self {
        Self { link_mass_scale: 0.8.into(), stiffness_scale: 1.2.into(), damping_scale: 1.15.into(), ..Self::default() }
    }
}

impl FjmModel {
    /// A separate, perturbed model (the controller keeps `self`).
    ///
    /// # Errors
    /// [`PlantError::Perturbation`] for a non-positive factor or a per-joint list of the
    /// wrong length.
    pub fn perturbed(&self, p: &Perturbation) -> Result<FjmModel, PlantError> {
        let n = self.n();
        let mass = p.link_mass_scale.factors("link_mass_scale", n)?;
        let ks = p.stiffness_scale.factors("stiffness_scale", n)?;
        let mass_only = p.link_mass_only_scale.factors("link_mass_only_scale", n)?;
        let damping = p.damping_scale.factors("damping_scale", n)?;
        let motor_damping = p.motor_damping_scale.factors("motor_damping_scale", n)?;
        let link_damping = p.link_damping_scale.factors("link_damping_scale", n)?;
        let j = p.rotor_inertia_scale.factors("rotor_inertia_scale", n)?;
        let mut rigid = if p.link_mass_scale.is_identity() { self.rigid().clone() } else { self.rigid().with_scaled_inertias(&mass) };
        if !p.link_mass_only_scale.is_identity() {
            rigid = rigid
                .with_scaled_masses(&mass_only)
                .map_err(|e| PlantError::Perturbation { what: "link_mass_only_scale".into(), reason: e.to_string() })?;
        }
        let drives: Vec<Drive> = self
            .drives()
            .iter()
            .enumerate()
            .map(|(i, d)| Drive {
                stiffness: d.stiffness * ks[i],
                motor_damping: d.motor_damping * damping[i] * motor_damping[i],
                link_damping: d.link_damping * damping[i] * link_damping[i],
                rotor_inertia: d.rotor_inertia * j[i],
                ..d.clone()
            })
            .collect();
        FjmModel::new(rigid, drives)
    }
}

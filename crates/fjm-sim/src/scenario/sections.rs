//! The sections of a scenario file: `[robot]`, `[plant]`, `[reference]`, `[initial]`,
//! `[timing]`, `[output]`, `[metrics]`.

use std::path::PathBuf;

use fjm_control::{CustomSpec, LinkTrajectory, Signal};
use fjm_plant::Perturbation;
use serde::{Deserialize, Serialize};

use super::validate::positive;
use crate::error::{invalid, ScenarioError};
use crate::registry::BUILTIN_REFERENCE_KINDS;
use crate::run::{Clock, Integrator};

/// `[robot]`: the URDF and the drive side file, relative to the scenario file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotFiles {
    /// The URDF.
    pub urdf: PathBuf,
    /// The drive file (`docs/drive-file.md`).
    pub drives: PathBuf,
    /// Replace physically impossible inertia tensors by the nearest consistent ones
    /// (`fjm_urdf::LoadOptions::repair_inertia`; default false: such a URDF is refused).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub repair_inertia: bool,
    /// What a URDF `<mimic>` joint does: `"follow"` its leader (default: one degree of
    /// freedom for the group, `q_f = multiplier · q_leader + offset`) or stay `"independent"`.
    #[serde(default, skip_serializing_if = "MimicSetting::is_follow")]
    pub mimic: MimicSetting,
}

/// `[robot] mimic` ([`fjm_urdf::MimicMode`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MimicSetting {
    /// Mimic joints follow their leader.
    #[default]
    Follow,
    /// Mimic joints are independent degrees of freedom.
    Independent,
}

impl MimicSetting {
    fn is_follow(&self) -> bool {
        *self == MimicSetting::Follow
    }

    /// The loader's mode.
    pub fn mode(self) -> fjm_urdf::MimicMode {
        match self {
            MimicSetting::Follow => fjm_urdf::MimicMode::Follow,
            MimicSetting::Independent => fjm_urdf::MimicMode::Independent,
        }
    }
}

/// One value for every joint, or one per joint.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum PerJoint {
    /// The same for every joint.
    Uniform(f64),
    /// One per joint.
    List(Vec<f64>),
}

impl<'de> Deserialize<'de> for PerJoint {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Ok(match fjm_toml::NumberOrList::deserialize(d)? {
            fjm_toml::NumberOrList::Number(v) => PerJoint::Uniform(v),
            fjm_toml::NumberOrList::List(v) => PerJoint::List(v),
        })
    }
}

impl PerJoint {
    /// The n values.
    pub fn values(&self, n: usize) -> Result<Vec<f64>, String> {
        match self {
            PerJoint::Uniform(v) => Ok(vec![*v; n]),
            PerJoint::List(v) if v.len() == n => Ok(v.clone()),
            PerJoint::List(v) => Err(format!("expected one value or {n} (one per joint), got {}", v.len())),
        }
    }
}

/// `[plant]`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantSection {
    /// `[plant.perturbation]`: link mass, stiffness, damping and rotor inertia scales.
    #[serde(default)]
    pub perturbation: Perturbation,
    /// Overrides the drive file's `input_limit` (|U_i| ≤ limit): one value or one per joint.
    /// The limit is hardware both the plant and the controller know, so it is applied to the
    /// nominal model too.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub input_limit: Option<PerJoint>,
}

/// `[reference]`: `kind = "consistent" | "explicit"`, or a kind a registry adds
/// ([`crate::Registry::with_reference`]; kept as its table until the registry reads it).
#[derive(Clone, Debug, PartialEq)]
pub enum ReferenceSpec {
    /// A link trajectory with the dynamically consistent motor reference (docs/math.md §2),
    /// computed on the nominal model.
    Consistent {
        /// The link trajectory `q_d(t)`.
        trajectory: LinkTrajectory,
    },
    /// The 4n components of `x_des` given one by one, order `[q, θm, q̇, θ̇m]`.
    Explicit {
        /// 4n signals.
        components: Vec<Signal>,
    },
    /// A registered kind, with its table as written.
    Custom(CustomSpec),
}

/// The serde form of the built-in reference kinds.
#[derive(Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
enum BuiltinReference {
    Consistent { trajectory: LinkTrajectory },
    Explicit { components: Vec<Signal> },
}

impl Serialize for ReferenceSpec {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            ReferenceSpec::Consistent { trajectory } => BuiltinReference::Consistent { trajectory: trajectory.clone() }.serialize(s),
            ReferenceSpec::Explicit { components } => BuiltinReference::Explicit { components: components.clone() }.serialize(s),
            ReferenceSpec::Custom(c) => c.to_table().serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for ReferenceSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::{Error, Unexpected};
        let mut table = toml::Table::deserialize(d)?;
        let kind = match table.get("kind") {
            None => return Err(D::Error::missing_field("kind")),
            Some(toml::Value::String(k)) => k.clone(),
            Some(other) => return Err(D::Error::invalid_type(Unexpected::Other(other.type_str()), &"a reference kind name")),
        };
        if !BUILTIN_REFERENCE_KINDS.contains(&kind.as_str()) {
            table.remove("kind");
            return Ok(ReferenceSpec::Custom(CustomSpec { kind, table }));
        }
        Ok(match BuiltinReference::deserialize(fjm_toml::ValueDeserializer::<D::Error>::new(&toml::Value::Table(table)))? {
            BuiltinReference::Consistent { trajectory } => ReferenceSpec::Consistent { trajectory },
            BuiltinReference::Explicit { components } => ReferenceSpec::Explicit { components },
        })
    }
}

/// How the initial motor angle is chosen when it is not given explicitly.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MotorStart {
    /// `θm(0) = r⁻¹ (q(0) + Ks⁻¹ τ)` with `τ` the link torque of the reference motion at the
    /// actual `q(0)` (RNEA with `q̇_d(0)`, `q̈_d(0)`, plus link damping), on the plant: the
    /// spring holds the link where it starts.
    #[default]
    Consistent,
    /// `θm(0) = θm_d(0)`.
    Reference,
}

/// `[initial]`: an offset from the reference, or the whole `x0`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSpec {
    /// `q(0) − q_d(0)` \[rad\] (n; default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<Vec<f64>>,
    /// `q̇(0) − q̇_d(0)` \[rad/s\] (n; default 0). The motor velocity stays on the reference.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_offset: Option<Vec<f64>>,
    /// The motor angle when `x0` is not given.
    #[serde(default)]
    pub motor: MotorStart,
    /// The whole initial state `[q, θm, q̇, θ̇m]` (4n); excludes the other keys.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x0: Option<Vec<f64>>,
}

/// `[timing]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Timing {
    /// Simulated time \[s\], > 0.
    pub duration: f64,
    /// Controller sample rate \[Hz\], > 0.
    pub control_rate: f64,
    /// Fixed step of the plant integrator \[s\]; ≤ the control period, which it must divide
    /// (to 1e-9 relative). Default: the control period.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plant_step: Option<f64>,
    /// The plant integrator: `rk4` (default), `imex4` or `imex3` (docs/integrators.md).
    #[serde(default, skip_serializing_if = "is_rk4")]
    pub integrator: Integrator,
    /// The work budget: the most RK4 steps (control samples × substeps) the run may take.
    /// Default [`MAX_PLANT_STEPS`]; a scenario over it is refused before it starts unless this
    /// raises it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_steps: Option<f64>,
}

fn is_rk4(i: &Integrator) -> bool {
    *i == Integrator::Rk4
}

fn one() -> usize {
    1
}
fn yes() -> bool {
    true
}
fn two() -> f64 {
    2.0
}

/// `[output]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Write every `decimate`-th control sample to `trajectory.csv` (≥ 1; metrics always use
    /// every sample, plots draw min/max envelopes).
    #[serde(default = "one")]
    pub decimate: usize,
    /// Draw plots (PNG and SVG).
    #[serde(default = "yes")]
    pub plots: bool,
    /// Start of the "after transient" window of the metrics \[s\], ≥ 0.
    #[serde(default = "two")]
    pub transient: f64,
    /// Write `report.html` (plots and a 3-D replay in one self-contained page).
    #[serde(default = "yes")]
    pub report: bool,
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self { decimate: 1, plots: true, transient: 2.0, report: true }
    }
}

fn rel_tol() -> f64 {
    1e-3
}
fn band() -> f64 {
    1e-3
}

/// `[metrics]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MetricsSpec {
    /// Absolute tolerance on ‖s‖₂ for the reaching time; when absent,
    /// `reaching_relative_tolerance · max‖s‖₂`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reaching_tolerance: Option<f64>,
    /// Relative tolerance on ‖s‖₂ (default 1e-3).
    #[serde(default = "rel_tol")]
    pub reaching_relative_tolerance: f64,
    /// Band on the link error ‖q − q_d‖₂ \[rad\] for the settling time (default 1e-3).
    #[serde(default = "band")]
    pub settling_band: f64,
}

impl Default for MetricsSpec {
    fn default() -> Self {
        Self { reaching_tolerance: None, reaching_relative_tolerance: 1e-3, settling_band: 1e-3 }
    }
}

impl Timing {
    /// The sampling clock: control period, plant step, substeps and number of intervals.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] for a non-positive duration or rate, a plant step longer
    /// than the control period or one that does not divide it.
    pub fn clock(&self) -> Result<Clock, ScenarioError> {
        positive("timing.duration", self.duration)?;
        positive("timing.control_rate", self.control_rate)?;
        let ts = 1.0 / self.control_rate;
        if ts > self.duration {
            return Err(invalid(
                "timing.control_rate",
                format!("the control period 1/control_rate = {ts:e} s is longer than the run ({} s)", self.duration),
            ));
        }
        let h = self.plant_step.unwrap_or(ts);
        positive("timing.plant_step", h)?;
        if h > ts * (1.0 + 1e-9) {
            return Err(invalid("timing.plant_step", format!("must be ≤ the control period 1/control_rate = {ts}, got {h}")));
        }
        let m = (ts / h).round();
        if (m * h - ts).abs() > 1e-9 * ts {
            return Err(invalid("timing.plant_step", format!("must divide the control period {ts} (to 1e-9), got {h} (ratio {})", ts / h)));
        }
        let intervals = (self.duration / ts - 1e-9).ceil().max(1.0);
        // Bounded work: the RK4 steps of the whole run (≥ the control samples), not only the
        // control samples.
        let budget = match self.max_steps {
            None => MAX_PLANT_STEPS,
            Some(b) if b.is_finite() && b >= 1.0 => b,
            Some(b) => return Err(invalid("timing.max_steps", format!("must be a number ≥ 1, got {b}"))),
        };
        if intervals * m > budget {
            let key = if m > 1.0 { "timing.plant_step" } else { "timing.duration" };
            return Err(invalid(
                key,
                format!(
                    "{:.3e} RK4 steps ({intervals:.3e} control samples × {m:.3e} steps each) exceed the work budget of {budget:.3e}: \
                     raise plant_step, shorten the run, or raise the budget with timing.max_steps (`--max-steps` on the command line)",
                    intervals * m
                ),
            ));
        }
        Ok(Clock { ts, h: ts / m, substeps: m as usize, intervals: intervals as usize, integrator: self.integrator })
    }
}

/// The most RK4 steps a run may take (about 20 min at 1 µs a step).
pub const MAX_PLANT_STEPS: f64 = 1e9;

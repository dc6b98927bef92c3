//! Scenario files: one TOML file describes one closed-loop run (`docs/scenario-format.md`).
//!
//! ```toml
//! name = "planar2_tracking"
//! [robot]
//! urdf = "../robots/planar2/planar2.urdf"          # relative to this file
//! drives = "../robots/planar2/planar2.drives.toml"
//! [reference]
//! kind = "consistent"
//! trajectory = { kind = "signals", joints = [
//!     { kind = "sine", amplitude = 0.5, omega = 1.0 },
//!     { kind = "sine", amplitude = 0.4, omega = 1.3, phase = 0.5 } ] }
//! [initial]
//! offset = [0.1, 0.1]
//! [controller]
//! kind = "rafsmc"
//! [timing]
//! duration = 10.0
//! control_rate = 10000.0
//! plant_step = 1e-4
//! ```
//!
//! Reading is strict: an unknown key, a wrong type or an invalid value is a
//! [`ScenarioError`] that names the dotted key (`timing.duration`) and its line and column.
//! Loading happens in two stages: [`LoadedScenario::from_path`] parses and checks what needs
//! no robot ([`Scenario::validate`]); [`LoadedScenario::build`] loads the robot and drives,
//! checks every length against the number of joints, builds the perturbed plant, the
//! reference, the initial state and the controller (on the **nominal** model) into a
//! [`Simulation`].

use std::path::{Path, PathBuf};

use fjm_control::{
    build_controller, ConsistentReference, ControlError, ControllerSpec, ExplicitReference, LinkTrajectory, Reference, Signal,
};
use fjm_dynamics::{rnea, Workspace};
use fjm_plant::{Channel, Disturbances, DriveHint, FjmModel, Location, Perturbation, PlantError, Term};
use serde::{Deserialize, Serialize};

use crate::collision::{CollisionMonitor, CollisionSpec};
use crate::controllers::ControllerTables;
use crate::run::{Clock, Simulation};
use crate::spans::SpanIndex;

/// One closed-loop run, as written in a scenario file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Identifier; names the default output directory `out/<name>/`. Letters, digits, `-`,
    /// `_` and `.` only.
    pub name: String,
    /// Free text.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// The robot description files.
    pub robot: RobotFiles,
    /// Plant changes against the nominal model the controller keeps.
    #[serde(default)]
    pub plant: PlantSection,
    /// Disturbances per channel and joint (the plant crate's terms).
    #[serde(default)]
    pub disturbances: Disturbances,
    /// The desired trajectory.
    pub reference: ReferenceSpec,
    /// The initial state.
    #[serde(default)]
    pub initial: InitialSpec,
    /// The controller and its gains.
    pub controller: ControllerSpec,
    /// Sampling and duration.
    pub timing: Timing,
    /// What to write.
    #[serde(default)]
    pub output: OutputSpec,
    /// Options of the metrics.
    #[serde(default)]
    pub metrics: MetricsSpec,
    /// Collision checks along the run (none when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub collision: Option<CollisionSpec>,
    /// `[controllers.<name>]`: gains of the other controllers of `fjm compare` (ignored by a
    /// run; [`crate::controllers`]).
    #[serde(default, skip_serializing_if = "ControllerTables::is_empty")]
    pub controllers: ControllerTables,
}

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
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PerJoint {
    /// The same for every joint.
    Uniform(f64),
    /// One per joint.
    List(Vec<f64>),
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

/// `[reference]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ReferenceSpec {
    /// A link trajectory with the dynamically consistent motor reference (design note §2),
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
    /// Fixed RK4 step of the plant \[s\]; ≤ the control period, which it must divide (to 1e-9
    /// relative). Default: the control period.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plant_step: Option<f64>,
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
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self { decimate: 1, plots: true, transient: 2.0 }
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

/// Why a scenario cannot be run. Every variant names the dotted key at fault; `location` is
/// the key's line and column in the file when known.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file cannot be read.
    #[error("cannot read scenario `{}`: {message}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        message: String,
    },
    /// Not valid TOML.
    #[error("{origin}: TOML syntax error{}: {message}", at(.location))]
    Syntax {
        /// The file (or `<embedded>`).
        origin: String,
        /// Where.
        location: Option<Location>,
        /// What the parser said.
        message: String,
    },
    /// A key the format does not know.
    #[error("{origin}{}: unknown key `{key}`{}", at(.location), expected_list(.expected))]
    UnknownKey {
        /// The file.
        origin: String,
        /// Dotted key.
        key: String,
        /// The keys allowed there, as serde lists them.
        expected: Option<String>,
        /// Where.
        location: Option<Location>,
    },
    /// A required key is missing.
    #[error("{origin}{}: missing key `{key}`", at(.location))]
    MissingKey {
        /// The file.
        origin: String,
        /// Dotted key.
        key: String,
        /// Where (the enclosing table).
        location: Option<Location>,
    },
    /// A value of the wrong type (or an unknown variant name).
    #[error("{origin}{}: `{key}`: {message}", at(.location))]
    WrongType {
        /// The file.
        origin: String,
        /// Dotted key.
        key: String,
        /// What was expected and found.
        message: String,
        /// Where.
        location: Option<Location>,
    },
    /// A value out of its range, a length that does not fit the robot, a file that cannot be
    /// loaded, controller gains that cannot be built.
    #[error("{origin}{}: `{key}`: {message}", at(.location))]
    Invalid {
        /// The file.
        origin: String,
        /// Dotted key.
        key: String,
        /// What is wrong.
        message: String,
        /// Where.
        location: Option<Location>,
    },
}

fn at(loc: &Option<Location>) -> String {
    loc.map(|l| format!(": {l}")).unwrap_or_default()
}

fn expected_list(e: &Option<String>) -> String {
    e.as_ref().map(|e| format!(" (expected {e})")).unwrap_or_default()
}

impl ScenarioError {
    /// The dotted key at fault (empty for I/O and syntax errors).
    pub fn key(&self) -> &str {
        match self {
            ScenarioError::UnknownKey { key, .. }
            | ScenarioError::MissingKey { key, .. }
            | ScenarioError::WrongType { key, .. }
            | ScenarioError::Invalid { key, .. } => key,
            ScenarioError::Io { .. } | ScenarioError::Syntax { .. } => "",
        }
    }

    /// Where in the file, when known.
    pub fn location(&self) -> Option<Location> {
        match self {
            ScenarioError::Syntax { location, .. }
            | ScenarioError::UnknownKey { location, .. }
            | ScenarioError::MissingKey { location, .. }
            | ScenarioError::WrongType { location, .. }
            | ScenarioError::Invalid { location, .. } => *location,
            ScenarioError::Io { .. } => None,
        }
    }

    fn without_location(mut self) -> Self {
        match &mut self {
            ScenarioError::Syntax { location, .. }
            | ScenarioError::UnknownKey { location, .. }
            | ScenarioError::MissingKey { location, .. }
            | ScenarioError::WrongType { location, .. }
            | ScenarioError::Invalid { location, .. } => *location = None,
            ScenarioError::Io { .. } => {}
        }
        self
    }

    fn set_context(&mut self, new_origin: &str, spans: Option<(&SpanIndex, &str)>) {
        let key = self.key().to_string();
        match self {
            ScenarioError::UnknownKey { origin, location, .. }
            | ScenarioError::MissingKey { origin, location, .. }
            | ScenarioError::WrongType { origin, location, .. }
            | ScenarioError::Invalid { origin, location, .. } => {
                *origin = new_origin.to_string();
                if location.is_none() {
                    if let Some((idx, text)) = spans {
                        *location = idx.nearest(&key).map(|o| SpanIndex::location(text, o));
                    }
                }
            }
            ScenarioError::Syntax { origin, .. } => *origin = new_origin.to_string(),
            ScenarioError::Io { .. } => {}
        }
    }
}

/// A validation error without file context (filled in by [`LoadedScenario`]).
fn invalid(key: impl Into<String>, message: impl Into<String>) -> ScenarioError {
    ScenarioError::Invalid { origin: String::new(), key: key.into(), message: message.into(), location: None }
}

fn positive(key: &str, v: f64) -> Result<(), ScenarioError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(key, format!("must be > 0, got {v}")))
    }
}

fn finite_all(key: &str, v: &[f64]) -> Result<(), ScenarioError> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(invalid(format!("{key}[{i}]"), format!("must be finite, got {}", v[i]))),
        None => Ok(()),
    }
}

fn len_is(key: &str, v: &[f64], n: usize, what: &str) -> Result<(), ScenarioError> {
    if v.len() == n {
        Ok(())
    } else {
        Err(invalid(key, format!("expected {n} values ({what}), got {}", v.len())))
    }
}

/// Turns a serde error from the TOML deserializer into a [`ScenarioError`] naming the key.
fn from_toml_error(e: &toml::de::Error, origin: &str, text: Option<&str>) -> ScenarioError {
    let message = e.message().to_string();
    let (key, location) = match text {
        Some(text) => {
            let idx = SpanIndex::new(text);
            let found = idx.locate(&message, e.span());
            (found.path, found.offset.map(|o| SpanIndex::location(text, o)))
        }
        None => (String::new(), None),
    };
    let origin = origin.to_string();
    if let Some(rest) = message.strip_prefix("unknown field `") {
        let expected = rest
            .split_once(", expected ")
            .map(|(_, e)| e.to_string())
            .or_else(|| rest.contains("there are no fields").then(|| "no keys here".to_string()));
        return ScenarioError::UnknownKey { origin, key, expected, location };
    }
    if message.starts_with("missing field `") {
        return ScenarioError::MissingKey { origin, key, location };
    }
    if let Some(rest) = message.strip_prefix("invalid type: ") {
        let msg = match rest.split_once(", expected ") {
            Some((found, exp)) => format!("wrong type: expected {exp}, got {found}"),
            None => format!("wrong type: {rest}"),
        };
        return ScenarioError::WrongType { origin, key, message: msg, location };
    }
    if message.starts_with("unknown variant")
        || message.starts_with("invalid value")
        || message.starts_with("data did not match")
        || message.starts_with("invalid length")
    {
        let msg =
            if message.starts_with("data did not match any variant of untagged enum PerJoint") || message.contains("untagged enum Scale") {
                "wrong type: expected a number or an array of numbers (one per joint)".to_string()
            } else {
                message.clone()
            };
        return ScenarioError::WrongType { origin, key, message: msg, location };
    }
    ScenarioError::Invalid { origin, key, message, location }
}

impl Scenario {
    /// Parses a scenario from TOML text and validates it ([`Scenario::validate`]). `origin`
    /// names the text in errors (the file name).
    ///
    /// # Errors
    /// [`ScenarioError`] naming the key, with its line and column.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Scenario, ScenarioError> {
        if let Err(e) = toml::de::DeTable::parse(text) {
            let location = e.span().map(|s| Location::from_offset(text, s.start));
            return Err(ScenarioError::Syntax { origin: origin.to_string(), location, message: e.message().to_string() });
        }
        let sc: Scenario = toml::from_str(text).map_err(|e| from_toml_error(&e, origin, Some(text)))?;
        sc.validate().map_err(|mut e| {
            e.set_context(origin, Some((&SpanIndex::new(text), text)));
            e
        })?;
        Ok(sc)
    }

    /// A scenario from a TOML table (after sweep overrides); validated. Errors name the key
    /// but have no location.
    ///
    /// # Errors
    /// [`ScenarioError`].
    pub fn from_table(table: toml::Table, origin: &str) -> Result<Scenario, ScenarioError> {
        // Through text, so that errors find their key; the lines would be those of the
        // generated text, so they are dropped.
        let text = toml::to_string(&table).map_err(|e| invalid("", format!("cannot write the scenario as TOML: {e}")))?;
        Scenario::from_toml_str(&text, origin).map_err(ScenarioError::without_location)
    }

    /// The scenario as a TOML table (for sweeps).
    pub fn to_table(&self) -> toml::Table {
        toml::Table::try_from(self).expect("a scenario always serializes to a TOML table")
    }

    /// Checks everything that does not need the robot: name, timing, output and metric
    /// options, disturbance terms, perturbation factors, the reference's shape, the initial
    /// state's finiteness and the controller gains ([`ControllerSpec::validate`]).
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the key (without file context).
    pub fn validate(&self) -> Result<(), ScenarioError> {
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
            ("stiffness_scale", &p.stiffness_scale),
            ("damping_scale", &p.damping_scale),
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
        for c in Channel::ALL {
            for (i, t) in self.disturbances.channel(c).iter().enumerate() {
                t.check().map_err(|r| invalid(format!("disturbances.{}[{i}]", c.as_str()), r))?;
            }
        }
        finite_all("disturbances.fault_matrix", &self.disturbances.fault_matrix)?;
        match &self.reference {
            ReferenceSpec::Consistent { trajectory } => trajectory.validate().map_err(|r| invalid("reference.trajectory", r))?,
            ReferenceSpec::Explicit { components } => {
                ExplicitReference::new(components.clone()).map_err(|r| invalid("reference.components", r))?;
            }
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
        self.controller.validate().map_err(|e| control_error(&e))?;
        self.controllers.validate(self.controller.name())?;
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

fn control_error(e: &ControlError) -> ScenarioError {
    match e {
        ControlError::InvalidParameter { name, reason } => invalid(format!("controller.{name}"), reason.clone()),
        ControlError::Dimension { what, expected, got } => {
            invalid(format!("controller.{what}"), format!("expected {expected} values, got {got}"))
        }
        other => invalid("controller", other.to_string()),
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
        if intervals > 1e9 {
            return Err(invalid("timing.duration", format!("{} control samples is too many", intervals)));
        }
        // Bounded work: the RK4 steps of the whole run, not only the control samples.
        if intervals * m > MAX_PLANT_STEPS {
            return Err(invalid(
                "timing.plant_step",
                format!(
                    "{:.3e} RK4 steps over the run is more than {MAX_PLANT_STEPS:e}: raise plant_step or shorten the run",
                    intervals * m
                ),
            ));
        }
        Ok(Clock { ts, h: ts / m, substeps: m as usize, intervals: intervals as usize })
    }
}

/// The most RK4 steps a run may take (about 20 min at 1 µs a step).
pub const MAX_PLANT_STEPS: f64 = 1e9;

/// A scenario with where it came from: the directory its relative paths start from and the
/// text for error locations.
#[derive(Clone, Debug)]
pub struct LoadedScenario {
    /// The scenario.
    pub scenario: Scenario,
    /// Directory the robot paths are relative to.
    pub base_dir: PathBuf,
    /// Name used in error messages (the file path, or `<embedded>`).
    pub origin: String,
    text: Option<String>,
}

impl LoadedScenario {
    /// Reads and validates a scenario file; robot paths are relative to its directory.
    ///
    /// # Errors
    /// [`ScenarioError`].
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::Io { path: path.to_path_buf(), message: e.to_string() })?;
        let base_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Self::from_str(&text, &path.display().to_string(), base_dir)
    }

    /// Parses and validates scenario text whose robot paths are relative to `base_dir`.
    ///
    /// # Errors
    /// [`ScenarioError`].
    pub fn from_str(text: &str, origin: &str, base_dir: impl Into<PathBuf>) -> Result<Self, ScenarioError> {
        let scenario = Scenario::from_toml_str(text, origin)?;
        Ok(Self { scenario, base_dir: base_dir.into(), origin: origin.to_string(), text: Some(text.to_string()) })
    }

    /// The same files with another scenario (overrides, another controller); errors of the new
    /// scenario have no line numbers.
    pub fn with_scenario(&self, scenario: Scenario) -> Self {
        Self { scenario, base_dir: self.base_dir.clone(), origin: self.origin.clone(), text: None }
    }

    /// The URDF path, resolved.
    pub fn urdf_path(&self) -> PathBuf {
        self.base_dir.join(&self.scenario.robot.urdf)
    }

    /// The drive file path, resolved.
    pub fn drives_path(&self) -> PathBuf {
        self.base_dir.join(&self.scenario.robot.drives)
    }

    fn context(&self, mut e: ScenarioError) -> ScenarioError {
        match &self.text {
            Some(t) => e.set_context(&self.origin, Some((&SpanIndex::new(t), t))),
            None => e.set_context(&self.origin, None),
        }
        e
    }

    /// Loads the robot and its drives (the nominal model, input-limit override applied).
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] on `robot.urdf`, `robot.drives` or `plant.input_limit`.
    pub fn nominal_model(&self) -> Result<FjmModel, ScenarioError> {
        self.nominal_model_inner().map_err(|e| self.context(e))
    }

    /// The robot as `[robot]` says (`repair_inertia` applied).
    fn load_robot(&self) -> Result<fjm_urdf::Robot, ScenarioError> {
        let urdf = self.urdf_path();
        let options = fjm_urdf::LoadOptions {
            repair_inertia: self.scenario.robot.repair_inertia,
            mimic: self.scenario.robot.mimic.mode(),
            ..Default::default()
        };
        fjm_urdf::load_urdf_with(&urdf, options).map_err(|e| invalid("robot.urdf", format!("cannot load `{}`: {e}", urdf.display())))
    }

    /// What loading the robot and its drives has to say: repaired inertias
    /// (`[robot] repair_inertia`) and the drive file's warnings (a placeholder gear ratio),
    /// one line each naming the file.
    ///
    /// # Errors
    /// As [`LoadedScenario::nominal_model`].
    pub fn robot_warnings(&self) -> Result<Vec<String>, ScenarioError> {
        let inner = || {
            let robot = self.load_robot()?;
            let urdf = self.urdf_path();
            let mut out: Vec<String> = robot.repaired_inertia.iter().map(|r| format!("{}: {r}", urdf.display())).collect();
            let drives_path = self.drives_path();
            let followers = fjm_plant::MimicFollower::of(&robot.model);
            let report = fjm_plant::load_drive_file_with_mimics(&drives_path, robot.model.joint_names(), &hints_of(&robot), &followers)
                .map_err(|e| invalid("robot.drives", format!("`{}`: {e}", drives_path.display())))?;
            out.extend(report.warnings.iter().map(|w| format!("{}: {w}", drives_path.display())));
            Ok(out)
        };
        inner().map_err(|e| self.context(e))
    }

    fn nominal_model_inner(&self) -> Result<FjmModel, ScenarioError> {
        let robot = self.load_robot()?;
        let hints = hints_of(&robot);
        let drives_path = self.drives_path();
        let followers = fjm_plant::MimicFollower::of(&robot.model);
        let mut drives = fjm_plant::load_drive_file_with_mimics(&drives_path, robot.model.joint_names(), &hints, &followers)
            .map(|r| r.drives)
            .map_err(|e| invalid("robot.drives", format!("`{}`: {e}", drives_path.display())))?;
        let n = robot.model.nv();
        if let Some(l) = &self.scenario.plant.input_limit {
            let v = l.values(n).map_err(|r| invalid("plant.input_limit", r))?;
            for (d, l) in drives.iter_mut().zip(v) {
                d.input_limit = Some(l);
            }
        }
        FjmModel::new(robot.model, drives).map_err(|e| invalid("robot.drives", format!("`{}`: {e}", drives_path.display())))
    }

    /// The collision checks of the `[collision]` section (`None` without it: no work at all).
    /// Mesh paths are relative to the scenario file.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the key (`robot.urdf`, `collision.disabled_pairs[i]`,
    /// `collision.obstacles[k]`).
    pub fn collision_monitor(&self) -> Result<Option<CollisionMonitor>, ScenarioError> {
        let Some(spec) = &self.scenario.collision else { return Ok(None) };
        let inner = || {
            let robot = self.load_robot()?;
            let paths = spec.mesh_paths.iter().map(|p| self.base_dir.join(p)).collect();
            let srdf = spec.srdf.as_ref().map(|p| self.base_dir.join(p));
            CollisionMonitor::new(&robot, spec, paths, srdf.as_deref()).map(Some).map_err(|(key, message)| invalid(key, message))
        };
        inner().map_err(|e| self.context(e))
    }

    /// Builds everything a run needs: nominal and perturbed plant, disturbances, reference,
    /// initial state and controller.
    ///
    /// # Errors
    /// [`ScenarioError`] naming the key (lengths against the number of joints, files that do
    /// not load, controller gains that cannot be built).
    pub fn build(&self) -> Result<Simulation, ScenarioError> {
        self.build_inner().map_err(|e| self.context(e))
    }

    fn build_inner(&self) -> Result<Simulation, ScenarioError> {
        let sc = &self.scenario;
        let nominal = self.nominal_model_inner()?;
        let n = nominal.n();
        let plant = nominal.perturbed(&sc.plant.perturbation).map_err(|e| match &e {
            PlantError::Perturbation { what, reason } => invalid(format!("plant.perturbation.{what}"), reason.clone()),
            other => invalid("plant.perturbation", other.to_string()),
        })?;
        // Disturbances: each channel empty or n terms.
        let d = &sc.disturbances;
        for c in Channel::ALL {
            let ch = d.channel(c);
            if !(ch.is_empty() || ch.len() == n) {
                return Err(invalid(
                    format!("disturbances.{}", c.as_str()),
                    format!("expected {n} terms (one per joint) or none, got {}", ch.len()),
                ));
            }
        }
        if !(d.fault_matrix.is_empty() || d.fault_matrix.len() == n) {
            return Err(invalid(
                "disturbances.fault_matrix",
                format!("expected {n} diagonal entries or none, got {}", d.fault_matrix.len()),
            ));
        }
        d.check(n).map_err(|e| invalid("disturbances", e.to_string()))?;
        let disturbances = (!d.is_none()).then(|| d.clone());
        // Reference, on the nominal model.
        let mut reference: Box<dyn Reference> = match &sc.reference {
            ReferenceSpec::Consistent { trajectory } => {
                if trajectory.n() != n {
                    return Err(invalid("reference.trajectory", format!("has {} joints, the robot has {n}", trajectory.n())));
                }
                Box::new(ConsistentReference::new(
                    trajectory.clone(),
                    nominal.rigid(),
                    nominal.reduction(),
                    nominal.stiffness(),
                    nominal.link_damping(),
                ))
            }
            ReferenceSpec::Explicit { components } => {
                if components.len() != 4 * n {
                    return Err(invalid("reference.components", format!("expected 4n = {} signals, got {}", 4 * n, components.len())));
                }
                Box::new(ExplicitReference::new(components.clone()).map_err(|r| invalid("reference.components", r))?)
            }
        };
        let mut x_des = vec![0.0; 4 * n];
        let mut xdot_des = vec![0.0; 4 * n];
        reference.sample(0.0, &mut x_des, &mut xdot_des);
        let x0 = initial_state(&sc.initial, &plant, &x_des, &xdot_des)?;
        let clock = sc.timing.clock()?;
        let along = crate::precheck::reference_configurations(reference.as_mut(), &clock, n);
        let controller = build_controller(&sc.controller, &nominal, &x_des[..n], Some(clock.ts), &along).map_err(|e| control_error(&e))?;
        Ok(Simulation { plant, nominal, reference, controller, disturbances, x0, clock })
    }
}

/// The initial state from `[initial]` and the reference at t = 0.
fn initial_state(init: &InitialSpec, plant: &FjmModel, x_des: &[f64], xdot_des: &[f64]) -> Result<Vec<f64>, ScenarioError> {
    let n = plant.n();
    if let Some(x0) = &init.x0 {
        len_is("initial.x0", x0, 4 * n, "4n: [q, θm, q̇, θ̇m]")?;
        return Ok(x0.clone());
    }
    let zeros = vec![0.0; n];
    let offset = init.offset.as_ref().unwrap_or(&zeros);
    len_is("initial.offset", offset, n, "one per joint")?;
    let voff = init.velocity_offset.as_ref().unwrap_or(&zeros);
    len_is("initial.velocity_offset", voff, n, "one per joint")?;
    let mut x = x_des.to_vec();
    for i in 0..n {
        x[i] += offset[i];
        x[2 * n + i] += voff[i];
    }
    if init.motor == MotorStart::Consistent {
        // τ = D(q0) q̈_d + C(q0, q̇0) q̇0 + g(q0) + b_l q̇0;  θm0 = r⁻¹ (q0 + Ks⁻¹ τ)
        let rigid = plant.rigid();
        let mut ws = Workspace::new(rigid);
        let mut tau = vec![0.0; n];
        let (q0, qd0) = (&x[..n], &x[2 * n..3 * n]);
        rnea(rigid, &mut ws, q0, qd0, &xdot_des[2 * n..3 * n], &mut tau);
        for i in 0..n {
            tau[i] += plant.link_damping()[i] * qd0[i];
        }
        let mut theta = vec![0.0; n];
        plant.motor_angle_for(q0, &tau, &mut theta);
        x[n..2 * n].copy_from_slice(&theta);
    }
    Ok(x)
}

/// True if a term needs the tracking error `x̂` (so the runner samples the reference at the
/// RK4 stage times).
pub(crate) fn needs_error(t: &Term) -> bool {
    match t {
        Term::ErrorNorm { .. } => true,
        Term::Sum { terms } => terms.iter().any(needs_error),
        _ => false,
    }
}

/// The URDF's drive hints in the plant's terms.
fn hints_of(robot: &fjm_urdf::Robot) -> Vec<DriveHint> {
    robot
        .drive_hints
        .iter()
        .map(|h| DriveHint { joint: h.joint.clone(), rotor_inertia: h.rotor_inertia, gear_ratio: h.gear_ratio, effort: h.effort })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const OK: &str = r#"
name = "t"
[robot]
urdf = "a.urdf"
drives = "a.drives.toml"
[reference]
kind = "consistent"
trajectory = { kind = "signals", joints = [{ kind = "sine", amplitude = 0.5, omega = 1.0 }] }
[controller]
kind = "pd"
[timing]
duration = 1.0
control_rate = 1000.0
plant_step = 5e-4
"#;

    #[test]
    fn a_minimal_scenario_parses_with_defaults() {
        let s = Scenario::from_toml_str(OK, "t.toml").unwrap();
        assert_eq!(s.output, OutputSpec::default());
        let c = s.timing.clock().unwrap();
        assert_eq!((c.substeps, c.intervals), (2, 1000));
    }

    fn err(replace: (&str, &str)) -> ScenarioError {
        Scenario::from_toml_str(&OK.replace(replace.0, replace.1), "t.toml").unwrap_err()
    }

    #[test]
    fn an_unknown_key_is_named_with_its_line() {
        let e = err(("plant_step = 5e-4", "plant_step = 5e-4\nplant_stepp = 1"));
        assert_eq!(e.key(), "timing.plant_stepp", "{e}");
        assert_eq!(e.location().unwrap().line, 15, "{e}");
    }

    #[test]
    fn a_wrong_type_is_named() {
        let e = err(("duration = 1.0", "duration = \"long\""));
        assert!(matches!(e, ScenarioError::WrongType { .. }), "{e}");
        assert_eq!(e.key(), "timing.duration");
        assert_eq!(e.location().unwrap().line, 12);
    }

    #[test]
    fn a_negative_duration_is_invalid() {
        let e = err(("duration = 1.0", "duration = -1.0"));
        assert_eq!(e.key(), "timing.duration");
        assert_eq!(e.location().unwrap().line, 12, "{e}");
        assert!(e.to_string().contains("must be > 0"));
    }

    #[test]
    fn a_plant_step_that_does_not_divide_the_period_is_invalid() {
        let e = err(("plant_step = 5e-4", "plant_step = 3e-4"));
        assert_eq!(e.key(), "timing.plant_step", "{e}");
        let e = err(("plant_step = 5e-4", "plant_step = 2e-3"));
        assert_eq!(e.key(), "timing.plant_step", "{e}");
    }

    #[test]
    fn a_bad_controller_gain_is_named() {
        let e = err(("kind = \"pd\"", "kind = \"rafsmc\"\ngamma = 1.5"));
        assert_eq!(e.key(), "controller.gamma", "{e}");
        let e = err(("kind = \"pd\"", "kind = \"rafsmc\"\nmu = \"fast\""));
        assert_eq!(e.key(), "controller.mu", "{e}");
        let e = err(("kind = \"pd\"", "kind = \"rafsmc\"\nmuu = 1.0"));
        assert_eq!(e.key(), "controller.muu", "{e}");
        assert!(matches!(e, ScenarioError::UnknownKey { .. }));
    }

    #[test]
    fn a_missing_table_is_named() {
        let e = err(("[controller]\nkind = \"pd\"\n", ""));
        assert_eq!(e.key(), "controller", "{e}");
        assert!(matches!(e, ScenarioError::MissingKey { .. }));
    }

    #[test]
    fn a_bad_disturbance_term_is_named() {
        let e = Scenario::from_toml_str(
            &format!("{OK}\n[disturbances]\nlink_uncertainty = [{{ kind = \"sine\", amplitude = 1.0, omegaa = 2.0 }}]\n"),
            "t.toml",
        )
        .unwrap_err();
        assert!(e.key().starts_with("disturbances.link_uncertainty"), "{e}");
        assert!(e.to_string().contains("omegaa"), "{e}");
    }

    #[test]
    fn a_scenario_round_trips_through_a_table() {
        let s = Scenario::from_toml_str(OK, "t.toml").unwrap();
        let back = Scenario::from_table(s.to_table(), "t").unwrap();
        assert_eq!(s, back);
    }
}

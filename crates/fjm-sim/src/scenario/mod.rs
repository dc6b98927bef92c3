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
//! [`Simulation`](crate::run::Simulation).

mod build;
mod sections;
mod validate;

#[cfg(test)]
mod tests;

use fjm_control::ControllerSpec;
use fjm_plant::Disturbances;
use serde::{Deserialize, Serialize};

pub use crate::error::ScenarioError;
pub use build::{reference_configurations, LoadedScenario, ALONG};
pub use sections::{
    InitialSpec, MetricsSpec, MimicSetting, MotorStart, OutputSpec, PerJoint, PlantSection, ReferenceSpec, RobotFiles, Timing,
    MAX_PLANT_STEPS,
};
pub use validate::{number_problem, MAX_MAGNITUDE};

use crate::collision::CollisionSpec;
use crate::controllers::ControllerTables;
use crate::error::invalid;
use crate::registry::Registry;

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

impl Scenario {
    /// Parses a scenario from TOML text and validates it ([`Scenario::validate`]). `origin`
    /// names the text in errors (the file name).
    ///
    /// # Errors
    /// [`ScenarioError`] naming the key, with its line and column.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Scenario, ScenarioError> {
        Self::from_toml_str_with(text, origin, None)
    }

    /// [`Scenario::from_toml_str`] with the work budget `timing.max_steps` set to `max_steps`
    /// when given (`--max-steps`), before the scenario is validated: a scenario over the
    /// default budget loads when the caller raises it.
    ///
    /// # Errors
    /// [`ScenarioError`] naming the key, with its line and column.
    pub fn from_toml_str_with(text: &str, origin: &str, max_steps: Option<f64>) -> Result<Scenario, ScenarioError> {
        Self::from_toml_str_in(text, origin, max_steps, &Registry::new())
    }

    /// [`Scenario::from_toml_str_with`] with the kinds of `registry` ([`Scenario::validate_in`]).
    ///
    /// # Errors
    /// [`ScenarioError`] naming the key, with its line and column.
    pub fn from_toml_str_in(text: &str, origin: &str, max_steps: Option<f64>, registry: &Registry) -> Result<Scenario, ScenarioError> {
        let mut sc: Scenario = fjm_toml::from_str(text).map_err(|e| ScenarioError::from_toml(e, origin))?;
        if max_steps.is_some() {
            sc.timing.max_steps = max_steps;
        }
        let keys = fjm_toml::KeyIndex::new(text);
        validate::check_numbers(&keys).and_then(|()| sc.validate_in(registry)).map_err(|mut e| {
            e.set_context(origin, Some(&keys));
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
        Self::from_table_in(table, origin, &Registry::new())
    }

    /// [`Scenario::from_table`] with the kinds of `registry`.
    ///
    /// # Errors
    /// [`ScenarioError`].
    pub fn from_table_in(table: toml::Table, origin: &str, registry: &Registry) -> Result<Scenario, ScenarioError> {
        // Through text, so that errors find their key; the lines would be those of the
        // generated text, so they are dropped.
        let text = toml::to_string(&table).map_err(|e| invalid("", format!("cannot write the scenario as TOML: {e}")))?;
        Scenario::from_toml_str_in(&text, origin, None, registry).map_err(ScenarioError::without_location)
    }

    /// The scenario as a TOML table (for sweeps).
    pub fn to_table(&self) -> toml::Table {
        toml::Table::try_from(self).expect("a scenario always serializes to a TOML table")
    }
}

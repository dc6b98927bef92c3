//! # fjm-sim
//!
//! Scenarios, closed-loop runs, metrics, results and plots for fjm.
//!
//! | module | what |
//! |---|---|
//! | [`scenario`] | scenario files (TOML, strict): robot, plant perturbation, disturbances, reference, initial state, controller, timing, output |
//! | [`error`] | [`ScenarioError`]: the key at fault and where, shared by everything that reads or builds a scenario |
//! | [`run`] | the sampled-data loop: controller at its rate with zero-order hold, RK4 plant at a finer fixed step |
//! | [`metrics`] | RMS/max errors, input, chattering, reaching and settling times, adaptive estimates  |
//! | [`mat`] | MATLAB files (MAT level 5): `results.mat` of `fjm run --mat` and of the Python package |
//! | [`output`] | `trajectory.csv` (streamed), `summary.json`, atomic writes, the staging directory of a run |
//! | [`plot`] | PNG and SVG plots with min/max envelopes |
//! | [`html_report`] | `report.html`: header, metrics, interactive plots and a 3-D replay in one self-contained page |
//! | [`summary`] | what a finished run reports: `summary.json`'s [`Summary`] and the [`RunReport`] |
//! | [`report`] | one scenario end to end |
//! | [`registry`] | the controller and reference kinds a program adds (`kind = "my_smc"`), passed in as a value |
//! | [`controllers`] | the optional `[controllers.<name>]` tables: gains of `fjm compare`'s other controllers |
//! | [`collision`] | the optional `[collision]` section: self-collision and obstacle checks along a run |
//! | [`sweep`] | grids and Monte Carlo over dotted scenario paths, shards and merging |
//!
//! ```no_run
//! use fjm_sim::{execute, ExecuteOptions, LoadedScenario};
//! let sc = LoadedScenario::from_path("scenarios/planar2_tracking.toml")?;
//! let report = execute(&sc, &ExecuteOptions { out_dir: "out/planar2_tracking".into(), plots: Some(false), force: false, ..Default::default() })?;
//! println!("link RMS after the transient: {:?}", report.summary.metrics.link_error.rms_after_transient);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The file format is documented in `docs/scenario-format.md`.

#![warn(missing_docs)]

pub mod collision;
pub mod controllers;
pub mod error;
pub mod html_report;
pub mod mat;
pub mod metrics;
pub mod output;
pub mod plot;
pub mod precheck;
pub mod registry;
pub mod report;
pub mod robot;
pub mod run;
pub mod scenario;
pub mod summary;
pub mod sweep;

pub use controllers::{ControllerTables, CONTROLLER_NAMES};
pub use metrics::{compute as compute_metrics, Column, ErrorStats, Estimate, Metrics, MetricsAccumulator, MetricsOptions, Reaching};
pub use precheck::{check_simulation, precheck, reference_configurations, Precheck};
pub use registry::{ReferenceConfig, Registry, RegistryError, TermConfig};
pub use report::{
    evaluate, evaluate_metrics, execute, execute_with, Evaluation, ExecuteOptions, RunReport, SimError, Status, Summary, MAT_FILE,
};
pub use robot::{load_drives, load_plant, load_robot, LoadError, LoadedRobot};
pub use run::{Clock, Divergence, Integrator, Outcome, Record, RunResult, Sample, SampleSink, Simulation, Stepper};
pub use scenario::{
    InitialSpec, LoadedScenario, MetricsSpec, MotorStart, OutputSpec, PerJoint, PlantSection, ReferenceSpec, RobotFiles, Scenario,
    ScenarioError, Timing,
};
pub use sweep::{Shard, SweepError, SweepMode, SweepParam, SweepPlan};

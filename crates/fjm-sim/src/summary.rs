//! What a finished run reports: [`Summary`] (the contents of `summary.json`), its parts, and
//! [`RunReport`] (the summary with the signal envelopes and samples a caller or
//! `report.html` needs). Plain data: [`report`](crate::report) fills it, the writers of
//! `summary.json`, `results.mat` and `report.html` read it.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::collision::CollisionSummary;
use crate::metrics::Metrics;
use crate::plot::PlotTrace;
use crate::precheck::Precheck;
use crate::run::{Clock, Divergence, Record};
use crate::scenario::Scenario;

/// `"ok"`, `"diverged"` or `"interrupted"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// The run reached its end.
    Ok,
    /// It stopped early on a non-finite value.
    Diverged,
    /// It was stopped early on request (SIGINT/SIGTERM in `fjm run`); the results are those
    /// up to then.
    Interrupted,
}

/// Why a run stopped, as written to `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FailureInfo {
    /// One line.
    pub message: String,
    /// The typed cause (`kind`, `t`, `index`, `name`).
    #[serde(flatten)]
    pub divergence: Divergence,
}

/// The resolved robot files.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RobotInfo {
    /// URDF path as used.
    pub urdf: PathBuf,
    /// Drive file path as used.
    pub drives: PathBuf,
    /// Joint names.
    pub joints: Vec<String>,
    /// The input limit of each joint (`null`: none), in `input_units`; the same for every
    /// controller of a compare (they are the plant's).
    pub input_limits: Vec<Option<f64>>,
    /// Unit of each input (`N·m` or `V`).
    pub input_units: Vec<String>,
}

/// The RAFSMC's predicted times next to the observed ones (docs/math.md §5).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Predictions {
    /// Bound (49) on the reaching time, `μ⁻¹ ln(1 + μ‖s(0)‖/ρ)` \[s\].
    pub reaching_time_bound: f64,
    /// The paper's (30), `ln(‖e(t_r)‖^{1−γ} + 1) / (k (1 − γ))` after the observed reaching
    /// time t_r, with e the controller's (scaled) error; `None` if s never reached its band.
    pub error_convergence_time: Option<f64>,
    /// `t_r` + the above: the paper's T_final, to set beside the observed settling time.
    pub final_time: Option<f64>,
}

/// `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// `ok`, `diverged` or `interrupted`.
    pub status: Status,
    /// The failure, when diverged.
    pub error: Option<FailureInfo>,
    /// Scenario name.
    pub name: String,
    /// Controller name.
    pub controller: String,
    /// Robot files and joints.
    pub robot: RobotInfo,
    /// Sampling.
    pub clock: Clock,
    /// Metrics over the samples computed (up to the failure for a diverged run).
    pub metrics: Metrics,
    /// Predicted reaching and convergence times (RAFSMC only).
    pub predictions: Option<Predictions>,
    /// Collision checks (only with a `[collision]` section).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub collision: Option<CollisionSummary>,
    /// The pre-run sampled-data check (`None` when it could not be formed).
    pub precheck: Option<Precheck>,
    /// The scenario as read (defaults filled in).
    pub scenario: Scenario,
    /// Files written, relative to the output directory.
    pub files: Vec<String>,
    /// Wall time of the simulation \[s\] (without writing and plotting).
    pub wall_time_s: f64,
    /// `fjm-sim` version.
    pub version: String,
}

/// A finished run with its outputs.
#[derive(Clone, Debug)]
pub struct RunReport {
    /// What `summary.json` says.
    pub summary: Summary,
    /// The envelopes of every signal (for overlays such as `fjm compare`'s).
    pub trace: PlotTrace,
    /// The samples, thinned to at most [`THINNED_SAMPLES`](crate::run::THINNED_SAMPLES)
    /// (every 2^j-th; for the replay of `report.html`, whose plots come from `trace`), or
    /// every sample with [`ExecuteOptions::all_samples`](crate::report::ExecuteOptions::all_samples).
    pub record: Record,
    /// Files written (absolute or as given by the output directory).
    pub files: Vec<PathBuf>,
}

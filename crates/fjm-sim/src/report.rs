//! One scenario end to end: build, run, metrics, `trajectory.csv`, `summary.json`, plots.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Instant;

use fjm_control::{Controller, ControllerSpec, CustomSpec, DesignContext};

use crate::collision::CollisionSummary;
use crate::mat::MatStream;
use crate::metrics::{compute, Metrics, MetricsAccumulator, MetricsOptions};
use crate::output::{check_out_dir, write_json, Staging, TrajectoryWriter};
use crate::plot::{plot_trace, PlotError, PlotTrace};
use crate::precheck::{precheck_built, Precheck};
use crate::run::{Clock, Divergence, Record, Simulation};
use crate::scenario::{LoadedScenario, Scenario, ScenarioError};
pub use crate::summary::{FailureInfo, Predictions, RobotInfo, RunReport, Status, Summary};

/// What can stop [`execute`].
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A scenario that cannot be run (exit code 2).
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// Output could not be written.
    #[error("cannot write results: {0}")]
    Io(String),
    /// The output directory cannot be used (exit code 2; checked before any work).
    #[error("{0}")]
    OutDir(String),
    /// A plot could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// The pre-run check refused the design (exit code 2); the line names the mode, the
    /// joint and a fix.
    #[error("{}; --force runs it anyway", .0.line())]
    Precheck(Box<Precheck>),
    /// `report.html` could not be made.
    #[error(transparent)]
    Report(#[from] crate::html_report::HtmlReportError),
}

/// The MATLAB file of a run ([`ExecuteOptions::mat`]).
pub const MAT_FILE: &str = "results.mat";

/// Samples reserved up front for [`ExecuteOptions::all_samples`] (a longer run grows the
/// record as it goes).
const ALL_SAMPLES_RESERVED: usize = 1 << 20;

/// Options of [`execute`].
#[derive(Clone, Debug, Default)]
pub struct ExecuteOptions {
    /// Output directory (created).
    pub out_dir: PathBuf,
    /// Override `[output] plots`.
    pub plots: Option<bool>,
    /// Run even when the pre-run check refuses the design.
    pub force: bool,
    /// When set (e.g. by a SIGINT handler), the run stops after the current sample and its
    /// results so far are written with status `interrupted`.
    pub stop: Option<Arc<AtomicBool>>,
    /// Override `[output] report` (`report.html`).
    pub report: Option<bool>,
    /// Also write `results.mat`: the rows of `trajectory.csv` and the summary as MATLAB
    /// variables ([`crate::mat`]; the rows are kept in memory until the run ends).
    pub mat: bool,
    /// Keep every sample in [`RunReport::record`] instead of the thinned ones (memory grows
    /// with the run's length: what the Python package returns as arrays).
    pub all_samples: bool,
}

/// The metric options of a scenario.
pub fn metrics_options(sc: &Scenario) -> MetricsOptions {
    MetricsOptions {
        transient: sc.output.transient,
        reaching_tolerance: sc.metrics.reaching_tolerance,
        reaching_relative_tolerance: sc.metrics.reaching_relative_tolerance,
        settling_band: sc.metrics.settling_band,
    }
}

/// Builds and runs a scenario without writing or keeping anything: its metrics and the
/// divergence, if any (what a sweep row needs).
///
/// # Errors
/// [`ScenarioError`] when it cannot be built.
pub fn evaluate_metrics(loaded: &LoadedScenario) -> Result<(Metrics, Option<Divergence>), ScenarioError> {
    evaluate_metrics_until(loaded, None).map(|(m, d, _)| (m, d))
}

/// [`evaluate_metrics`] that stops at the next sample once `stop` is set (a sweep's SIGINT);
/// the third value says it did (the metrics are those up to then).
///
/// # Errors
/// [`ScenarioError`] when it cannot be built.
pub fn evaluate_metrics_until(
    loaded: &LoadedScenario,
    stop: Option<&AtomicBool>,
) -> Result<(Metrics, Option<Divergence>, bool), ScenarioError> {
    let mut sim = loaded.build()?;
    let mut monitor = loaded.collision_monitor()?;
    let mut acc = MetricsAccumulator::new(&sim.layout(), &metrics_options(&loaded.scenario), None);
    let outcome = sim.run_into(monitor.as_mut(), &mut acc, stop);
    Ok((acc.metrics(), outcome.divergence, outcome.interrupted))
}

/// What [`evaluate`] returns.
#[derive(Clone, Debug)]
pub struct Evaluation {
    /// Every control sample computed.
    pub record: Record,
    /// Metrics over them.
    pub metrics: Metrics,
    /// Why the run stopped early, if it diverged.
    pub divergence: Option<Divergence>,
    /// Sampling.
    pub clock: Clock,
    /// Wall time of the loop \[s\].
    pub wall_time_s: f64,
    /// The collision checks (with a `[collision]` section).
    pub collision: Option<CollisionSummary>,
}

/// Builds and runs a scenario without writing anything: the record, the metrics, the
/// divergence if any, and the `[collision]` checks when the scenario has the section.
///
/// # Errors
/// [`ScenarioError`] when it cannot be built.
pub fn evaluate(loaded: &LoadedScenario) -> Result<Evaluation, ScenarioError> {
    evaluate_built(loaded, loaded.build()?)
}

/// [`evaluate`] on a simulation already built from `loaded`.
fn evaluate_built(loaded: &LoadedScenario, mut sim: Simulation) -> Result<Evaluation, ScenarioError> {
    let mut monitor = loaded.collision_monitor()?;
    let start = Instant::now();
    let result = sim.run_with_collision(monitor.as_mut());
    let wall_time_s = start.elapsed().as_secs_f64();
    let metrics = compute(&result.record, &metrics_options(&loaded.scenario));
    Ok(Evaluation {
        record: result.record,
        metrics,
        divergence: result.divergence,
        clock: sim.clock,
        wall_time_s,
        collision: monitor.map(|m| m.summary()),
    })
}

/// The weights of the state error in the RAFSMC's convergence-time prediction: the motor
/// components scaled by r with `consistent_units` (`None` for other controllers).
pub fn prediction_scale(sc: &Scenario, layout: &Record) -> Option<Vec<f64>> {
    let fjm_control::ControllerSpec::Rafsmc(cfg) = &sc.controller else { return None };
    let n = layout.n();
    Some(if cfg.consistent_units { fjm_plant::link_side_scales(&layout.reduction) } else { vec![1.0; 4 * n] })
}

/// The RAFSMC predictions from the metrics accumulated with [`prediction_scale`]'s weights
/// (`None` for other controllers or without samples).
fn predictions_of(sc: &Scenario, acc: &MetricsAccumulator, m: &Metrics) -> Option<Predictions> {
    let fjm_control::ControllerSpec::Rafsmc(cfg) = &sc.controller else { return None };
    let s0 = acc.initial_sliding_norm()?;
    let reaching_time_bound = (1.0 + cfg.mu * s0 / cfg.rho).ln() / cfg.mu;
    let t_r = m.sliding.and_then(|r| r.reaching_time);
    let error_convergence_time =
        t_r.and(acc.error_at_reaching()).map(|e| (e.powf(1.0 - cfg.gamma) + 1.0).ln() / (cfg.k * (1.0 - cfg.gamma)));
    Some(Predictions { reaching_time_bound, error_convergence_time, final_time: t_r.zip(error_convergence_time).map(|(a, b)| a + b) })
}

/// The RAFSMC predictions for a record (`None` for other controllers).
pub fn predictions(sc: &Scenario, rec: &Record, m: &Metrics) -> Option<Predictions> {
    let mut acc = MetricsAccumulator::new(rec, &metrics_options(sc), prediction_scale(sc, rec));
    for k in 0..rec.len() {
        acc.push(rec.t[k], rec.x(k), rec.x_des(k), rec.u(k), rec.diag(k), rec.z(k));
    }
    predictions_of(sc, &acc, m)
}

fn rel(dir: &Path, p: &Path) -> String {
    p.strip_prefix(dir).unwrap_or(p).display().to_string()
}

/// Builds, runs and writes one scenario into `opts.out_dir`: `trajectory.csv`,
/// `summary.json` and (unless disabled) the plots. The output directory is checked first
/// (before anything is built); the results are written while the run proceeds into a
/// [`Staging`] directory beside it and moved into place at the end, so memory does not grow
/// with the run's length and the directory never mixes two runs. A diverged or interrupted
/// run still writes everything it computed; its summary says `status: "diverged"` or
/// `"interrupted"`.
///
/// # Errors
/// [`SimError::OutDir`] or [`SimError::Scenario`] before anything runs; [`SimError::Io`] or
/// [`SimError::Plot`] if the results cannot be written (nothing is left behind then).
pub fn execute(loaded: &LoadedScenario, opts: &ExecuteOptions) -> Result<RunReport, SimError> {
    check_out_dir(&opts.out_dir).map_err(|e| SimError::OutDir(e.to_string()))?;
    let sim = loaded.build()?;
    execute_built(loaded, sim, opts)
}

/// [`execute`] with the controller made by `make` (any [`Controller`], e.g. a user's, given
/// the design context: nominal model, reference at t = 0, control period) instead of the
/// scenario's `[controller]`: the same files (`trajectory.csv`, `summary.json` with the
/// metrics, plots, `report.html`). The summary's scenario echo names the controller that ran
/// (`[controller] kind = "<its name>"`); the RAFSMC predictions are left out.
///
/// # Errors
/// As [`execute`], and `make`'s error.
pub fn execute_with(
    loaded: &LoadedScenario,
    make: impl FnOnce(&DesignContext<'_>) -> Result<Box<dyn Controller>, ScenarioError>,
    opts: &ExecuteOptions,
) -> Result<RunReport, SimError> {
    check_out_dir(&opts.out_dir).map_err(|e| SimError::OutDir(e.to_string()))?;
    let sim = loaded.build_with_controller(make)?;
    let mut sc = loaded.scenario.clone();
    sc.controller = ControllerSpec::Custom(CustomSpec::new(sim.controller.name()));
    sc.controllers = Default::default();
    execute_built(&loaded.with_scenario(sc), sim, opts)
}

/// Runs and writes a simulation built from `loaded` (the output directory checked).
fn execute_built(loaded: &LoadedScenario, mut sim: Simulation, opts: &ExecuteOptions) -> Result<RunReport, SimError> {
    let sc = &loaded.scenario;
    let dir = &opts.out_dir;
    let pre = precheck_built(loaded, &mut sim)?;
    if !pre.passed() && !opts.force {
        return Err(SimError::Precheck(Box::new(pre)));
    }
    let io = |e: std::io::Error| SimError::Io(e.to_string());
    let staging = Staging::new(dir).map_err(io)?;
    let layout = sim.layout();
    let mut trajectory = TrajectoryWriter::create(&staging.path().join("trajectory.csv"), &layout, sc.output.decimate).map_err(io)?;
    let mut acc = MetricsAccumulator::new(&layout, &metrics_options(sc), prediction_scale(sc, &layout));
    let mut trace = PlotTrace::new(&layout);
    let mut thinned = crate::run::Thinned::new(layout.clone());
    let samples = sim.clock.intervals + 1;
    let mut mat = match opts.mat {
        true => Some(MatStream::create(&staging.path().join(MAT_FILE), &layout, sc.output.decimate).map_err(io)?),
        false => None,
    };
    let mut full = opts.all_samples.then(|| {
        let mut r = layout.clone();
        r.reserve(samples.min(ALL_SAMPLES_RESERVED));
        r
    });
    let mut monitor = loaded.collision_monitor()?;
    let start = Instant::now();
    let mut sinks = (&mut trajectory, &mut (&mut acc, &mut (&mut trace, &mut (&mut thinned, &mut (&mut mat, &mut full)))));
    let outcome = sim.run_into(monitor.as_mut(), &mut sinks, opts.stop.as_deref());
    let wall = start.elapsed().as_secs_f64();
    trajectory.finish().map_err(io)?;
    let metrics = acc.metrics();
    let mut names = vec!["trajectory.csv".to_string()];
    if mat.is_some() {
        names.push(MAT_FILE.to_string());
    }
    if opts.plots.unwrap_or(sc.output.plots) {
        let plots = plot_trace(staging.path(), &trace, &sc.name)?;
        names.extend(plots.iter().map(|p| rel(staging.path(), p)));
    }
    let html = opts.report.unwrap_or(sc.output.report);
    if html {
        names.push(crate::html_report::FILE_NAME.to_string());
    }
    names.push("summary.json".into());
    let status = if outcome.divergence.is_some() {
        Status::Diverged
    } else if outcome.interrupted {
        Status::Interrupted
    } else {
        Status::Ok
    };
    let summary = Summary {
        predictions: predictions_of(sc, &acc, &metrics),
        collision: monitor.map(|m| m.summary()),
        precheck: Some(pre),
        status,
        error: outcome.divergence.map(|d| FailureInfo { message: d.to_string(), divergence: d }),
        name: sc.name.clone(),
        controller: layout.controller.clone(),
        robot: RobotInfo {
            urdf: loaded.urdf_path(),
            drives: loaded.drives_path(),
            joints: layout.joint_names.clone(),
            input_limits: layout.input_limits.iter().map(|l| l.is_finite().then_some(*l)).collect(),
            input_units: layout.input_units.clone(),
        },
        clock: sim.clock,
        metrics,
        scenario: sc.clone(),
        files: names.clone(),
        wall_time_s: wall,
        version: env!("CARGO_PKG_VERSION").to_string(),
    };
    if let Some(m) = mat {
        m.finish(&summary).map_err(io)?;
    }
    if html {
        crate::html_report::write_run(staging.path(), loaded, crate::html_report::ReportRun::new(&summary, &thinned.record, &trace))?;
    }
    write_json(&staging.path().join("summary.json"), &summary).map_err(io)?;
    staging.commit().map_err(io)?;
    Ok(RunReport { summary, trace, record: full.unwrap_or(thinned.record), files: names.iter().map(|n| dir.join(n)).collect() })
}

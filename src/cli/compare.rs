//! `fjm compare SCENARIO.toml --controllers rafsmc,bl_smc,pd,composite [--out DIR]`: the same
//! scenario with several controllers, one table, overlaid plots.
//!
//! Gains, per controller name:
//! - the scenario's own `[controller]` for the name equal to its kind (`kind = "pd"` → `pd`;
//!   a `rafsmc` scenario gives `rafsmc`, not the preset `rafsmc_paper`),
//! - else the scenario's `[controllers.<name>]` table (`fjm_sim::controllers`),
//! - else the defaults of that name (`ControllerSpec::default_for`; `rafsmc_paper` is the
//!   paper's choices).
//!
//! The table, `compare.csv` and `compare.json` say which (`gains`: `scenario`,
//! `[controllers.<name>]`, `defaults`). A name given twice or unknown is bad input.
//!
//! Writes `DIR/<controller>/` (trajectory.csv, summary.json; results.mat with `--mat`) per
//! controller, and in `DIR`
//! `compare.csv`, `compare.json`, `report.html` (the controllers side by side, docs/report.md)
//! and `compare_errors.{png,svg}`, `compare_input.{png,svg}`
//! (a diverged run is drawn up to its divergence and marked; the axes are set by the others).
//! Exit 1 if any run diverged (all runs still complete and are written), 2 for bad input.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::{Arc, LazyLock};

use clap::Args;
use fjm_control::{ControllerKind, ControllerSpec};
use fjm_sim::html_report::{write_compare, ReportRun};
use fjm_sim::output::{atomic_write, csv_field, fmt_f64, write_json};
use fjm_sim::plot::{plot_compare, CompareRun};
use fjm_sim::{execute, ControllerTables, ExecuteOptions, Registry, RunReport, Scenario, Status};

use super::common::{load, sim_error, stop_flag, OutputArgs, INTERRUPTED};
use super::error::CliError;
use fjm_sim::metrics::format_optional_metric as num;

/// Arguments of `fjm compare`.
#[derive(Args, Debug, Clone)]
#[command(mut_arg("out", |a| a.help("Output directory (default out/<scenario name>-compare/)")))]
#[command(mut_arg("no_plots", |a| a.help("Do not draw the overlaid plots (overrides `[output] plots`)")))]
#[command(mut_arg("no_report", |a| a.help("Do not write report.html, here and in each controller's directory (overrides `[output] report`)")))]
pub struct CompareArgs {
    /// Scenario file; its `[controller]` gives the gains of its kind, `[controllers.<name>]`
    /// those of the others, defaults the rest.
    pub scenario: PathBuf,
    /// Comma-separated controller names, each once (the presets, then a program's own kinds).
    #[arg(long, default_value = default_controllers(), help = controllers_help())]
    pub controllers: String,
    /// Where the results go and which are drawn.
    #[command(flatten)]
    pub output: OutputArgs,
    /// Run even when the pre-run sampled-data check refuses a controller design.
    #[arg(long)]
    pub force: bool,
    /// The work budget of each run: the most RK4 steps it may take (overrides
    /// `timing.max_steps`; default 1e9).
    #[arg(long, value_name = "STEPS", value_parser = super::numbers::max_steps)]
    pub max_steps: Option<f64>,
}

/// The default of `--controllers`: every built-in kind, in [`ControllerKind::ALL`]'s order.
fn default_controllers() -> &'static str {
    static DEFAULT: LazyLock<String> = LazyLock::new(|| ControllerKind::ALL.map(ControllerKind::name).join(","));
    DEFAULT.as_str()
}

/// The help of `--controllers`, naming the presets of [`fjm_control::preset_names`].
fn controllers_help() -> String {
    format!("Comma-separated controller names, each once ({})", fjm_control::preset_names().join(", "))
}

/// The metric columns of the table, `compare.csv` and `compare.json` (names of
/// `fjm_sim::Metrics::columns`).
const METRICS: [&str; 8] = [
    "link_rms_after_transient",
    "link_max",
    "deflection_rms_after_transient",
    "input_rms",
    "input_peak",
    "chattering_index",
    "reaching_time",
    "settling_time",
];

fn row(r: &RunReport) -> Vec<Option<f64>> {
    METRICS.iter().map(|name| r.summary.metrics.value(name)).collect()
}

/// The gains of controller `name` for scenario `sc` and where they come from (`scenario`,
/// `[controllers.<name>]`, `defaults`); `None` for a name that is neither a preset nor a
/// kind of `registry`.
pub fn gains_for(sc: &Scenario, name: &str, registry: &Registry) -> Option<(ControllerSpec, String)> {
    let preset = registry.default_controller(name)?;
    Some(if name == sc.controller.name() {
        (sc.controller.clone(), "scenario".to_string())
    } else if let Some(spec) = sc.controllers.get(name) {
        (spec.clone(), format!("[controllers.{name}]"))
    } else {
        (preset, "defaults".to_string())
    })
}

/// Runs `fjm compare` with the kinds of `registry` (its controller kinds are names of
/// `--controllers`).
pub fn run(args: &CompareArgs, registry: &Arc<Registry>) -> Result<(), CliError> {
    let base = load(Some(&args.scenario), args.max_steps, registry)?;
    let names: Vec<&str> = args.controllers.split(',').map(str::trim).filter(|s| !s.is_empty()).collect();
    if names.is_empty() {
        return Err(CliError::input("--controllers: no controller named"));
    }
    let mut specs = Vec::new();
    for (i, n) in names.iter().enumerate() {
        if names[..i].contains(n) {
            return Err(CliError::input(format!("--controllers: `{n}` is named twice (each controller runs once)")));
        }
        let (spec, gains) = gains_for(&base.scenario, n, registry).ok_or_else(|| {
            CliError::input(format!("--controllers: unknown controller `{n}` (known: {})", registry.controller_names().join(", ")))
        })?;
        specs.push((n.to_string(), spec, gains));
    }
    let dir = args.output.dir_or(|| PathBuf::from("out").join(format!("{}-compare", base.scenario.name)));
    if !args.force {
        // Every controller's pre-run check before any runs.
        for (name, spec, _) in &specs {
            let mut sc = base.scenario.clone();
            sc.controller = spec.clone();
            let pre = fjm_sim::precheck(&base.with_scenario(sc)).map_err(|e| CliError::input(format!("controller `{name}`: {e}")))?;
            if !pre.passed() {
                return Err(CliError::input(format!("controller `{name}`: {}; --force runs it anyway", pre.line())));
            }
        }
    }
    fjm_sim::output::check_out_dir(&dir).map_err(|e| CliError::input(format!("--out {e}")))?;
    let stop = stop_flag();
    let mut reports = Vec::new();
    for (name, spec, gains) in specs {
        let mut sc = base.scenario.clone();
        sc.controller = spec;
        // The run's summary.json echoes a scenario that reproduces it with `fjm run`.
        sc.controllers = ControllerTables::default();
        let loaded = base.with_scenario(sc);
        let report = execute(
            &loaded,
            &ExecuteOptions {
                out_dir: dir.join(&name),
                plots: Some(false),
                force: args.force,
                stop: stop.clone(),
                report: args.output.report(),
                mat: args.output.mat,
                all_samples: false,
            },
        )
        .map_err(|e| {
            let mut c = sim_error(e);
            c.message = format!("controller `{name}`: {}", c.message);
            c
        })?;
        let interrupted = report.summary.status == Status::Interrupted;
        reports.push((name, report, gains));
        if interrupted {
            return Err(CliError {
                message: format!("{}: interrupted; the runs so far are in {}", base.scenario.name, dir.display()),
                code: INTERRUPTED,
            });
        }
    }
    // Table, CSV, JSON.
    let mut csv = ["controller", "status"].into_iter().chain(METRICS).chain(["gains"]).collect::<Vec<_>>().join(",");
    csv.push('\n');
    let mut table = String::new();
    let _ = writeln!(
        table,
        "{} — {} controllers, t ≥ {} s for the RMS columns",
        base.scenario.name,
        reports.len(),
        base.scenario.output.transient
    );
    let _ = writeln!(
        table,
        "  {:<13} {:>9} {:>11} {:>11} {:>11} {:>11} {:>11} {:>11} {:>9} {:>9}  gains",
        "controller", "status", "link RMS", "link max", "defl RMS", "input RMS", "input peak", "chatter", "reach", "settle"
    );
    let mut json = Vec::new();
    for (name, r, gains) in &reports {
        let status = match r.summary.status {
            Status::Ok => "ok",
            Status::Diverged => "diverged",
            Status::Interrupted => "interrupted",
        };
        let vals = row(r);
        let _ = write!(table, "  {:<13} {:>9}", name, status);
        for v in &vals {
            let _ = write!(table, " {:>11}", num(*v));
        }
        let _ = writeln!(table, "  {gains}");
        let mut fields = vec![csv_field(name), status.to_string()];
        fields.extend(vals.iter().map(|v| v.map(fmt_f64).unwrap_or_default()));
        fields.push(csv_field(gains));
        csv.push_str(&fields.join(","));
        csv.push('\n');
        json.push(serde_json::json!({ "controller": name, "status": status, "error": r.summary.error.as_ref().map(|e| e.message.clone()), "metrics": r.summary.metrics, "dir": name, "gains": gains }));
    }
    let io = |e: std::io::Error| CliError::failed(format!("cannot write results: {e}"));
    atomic_write(&dir.join("compare.csv"), csv.as_bytes()).map_err(io)?;
    write_json(&dir.join("compare.json"), &serde_json::json!({ "scenario": base.scenario.name, "runs": json })).map_err(io)?;
    if !args.output.no_plots && base.scenario.output.plots {
        let runs: Vec<CompareRun> = reports
            .iter()
            .map(|(n, r, _)| CompareRun {
                label: n.as_str(),
                trace: &r.trace,
                diverged_at: r.summary.error.as_ref().map(|e| e.divergence.time()),
            })
            .collect();
        plot_compare(&dir, &runs, &base.scenario.name).map_err(|e| CliError::failed(e.to_string()))?;
    }
    if !args.output.no_report && base.scenario.output.report {
        let runs: Vec<ReportRun> = reports
            .iter()
            .map(|(n, r, gains)| ReportRun { label: n, summary: &r.summary, record: &r.record, trace: &r.trace, gains_source: Some(gains) })
            .collect();
        write_compare(&dir, &base, &runs).map_err(|e| CliError::failed(e.to_string()))?;
    }
    let diverged: Vec<&str> = reports.iter().filter(|(_, r, _)| r.summary.status != Status::Ok).map(|(n, _, _)| n.as_str()).collect();
    if !args.output.quiet || !diverged.is_empty() {
        out!("{table}");
        outln!("  results in {}", dir.display());
    }
    if diverged.is_empty() {
        Ok(())
    } else {
        Err(CliError::failed(format!("{}: diverged with {}; results in {}", base.scenario.name, diverged.join(", "), dir.display())))
    }
}

//! `fjm run [SCENARIO.toml] [--out DIR] [--quiet] [--no-plots]`: one closed-loop run.
//!
//! Without a file it runs the embedded default, `scenarios/planar2_tracking.toml` (design
//! note §3.2 case 1), with its robot paths resolved in this repository. Results go to `DIR`
//! (default `out/<scenario name>/`): `trajectory.csv`, `summary.json`, the plots and `report.html`
//! (docs/report.md), with `--mat` also `results.mat` (docs/matlab.md). Exit 0 on
//! success, 2 for a bad scenario or an `--out` that is a file or not writable (nothing runs),
//! 1 when the run diverges (the results computed up to then are written, `summary.json` says
//! `"status": "diverged"`), 130 when SIGINT or SIGTERM stops it (at the next sample; the
//! results up to then are written with `"status": "interrupted"`). The results are written
//! while the run proceeds into a hidden directory beside `DIR` and moved in at the end.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use clap::Args;
use fjm_sim::{execute, ExecuteOptions, Registry, Status, Summary};

use super::common::{load, sim_error, stop_flag, OutputArgs, INTERRUPTED};
use super::error::CliError;
use fjm_sim::metrics::{format_metric as num, format_optional_metric as opt};

/// Arguments of `fjm run`.
#[derive(Args, Debug, Clone, Default)]
#[command(mut_arg("out", |a| a.help("Output directory (default out/<scenario name>/)")))]
pub struct RunArgs {
    /// Scenario file (TOML, docs/scenario-format.md); default: the embedded
    /// scenarios/planar2_tracking.toml.
    pub scenario: Option<PathBuf>,
    /// Where the results go and which are drawn.
    #[command(flatten)]
    pub output: OutputArgs,
    /// Run even when the pre-run sampled-data check refuses the controller design.
    #[arg(long)]
    pub force: bool,
    /// The work budget: the most RK4 steps the run may take (overrides `timing.max_steps`;
    /// default 1e9).
    #[arg(long, value_name = "STEPS", value_parser = super::numbers::max_steps)]
    pub max_steps: Option<f64>,
}

/// The short table `fjm run` prints.
pub fn table(s: &Summary, dir: &Path) -> String {
    let m = &s.metrics;
    let mut o = String::new();
    let status = match s.status {
        Status::Ok => "ok".to_string(),
        Status::Diverged => format!("DIVERGED ({})", s.error.as_ref().map_or("", |e| e.message.as_str())),
        Status::Interrupted => "INTERRUPTED (partial results)".to_string(),
    };
    let rate = 1.0 / s.clock.ts;
    let rate = if (rate - rate.round()).abs() < 1e-6 * rate { format!("{}", rate.round()) } else { num(rate) };
    let _ = writeln!(
        o,
        "{} — {}, {} joints, {} samples, {} s at {rate} Hz ({} h = {:e} s): {status}",
        s.name,
        s.controller,
        s.robot.joints.len(),
        m.samples,
        num(m.duration),
        s.clock.integrator.label(),
        s.clock.h
    );
    let tr = format!("t ≥ {} s", m.transient);
    let _ = writeln!(o, "  {:<38} {:>12} {:>12}", "", "whole run", tr);
    // Values by their column names (fjm_sim::Metrics::columns, shared with sweeps and compare).
    let v = |name: &str| m.value(name);
    for (label, [rms, rms_after, max, max_after]) in [
        ("link error ‖q − q_d‖ [rad]", ["link_rms", "link_rms_after_transient", "link_max", "link_max_after_transient"]),
        (
            "motor error ‖r(θm − θm_d)‖ [rad]",
            ["motor_rms_link_side", "motor_rms_link_side_after_transient", "motor_max_link_side", "motor_max_link_side_after_transient"],
        ),
        (
            "deflection error [rad]",
            ["deflection_rms", "deflection_rms_after_transient", "deflection_max", "deflection_max_after_transient"],
        ),
    ] {
        let _ = writeln!(o, "  {:<34} RMS {:>12} {:>12}", label, opt(v(rms)), opt(v(rms_after)));
        let _ = writeln!(o, "  {:<34} max {:>12} {:>12}", "", opt(v(max)), opt(v(max_after)));
    }
    let _ = writeln!(o, "  {:<38} {:>12}   peak {}", "input RMS", opt(v("input_rms")), opt(v("input_peak")));
    let _ = writeln!(o, "  {:<38} {:>12}", "chattering index Σ|ΔU|/T [1/s]", opt(v("chattering_index")));
    let _ = writeln!(o, "  {:<38} {:>12}", "saturation fraction", opt(v("saturation_fraction")));
    if m.sliding.is_some() {
        let _ = writeln!(
            o,
            "  {:<38} {:>12}   (‖s‖ ≤ {}, max ‖s‖ {})",
            "reaching time of s [s]",
            opt(v("reaching_time")),
            opt(v("reaching_tolerance")),
            opt(v("sliding_max_norm"))
        );
        let _ = writeln!(
            o,
            "  {:<38} {:>12}   (stays in the band from t = {})",
            "  then in the band [fraction]",
            opt(v("sliding_fraction")),
            opt(v("staying_time"))
        );
    }
    let _ = writeln!(o, "  {:<38} {:>12}   (‖q − q_d‖ ≤ {})", "settling time [s]", opt(v("settling_time")), m.settling_band);
    if let Some(p) = &s.predictions {
        let _ = writeln!(
            o,
            "  {:<38} {:>12}   T_final (30) {}",
            "predicted: reaching bound (49) [s]",
            num(p.reaching_time_bound),
            opt(p.final_time)
        );
    }
    for (name, e) in &m.estimates {
        let _ = writeln!(o, "  {:<38} {:>12}   peak {}", format!("{name} final"), num(e.final_value), num(e.peak));
    }
    if let Some(c) = &s.collision {
        let min = match (&c.min_clearance, &c.min_clearance_pair) {
            (Some(d), Some([a, b])) => format!("{}   ({a} – {b})", num(*d)),
            _ => "–   (no pair)".to_string(),
        };
        let _ = writeln!(o, "  {:<38} {:>12}   {} checks", "min clearance [m]", min, c.checks);
        let first = match &c.first_contact {
            Some(f) => format!(
                "t = {} s: {} – {}, depth {} m{}",
                num(f.t),
                f.links[0],
                f.links[1],
                num(f.penetration_depth),
                if c.stopped_at_first_contact { " (run stopped)" } else { "" }
            ),
            None => "none".to_string(),
        };
        let _ = writeln!(o, "  {:<38} {first}", "first contact");
    }
    let _ = writeln!(o, "  results in {}", dir.display());
    o
}

/// The default output directory of a scenario.
pub fn default_out(name: &str) -> PathBuf {
    Path::new("out").join(name)
}

/// Runs `fjm run` with the kinds of `registry`.
pub fn run(args: &RunArgs, registry: &Arc<Registry>) -> Result<(), CliError> {
    let loaded = load(args.scenario.as_deref(), args.max_steps, registry)?;
    let dir = args.output.dir_or(|| default_out(&loaded.scenario.name));
    let opts = ExecuteOptions {
        out_dir: dir.clone(),
        plots: args.output.plots(),
        force: args.force,
        stop: stop_flag(),
        report: args.output.report(),
        mat: args.output.mat,
        all_samples: false,
    };
    let report = execute(&loaded, &opts).map_err(sim_error)?;
    let s = &report.summary;
    if !args.output.quiet || s.status != Status::Ok {
        out!("{}", table(s, &dir));
    }
    match (&s.error, s.status) {
        (Some(e), _) => Err(CliError::failed(format!("{}: {}; results up to then in {}", s.name, e.message, dir.display()))),
        (None, Status::Interrupted) => Err(CliError {
            message: format!(
                "{}: interrupted at t = {} s ({} samples); results up to then in {}",
                s.name,
                num(s.metrics.duration),
                s.metrics.samples,
                dir.display()
            ),
            code: INTERRUPTED,
        }),
        (None, _) => Ok(()),
    }
}

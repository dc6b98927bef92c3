//! What several subcommands share: the output options of `run` and `compare`
//! ([`OutputArgs`]), loading a scenario (or the embedded default), the exit code of a run
//! error, and the stop flag of SIGINT/SIGTERM. Subcommands depend on this file and on
//! `robot.rs`, never on each other.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use clap::Args;
use fjm_sim::{LoadedScenario, Registry, SimError};

use super::error::CliError;

/// The output options of `fjm run` and `fjm compare` (flattened into both; each names its own
/// default directory in its `--out` help).
#[derive(Args, Debug, Clone, Default)]
pub struct OutputArgs {
    /// Output directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print nothing on success.
    #[arg(long)]
    pub quiet: bool,
    /// Do not draw plots (overrides `[output] plots`).
    #[arg(long)]
    pub no_plots: bool,
    /// Do not write report.html (overrides `[output] report`).
    #[arg(long)]
    pub no_report: bool,
    /// Also write results.mat (MATLAB): the rows of trajectory.csv as named variables and the
    /// summary as a struct (docs/matlab.md); `compare` writes one per controller.
    #[arg(long)]
    pub mat: bool,
}

impl OutputArgs {
    /// The output directory: `--out`, else `default`.
    pub fn dir_or(&self, default: impl FnOnce() -> PathBuf) -> PathBuf {
        self.out.clone().unwrap_or_else(default)
    }
    /// `Some(false)` when `--no-plots` is given (overriding `[output] plots`), else `None`.
    pub fn plots(&self) -> Option<bool> {
        self.no_plots.then_some(false)
    }
    /// `Some(false)` when `--no-report` is given (overriding `[output] report`), else `None`.
    pub fn report(&self) -> Option<bool> {
        self.no_report.then_some(false)
    }
}

/// The default scenario, embedded.
pub const DEFAULT_SCENARIO: &str = include_str!("../../scenarios/planar2_tracking.toml");

/// Loads a scenario file, or the embedded default, with `--max-steps` applied; errors are
/// bad input (exit 2). What the
/// robot and drive files have to say (repaired inertias, a placeholder gear ratio) is printed
/// on stderr as `warning: …` (a robot that does not load is reported when the run builds).
/// The kinds of `registry` (a program's own controllers and references) are known.
pub fn load(path: Option<&Path>, max_steps: Option<f64>, registry: &Arc<Registry>) -> Result<LoadedScenario, CliError> {
    let loaded = match path {
        Some(p) => LoadedScenario::from_path_in(p, max_steps, Arc::clone(registry)),
        None => LoadedScenario::from_toml_str_in(
            DEFAULT_SCENARIO,
            "<embedded scenarios/planar2_tracking.toml>",
            Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios"),
            max_steps,
            Arc::clone(registry),
        ),
    };
    let loaded = loaded.map_err(|e| CliError::input(e.to_string()))?;
    for w in loaded.robot_warnings().unwrap_or_default() {
        eprintln!("warning: {w}");
    }
    Ok(loaded)
}

/// Maps a run error to its exit code: 2 for the scenario and the output directory, 1 for
/// writing.
pub fn sim_error(e: SimError) -> CliError {
    match e {
        SimError::Scenario(e) => CliError::input(e.to_string()),
        e @ SimError::Precheck(_) => CliError::input(e.to_string()),
        SimError::OutDir(m) => CliError::input(format!("--out {m}")),
        other => CliError::failed(other.to_string()),
    }
}

/// The exit code of a run stopped by SIGINT or SIGTERM (128 + SIGINT, as shells report it).
pub const INTERRUPTED: u8 = 130;

/// A flag that SIGINT and SIGTERM set (the run loop reads it and stops at the next sample)
/// instead of killing the process, so the partial results are written and no temporary file
/// stays behind. `None` if the handlers cannot be installed (the signals then act as usual).
pub fn stop_flag() -> Option<Arc<AtomicBool>> {
    let flag = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, Arc::clone(&flag)).ok()?;
    }
    Some(flag)
}

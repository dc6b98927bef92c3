//! Subcommands of the `fjm` binary, one file each, and the dispatcher ([`main_with`]).

use std::ffi::OsString;
use std::process::ExitCode;
use std::sync::Arc;

use clap::{Parser, Subcommand};
use fjm_sim::Registry;

pub mod analyze;
pub mod bench;
pub mod check;
pub mod compare;
pub mod dynamics;
pub mod merge;
pub mod plant;
pub mod robot;
pub mod run;
pub mod sweep;

/// An error that ends a command: a one-line message and an exit code.
#[derive(Debug)]
pub struct CliError {
    /// One line, naming the culprit.
    pub message: String,
    /// 2 for bad input, 1 for a failed run.
    pub code: u8,
}

impl CliError {
    /// Bad input (exit code 2).
    pub fn input(message: impl Into<String>) -> Self {
        Self { message: message.into(), code: 2 }
    }
    /// A run that failed after it started (exit code 1).
    pub fn failed(message: impl Into<String>) -> Self {
        Self { message: message.into(), code: 1 }
    }
    /// The process exit code.
    pub fn exit_code(&self) -> u8 {
        self.code
    }
}

impl std::error::Error for CliError {}

impl std::fmt::Display for CliError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // One line: newlines in nested messages are folded.
        write!(f, "{}", self.message.replace('\n', " "))
    }
}

/// Parses a comma-separated list of numbers, naming the option in the error.
pub fn parse_vector(option: &str, s: &str) -> Result<Vec<f64>, CliError> {
    s.split(',')
        .map(|t| t.trim())
        .enumerate()
        .map(|(k, t)| {
            if t.is_empty() {
                return Err(CliError::input(format!("{option}: value {} is empty", k + 1)));
            }
            t.parse::<f64>().map_err(|_| CliError::input(format!("{option}: `{t}` is not a number")))
        })
        .collect()
}

/// Checks a vector's length against the number of joints.
pub fn expect_len(option: &str, v: &[f64], n: usize) -> Result<(), CliError> {
    if v.len() != n {
        return Err(CliError::input(format!("{option}: expected {n} values (one per degree of freedom), got {}", v.len())));
    }
    Ok(())
}

/// Flexible-joint manipulators: dynamics, the FJM plant, RAFSMC and baselines.
#[derive(Parser, Debug)]
#[command(name = "fjm", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Validate a URDF (and optionally its drive file) and print a summary.
    Check(check::CheckArgs),
    /// Rigid-body dynamics quantities at one state, as JSON.
    Dynamics(dynamics::DynamicsArgs),
    /// The flexible-joint right-hand side ẋ = f(x, U, t) at one state, as JSON.
    Plant(plant::PlantArgs),
    /// Linearize at a static equilibrium: natural frequencies, damping ratios, a recommended step.
    Analyze(analyze::AnalyzeArgs),
    /// Median time per call of the rigid-body algorithms on seeded random states.
    Bench(bench::BenchArgs),
    /// Run one scenario (default: the embedded scenarios/planar2_tracking.toml) and write
    /// trajectory.csv, summary.json and plots.
    Run(run::RunArgs),
    /// Run one scenario with several controllers: one table, overlaid plots.
    Compare(compare::CompareArgs),
    /// Grid or Monte Carlo sweep over scenario parameters, in parallel, one CSV row per run.
    Sweep(sweep::SweepArgs),
    /// Join the shard CSVs of `fjm sweep --shard` into one.
    Merge(merge::MergeArgs),
}

fn dispatch(cli: &Cli, registry: &Arc<Registry>) -> Result<(), CliError> {
    match &cli.command {
        Some(Command::Check(a)) => check::run(a),
        Some(Command::Dynamics(a)) => dynamics::run(a),
        Some(Command::Plant(a)) => plant::run(a),
        Some(Command::Analyze(a)) => analyze::run(a),
        Some(Command::Bench(a)) => bench::run(a),
        Some(Command::Run(a)) => run::run(a, registry),
        Some(Command::Compare(a)) => compare::run(a, registry),
        Some(Command::Sweep(a)) => sweep::run(a, registry),
        Some(Command::Merge(a)) => merge::run(a),
        // No subcommand: run the embedded default scenario.
        None => run::run(&run::RunArgs::default(), registry),
    }
}

/// Runs one `fjm` command line (`args[0]` is the program name) with the controller and
/// reference kinds of `registry`. A command line clap refuses (or `--help`) is an error
/// with clap's text and exit code 2 (0 for help and version).
///
/// # Errors
/// The command's [`CliError`].
pub fn run_with<I, T>(registry: Registry, args: I) -> Result<(), CliError>
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = Cli::try_parse_from(args).map_err(|e| CliError { message: e.to_string(), code: if e.use_stderr() { 2 } else { 0 } })?;
    dispatch(&cli, &Arc::new(registry))
}

/// `fjm`'s `main` with the kinds of `registry`: parses the process's arguments (help and
/// usage errors as clap prints them), runs the command, prints a failure as `fjm: <one
/// line>` on stderr and returns the exit code (0 success, 1 a failed run, 2 bad input).
pub fn main_with(registry: Registry) -> ExitCode {
    let cli = Cli::parse();
    match dispatch(&cli, &Arc::new(registry)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fjm: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

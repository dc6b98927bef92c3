//! Subcommands of the `fjm` binary, one file each, and the dispatcher ([`main_with`]).

use std::ffi::OsString;
use std::process::ExitCode;
use std::sync::Arc;

use clap::{Parser, Subcommand};
use fjm_sim::Registry;

/// `println!` for the commands' results: once standard output is closed (`fjm bench … | head`)
/// the rest is dropped quietly instead of a panic, and the command goes on (a run still writes
/// its files); another write error is reported once on stderr ([`write_stdout`]).
macro_rules! outln {
    () => {
        $crate::cli::write_stdout(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::cli::write_stdout(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `print!` likewise ([`outln!`]).
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::cli::write_stdout(format_args!($($arg)*))
    };
}

/// Set once a write to standard output failed: later output is dropped.
static STDOUT_CLOSED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Writes to standard output; after a failed write (a closed pipe: silently; anything else:
/// one message on stderr) drops the rest. Never panics.
pub(crate) fn write_stdout(args: std::fmt::Arguments<'_>) {
    use std::io::Write as _;
    use std::sync::atomic::Ordering::Relaxed;
    if STDOUT_CLOSED.load(Relaxed) {
        return;
    }
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_fmt(args).and_then(|()| out.flush()) {
        STDOUT_CLOSED.store(true, Relaxed);
        if e.kind() != std::io::ErrorKind::BrokenPipe {
            eprintln!("fjm: cannot write to standard output: {e}");
        }
    }
}

pub mod analyze;
pub mod bench;
pub mod bench_rounds;
pub mod bench_scenario;
pub mod check;
pub mod common;
pub mod compare;
pub mod dynamics;
pub mod error;
pub mod merge;
pub mod numbers;
pub mod plant;
pub mod robot;
pub mod run;
pub mod sweep;

pub use error::CliError;
pub use numbers::{abbreviate, expect_len, parse_vector};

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
        Some(Command::Bench(a)) if bench_scenario::is_scenario(&a.urdf) => bench_scenario::run(a),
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
    let cli = Cli::try_parse_from(args)
        .map_err(|e| CliError { message: one_line(&e.render().to_string()), code: if e.use_stderr() { 2 } else { 0 } })?;
    dispatch(&cli, &Arc::new(registry))
}

/// clap's error as one line: the message (without `error: `, its continuation lines joined,
/// long words abbreviated), clap's tip if it has one, and where to read the usage. Help and
/// version output stay as clap prints them.
fn parse_args() -> Result<Cli, ExitCode> {
    use clap::error::ErrorKind;
    use clap::CommandFactory;
    Cli::try_parse().map_err(|e| {
        match e.kind() {
            ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
                let _ = e.print();
                return ExitCode::from(2);
            }
            _ => {}
        }
        // The subcommand named on the command line, if it is one of ours.
        let command = std::env::args_os().nth(1).and_then(|a| a.into_string().ok()).filter(|a| Cli::command().find_subcommand(a).is_some());
        let help = match command {
            Some(c) => format!("fjm {c} --help"),
            None => "fjm --help".to_string(),
        };
        eprintln!("fjm: {} (usage: {help})", one_line(&e.render().to_string()));
        ExitCode::from(2)
    })
}

/// clap's rendered error as one line: the message and its continuation lines, then `; tip: …`;
/// the usage block and the "For more information" line are dropped (the caller names
/// `--help`).
fn one_line(rendered: &str) -> String {
    let mut message: Vec<String> = Vec::new();
    let mut tips: Vec<String> = Vec::new();
    for line in rendered.lines().map(str::trim) {
        if line.starts_with("Usage:") || line.starts_with("For more information") {
            break;
        }
        if line.is_empty() {
            continue;
        }
        let words = || line.split_whitespace().map(abbreviate).collect::<Vec<_>>().join(" ");
        if line.starts_with("tip:") {
            tips.push(words());
        } else {
            message.push(words());
        }
    }
    let mut out = message.join(" ");
    let out_start = out.strip_prefix("error: ").map(str::to_string);
    if let Some(rest) = out_start {
        out = rest;
    }
    if out.is_empty() {
        out = "invalid arguments".to_string();
    }
    for t in tips {
        out.push_str("; ");
        out.push_str(&t);
    }
    out
}

/// `fjm`'s `main` with the kinds of `registry`: parses the process's arguments (help and
/// version as clap prints them, a usage error as one line), runs the command, prints a
/// failure as `fjm: <one line>` on stderr and returns the exit code (0 success, 1 a failed
/// run, 2 bad input).
pub fn main_with(registry: Registry) -> ExitCode {
    let cli = match parse_args() {
        Ok(cli) => cli,
        Err(code) => return code,
    };
    match dispatch(&cli, &Arc::new(registry)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fjm: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
